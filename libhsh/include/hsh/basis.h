// One abstraction for every reciprocal basis on Omega x Omega, so the fitter,
// reports and benchmarks treat every family alike.
//
// Families (CONVENTIONS.md section 3), with single-hemisphere functions
// S_a(u) = Y_n^|m|(theta) Phi_m(phi) (Y = T for HSH, Z for Zernike):
//
// - anisotropic (helmholtz-hsh, eqs. 7-8; zernike-aniso), single indices a <= b:
//     B_ab = (S_a(u_i) S_b(u_o) + S_b(u_i) S_a(u_o)) / sqrt(2 + 2 delta_ab)
//   complement (a < b): (S_a(u_i) S_b(u_o) - S_b(u_i) S_a(u_o)) / sqrt(2)
// - isotropic (isotropic-hsh; zernike-iso), 0 <= m <= n <= p, same m:
//     B_mnp = c_m (Y_n^m(t_i) Y_p^m(t_o) + Y_p^m(t_i) Y_n^m(t_o)) cos(m dphi)
//             / sqrt(2 + 2 delta_np),   dphi = phi_o - phi_i,
//   c_0 = 1, c_m = sqrt(2); complement (n < p) with a minus and / sqrt(2).
//
// - half/difference (halfdiff-hsh, isotropic), in the Rusinkiewicz angles of
//   halfdiff.h, for n, p <= N and 0 <= q <= p:
//     D_npq = sqrt(2 pi) T_n^0(theta_h) c_q T_p^q(theta_d) cos(q phi_d),
//   q even (reciprocal: swapping u_i and u_o adds pi to phi_d), q odd for
//   the complement; stored as (n, 0, p, q), (N+1) sum_{p<=N} (floor(p/2)+1)
//   functions. Reciprocity and anti-reciprocity hold bit-exactly (both orders
//   of a pair are evaluated from the same canonical one).
// - half/difference, anisotropic (halfdiff-hsh-aniso): the full products of
//   two single HSH (hsh.h, eq. 5 signs) in h and in d, n, p <= N, |m| <= n,
//   |q| <= p:
//     D_{nm,pq} = H_n^m(theta_h, phi_h) H_p^q(theta_d, phi_d),
//   q even (reciprocal), q odd (complement), as for halfdiff-hsh. Both the
//   cos (q > 0) and the sin (q < 0) terms of phi_d are included, which
//   about doubles the size: f is even in phi_d (no sin terms) exactly when
//   it is invariant under reflecting both directions in the plane of the
//   normal and h. Every isotropic BRDF and every microfacet model built
//   from D(h), F(theta_d), cos t_i, cos t_o and a V-cavity G (as
//   cook-torrance-aniso) is; a general anisotropic reciprocal BRDF is not
//   (e.g. anisotropic Smith masking, which depends on the azimuths of u_i
//   and u_o against the roughness axes), so the family needs them to be
//   complete. Stored as (n, m, p, q); order max(n, p);
//   (N+1)^2 [(N+1)(N+2)/2 - floor((N+1)/2)] functions (complement:
//   (N+1)^2 [N(N+1)/2 + floor((N+1)/2)]; together (N+1)^4, every product):
//   orders 1..6 hold 8, 45, 128, 325, 648, 1225 (complement 8, 36, 128,
//   300, 648, 1176). halfdiff-hsh is its m = 0, q >= 0 subspace, function
//   by function: D_npq(halfdiff-hsh) = sqrt(2 pi) D_{n0,pq} (the factor is
//   the phi_h measure, which halfdiff-hsh leaves out). As there, functions
//   with m = 0 and q != 0 are discontinuous at theta_h = 0, where phi_h is
//   undefined (set to 0) and phi_d = phi_i - phi_h jumps with it; the family
//   does not enforce continuity there. Reciprocity is bit-exact as for
//   halfdiff-hsh.
// - warped half angle (both half/difference families, CONVENTIONS 3): with
//   a warp exponent 0 < gamma <= 1 (MakeBasis' theta_h_warp), theta_h enters
//   every function above as u = (pi/2) (theta_h / (pi/2))^gamma
//   (WarpThetaH, halfdiff.h): D(theta_h, ...) is replaced by D(u, ...). The
//   functions are then orthonormal w.r.t. sin(u) du d omega_d =
//   sin(u(theta_h)) u'(theta_h) d theta_h d omega_d,
//   u'(theta_h) = gamma (theta_h / (pi/2))^(gamma - 1) (times d phi_h for
//   halfdiff-hsh-aniso), which puts more of their resolution at small
//   theta_h, where specular lobes are. u depends on theta_h only, so
//   reciprocity (even q) and anti-reciprocity (odd q) stay bit-exact.
//   gamma = 1 is the unwarped family, bit for bit; other families accept
//   only gamma = 1.
// - degree caps (both half/difference families, DegreeCaps): the order N
//   bounds n (the degree in theta_h); optional caps P and Q keep only the
//   functions above with p <= P (degree in theta_d) and |q| <= Q (harmonic
//   of phi_d). A microfacet lobe is sharp in theta_h and smooth in theta_d
//   and phi_d, so at equal size N = 14, P = 4, Q = 2 (120 functions) fits a
//   sharp lobe where N = 6 (112) cannot (docs/HALFDIFF_AUTO.md). Each kept
//   function is exactly the uncapped one, so measure, reciprocity and
//   anti-reciprocity are as above; the functions of order <= n are still a
//   prefix. No caps (the default) is the uncapped family, bit for bit; other
//   families accept no caps only.
//
// The first four are orthonormal on Omega x Omega (d omega_i d omega_o).
// halfdiff-hsh is orthonormal w.r.t. sin(theta_h) d theta_h d omega_d, and
// halfdiff-hsh-aniso w.r.t. d omega_h d omega_d = sin(theta_h) d theta_h
// d phi_h d omega_d, on the whole (h, d) domain, of which only a part maps
// to pairs above the horizon: on Omega x Omega they are least-squares bases,
// not orthonormal ones; their Evaluate also accepts directions below the
// horizon (theta in (pi/2, pi]), so they can be checked on that whole
// domain. Each function
// is named by (n, m, p, q): a = (n, m), b = (p, q); isotropic (n, m, p, m).
// Its order is max(n, p); functions are sorted by order so that the order-N
// model is a prefix of the order-(N+1) model (size_at_order).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "hsh/direction.h"
#include "hsh/family.h"

namespace hsh {

struct BasisIndex {
  int n = 0, m = 0, p = 0, q = 0;
  int order() const { return n > p ? n : p; }
  bool operator==(const BasisIndex& o) const {
    return n == o.n && m == o.m && p == o.p && q == o.q;
  }
};

// Caps of the half/difference families (above): -1 = none (the order).
// MakeBasis stores them normalised: a cap that removes nothing is -1.
struct DegreeCaps {
  int theta_d = -1;  // P: largest p, the degree in theta_d
  int phi_d = -1;    // Q: largest |q|, the harmonic of phi_d
  bool any() const { return theta_d >= 0 || phi_d >= 0; }
  bool operator==(const DegreeCaps& o) const { return theta_d == o.theta_d && phi_d == o.phi_d; }
  bool operator!=(const DegreeCaps& o) const { return !(*this == o); }
};

class Basis {
 public:
  virtual ~Basis() = default;

  Family family() const { return family_; }
  Part part() const { return part_; }
  int order() const { return order_; }
  // Warp exponent gamma of theta_h (half/difference families; 1 = none).
  double theta_h_warp() const { return theta_h_warp_; }
  // Degree caps (half/difference families; none = -1, normalised).
  const DegreeCaps& degree_caps() const { return caps_; }
  int size() const { return static_cast<int>(index_.size()); }
  const std::vector<BasisIndex>& index() const { return index_; }
  // Number of functions of order <= n (a prefix of index()); n <= order().
  int size_at_order(int n) const;

  // Batch evaluation, the hot path: rows of the design matrix for pairs
  // [begin, begin + count) of `x`, written to out(r, j) = B_j(x[begin + r]).
  // `out` must be count x size() (column-major, any outer stride).
  virtual void Evaluate(const DirectionPairs& x, Eigen::Index begin, Eigen::Index count,
                        Eigen::Ref<Eigen::MatrixXd> out) const = 0;
  // Convenience: the whole S x size() matrix.
  Eigen::MatrixXd Evaluate(const DirectionPairs& x) const;
  // One function at one pair through the slow reference evaluators
  // (factorial formulas); for tests and the stability study.
  virtual double EvaluateReference(int j, const Direction& in, const Direction& out) const = 0;

  std::string name() const;  // e.g. "isotropic-hsh order 4 (35 functions)", "... warp 0.5"

 protected:
  Basis(Family family, Part part, int order, double theta_h_warp = 1.0, DegreeCaps caps = {})
      : family_(family), part_(part), order_(order), theta_h_warp_(theta_h_warp), caps_(caps) {}
  std::vector<BasisIndex> index_;
  std::vector<int> prefix_;  // prefix_[n] = size_at_order(n)

 private:
  Family family_;
  Part part_;
  int order_;
  double theta_h_warp_;
  DegreeCaps caps_;
};

// Largest order accepted by MakeBasis (recurrences are tested to this order).
constexpr int kMaxOrder = 100;

// The basis of `family` and `part` with all functions of order <= `order`;
// `theta_h_warp` is the warp exponent gamma of the half/difference families
// (above), `caps` their degree caps. Throws PreconditionError for an order
// out of range, a gamma outside (0, 1], a cap below -1, or gamma != 1 or caps
// for a family without a half angle.
std::unique_ptr<Basis> MakeBasis(Family family, int order, Part part = Part::kReciprocal,
                                 double theta_h_warp = 1.0, DegreeCaps caps = {});
// `caps` normalised for `order` (a cap that removes no function becomes -1),
// as MakeBasis stores them.
DegreeCaps NormalizedCaps(int order, DegreeCaps caps);

// Number of functions without building the basis (dimension formulas:
// helmholtz-hsh K(K+1)/2 with K = (N+1)^2; isotropic-hsh (N+1)(N+2)(N+3)/6;
// halfdiff-hsh (N+1) sum_{p<=N} (floor(p/2)+1), complement odd q instead;
// halfdiff-hsh-aniso (N+1)^2 [(N+1)(N+2)/2 - floor((N+1)/2)], complement
// (N+1)^2 [N(N+1)/2 + floor((N+1)/2)]).
// With caps (half/difference families): the functions counted directly.
int BasisSize(Family family, int order, Part part = Part::kReciprocal, DegreeCaps caps = {});

}  // namespace hsh
