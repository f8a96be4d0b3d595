// Germer's SCATMECH ZernikeExpansion_BRDF_Model coefficient files, converted
// to the orthonormal zernike-iso basis (CONVENTIONS.md section 3).
//
// File: CSV rows i, j, n, m, k, l, p, a (an optional header line is
// skipped): Mueller indices i, j; radial orders n, m with azimuthal orders
// k, l; power p of the wavelength in micrometres; coefficient a. (The data
// set's README names the radial columns "m, n"; the names below follow
// CONVENTIONS 3, whose prefactor applies with n = the third column.) The
// unpolarised BRDF is the i = j = 1 rows; each contributes a * lambda_um^p
// times the SCATMECH function
//
//   S_{n m}^l(u_i, u_o) = (1 / 2 pi) sqrt((n + 1)(m + 1) / D)
//       (R_n^l(rho_i) R_m^l(rho_o) + R_m^l(rho_i) R_n^l(rho_o)) cos(l dphi),
//   D = 4 if n = 0 or (n = m and l = 0); 2 if n = m or l = 0; else 1,
//
// rho = sqrt(2) sin(theta / 2), dphi = phi_o - phi_i. Germer's files list
// the larger radial order first (n >= m); with D taken from that column the
// PTFE 532 nm fit reproduces its data to rel_rms 0.93 % (D from the smaller
// order gives 3.7 %, a sign (-1)^l on dphi 12 %), see
// tests/fitter/io/scatmech_ptfe_test.cpp. S is proportional to the zernike-iso
// function (min(n, m), l, max(n, m), l); the reader converts each
// coefficient by the ratio of the two functions, computed numerically (for
// n >= m the ratio is 1 up to rounding: these S are orthonormal; for n < m,
// n = 0 it is not).
//
// The unpolarised rows of an isotropic expansion have k = l; a row with
// i = j = 1 and k != l (an anisotropic term) is rejected with an error, as
// is any row whose orders do not name a Zernike function (l > min(n, m),
// n - l or m - l odd).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "hsh/basis.h"
#include "hsh/direction.h"

namespace hsh {

struct ZernikeExpansion {
  int order = 0;                    // largest radial order of the file
  double lambda_um = 0;             // wavelength the coefficients are for
  std::vector<BasisIndex> index;    // = MakeBasis(kZernikeIso, order)->index()
  Eigen::VectorXd coefficients;     // in that orthonormal basis (0 for absent terms)
  std::shared_ptr<const Basis> basis;

  // The BRDF (sr^-1) at direction pairs.
  Eigen::VectorXd Evaluate(const DirectionPairs& x) const;
  double Evaluate(const Direction& in, const Direction& out) const;
};

// Reads a coefficient file and evaluates it at `lambda_um`; throws
// hsh::Error "<path>:<line>: ..." on malformed rows.
ZernikeExpansion ReadScatmechZernike(const std::string& path, double lambda_um);
// Same from text in memory (`path` names it in messages).
ZernikeExpansion ParseScatmechZernike(const std::string& text, const std::string& path,
                                      double lambda_um);

// SCATMECH's own function S_{n m}^l (above), n and m in file order: the
// reference the conversion is checked against.
double ScatmechZernike(int n, int m, int l, const Direction& in, const Direction& out);

}  // namespace hsh
