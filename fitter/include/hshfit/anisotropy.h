// Is the BRDF of a data set anisotropic? A nested-model test in the spirit of
// the reciprocity test (reciprocity.h, section 1), used by `fit --auto`.
//
// An isotropic BRDF is a function of (theta_h, theta_d, phi_d) alone in
// the half/difference angles of halfdiff.h; anisotropy is dependence on the
// half vector's azimuth phi_h. With I the halfdiff-hsh basis of order N
// (isotropic, P_I functions D_j) the anisotropic extension is
//   H = [D_j, D_m sin^k(theta_h) cos(k phi_h), D_m sin^k(theta_h) sin(k phi_h)],
//   k = 1..K (harmonics, default 2: the two-fold symmetry of brushed or
//   grooved surfaces and of anisotropic microfacet lobes is k = 2), D_m the
//   M functions of I of theta_d order p <= harmonic_max_p (default 1: the
//   anisotropy of a lobe is a modulation of its theta_h profile; measured
//   on 3000 uniform samples of anisotropic Cook-Torrance, multiplying all
//   P_I functions (225 in H at order 4) gains 26 % held out, the 48
//   harmonics of p <= 1 at order 5 gain 34 %: fewer functions, less variance),
// P_I + 2 K M functions; sin^k(theta_h) keeps them continuous where h is
// the normal. Swapping u_i and u_o keeps phi_h and theta_h, so H is
// reciprocal, and span(I) is exactly a subspace of span(H). (The HSH pair
// isotropic-hsh / helmholtz-hsh is nested too, but at the orders a test can
// afford, 3-4, it cannot follow a microfacet lobe and sees no anisotropy in
// anisotropic Cook-Torrance, p = 0.98; in half/difference angles the
// anisotropy of a lobe is a low harmonic of phi_h.)
// With y = f cos t_i cos t_o (bounded near grazing, as the reciprocity
// test's default; ReciprocityOptions explains why) and weights
// w_s = 1 / sigma_s^2 in y units when sigmas are given (and used), two
// weighted least-squares fits per channel by complete orthogonal
// decomposition (relative rank threshold rank_tolerance):
//   isotropic:    min ||y - I a||_w^2  -> RSS_I,  rank r_I
//   anisotropic:  min ||y - H b||_w^2  -> RSS_H,  rank r_H
// - anisotropy_l2 = ||d|| / ||y||, d = H b - I a at the samples (norms
//   unweighted): the part of the data only anisotropic functions of the
//   order explain. Pooled over channels like violation_l2.
// - F test of the anisotropic block: F = ((RSS_I - RSS_H) / df1) /
//   (RSS_H / df2), df1 = r_H - r_I, df2 = S - r_H; p_value = P(F(df1, df2)
//   > F); channels combined by Bonferroni (min(1, C min_c p_c)).
//   If the samples' distribution is invariant under rotations about the
//   normal (uniform or any azimuth-independent sampling), the orthogonal
//   projection onto span(H) commutes with those rotations (they shift
//   phi_h), so the
//   misfit of an isotropic BRDF that the order cannot follow (a function of
//   theta_h, theta_d, phi_d) is, for many samples, uncorrelated with the
//   phi_h harmonics: the test measures
//   anisotropy, not misfit. On other designs misfit leaks into the block,
//   as it does into the reciprocity test's complement.
// - Identifiability: isotropy is invariance under rotations about the
//   normal; when every incidence direction (theta_i > 1 degree) has the same
//   azimuth (within 1 degree), no two samples differ by such a rotation and
//   any data extend to an isotropic BRDF, so the test cannot decide
//   (gonioreflectometers measuring at phi_i = 0: NIST PTFE, the ALTA
//   retro-reflective tape). Likewise when df1 = 0 (the block is not
//   determined by the samples). Then determined = false, the reason says
//   why, and the data are treated as isotropic.
// - The F test is descriptive only: misfit of a sharp lobe lives on the few
//   samples near it, where H's extra functions can follow it in-sample
//   (measured: isotropic Cook-Torrance at order 4, 3000 samples: p = 3e-110
//   with anisotropy_l2 1.3 %). The verdict is held out: with random folds
//   (options.folds, seeded) E_I and E_H are the held-out weighted error
//   energies of the two fits (summed over folds and channels), cv_gain =
//   1 - E_H / E_I, and a one-sided paired z test over the samples of
//   delta_s = e_I,s - e_H,s (held-out squared errors), z = mean(delta) /
//   (sd(delta) / sqrt(S)), gives cv_p_value = P(N(0,1) > z). (A t test over
//   the 10 folds' energies has too little power: they are dominated by the
//   few samples of the lobe.) Misfit that only fits in-sample does not
//   predict held-out samples; phi_h dependence does.
// - Verdict: anisotropic = determined && cv_p_value < alpha &&
//   cv_gain >= min_gain (a significant gain too small to matter for a
//   model is not treated as anisotropy).
// The order N is the largest of max_order .. 1 with P_I + 2 K M <= S / 10
// (or the order given); throws hsh::Error when even order 1 does not fit.
#pragma once

#include <cstdint>
#include <string>

#include "hshfit/measurements.h"

namespace hshfit {

struct AnisotropyOptions {
  int order = -1;                // -1: the largest of max_order .. 1 with P_I + 2 K M <= S / 10
  int max_order = 5;             // halfdiff-hsh order 5: 72 functions, 120 with the harmonics
  int harmonics = 2;             // K
  int harmonic_max_p = 1;        // theta_d order of the functions the harmonics multiply
  bool use_sigma = true;
  double rank_tolerance = 1e-9;  // COD threshold, relative to the largest pivot
  double alpha = 0.01;           // significance level of the verdict
  double min_gain = 0.05;        // held-out gain below this is not anisotropy
  int folds = 10;
  std::uint64_t seed = 1;
};

struct AnisotropyTest {
  int order = 0;
  int n_isotropic = 0, n_anisotropic = 0;  // P_I, P_I + 2 K M
  int rank_isotropic = 0, rank_anisotropic = 0;
  long long df1 = 0, df2 = 0;
  double azimuth_spread = 0;     // radians: largest incidence azimuth difference (theta_i > 1 degree)
  double anisotropy_l2 = 0;      // pooled ||d|| / ||y||
  double f_statistic = 0;        // NaN when not determined
  double p_value = 1;            // NaN when not determined
  double cv_gain = 0;            // 1 - E_H / E_I, held-out error energies
  double cv_z = 0, cv_p_value = 1;  // paired z over samples, one-sided
  int n_folds = 0;
  bool determined = false;
  bool anisotropic = false;
  std::string reason;            // one sentence: the verdict and why
};

AnisotropyTest TestAnisotropy(const Measurements& data, const AnisotropyOptions& options = {});

}  // namespace hshfit
