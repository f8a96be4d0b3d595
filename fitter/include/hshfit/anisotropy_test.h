// Is the BRDF of a data set anisotropic? A nested-model test in the spirit of
// the reciprocity test (reciprocity.h, section 1), used by `fit --auto`.
//
// isotropic-hsh of order N is exactly a subspace of helmholtz-hsh of order N
// (cos(m dphi) = cos(m phi_i) cos(m phi_o) + sin(m phi_i) sin(m phi_o): every
// isotropic function is a sum of products S_a(u_i) S_b(u_o) of the same
// order). With y = f cos t_i cos t_o (bounded near grazing, as the
// reciprocity test's default; ReciprocityOptions explains why) and weights
// w_s = 1 / sigma_s^2 in y units when sigmas are given (and used), two
// weighted least-squares fits per channel by complete orthogonal
// decomposition (relative rank threshold rank_tolerance):
//   isotropic:    min ||y - I a||_w^2   (isotropic-hsh order N)   -> RSS_I,  rank r_I
//   anisotropic:  min ||y - H b||_w^2   (helmholtz-hsh order N)   -> RSS_H,  rank r_H
// - anisotropy_l2 = ||d|| / ||y||, d = H b - I a at the samples (norms
//   unweighted): the part of the data only anisotropic functions of the
//   order explain. Pooled over channels like violation_l2.
// - F test of the anisotropic block: F = ((RSS_I - RSS_H) / df1) /
//   (RSS_H / df2), df1 = r_H - r_I, df2 = S - r_H; p_value = P(F(df1, df2)
//   > F); channels combined by Bonferroni (min(1, C min_c p_c)).
//   If the samples' distribution is invariant under rotations about the
//   normal (uniform or any azimuth-independent sampling), the orthogonal
//   projection onto helmholtz-hsh commutes with those rotations, so the
//   misfit of an isotropic BRDF that the order cannot follow is (for many
//   samples) uncorrelated with the anisotropic block: the test measures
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
// - Verdict: anisotropic = determined && p_value < alpha &&
//   anisotropy_l2 >= min_effect (a significant block too small to matter
//   for a model is not treated as anisotropy).
// The order N is the largest of max_order .. 1 with P_H <= S / 10 (or the
// order given); throws hsh::Error when even order 1 does not fit.
#pragma once

#include <string>

#include "hshfit/measurements.h"

namespace hshfit {

struct AnisotropyOptions {
  int order = -1;                // -1: the largest of max_order .. 1 with P_H <= S / 10
  int max_order = 3;
  bool use_sigma = true;
  double rank_tolerance = 1e-9;  // COD threshold, relative to the largest pivot
  double alpha = 0.01;           // significance level of the verdict
  double min_effect = 0.01;      // anisotropy_l2 below this is not anisotropy
};

struct AnisotropyTest {
  int order = 0;
  int n_isotropic = 0, n_anisotropic = 0;  // P_I, P_H
  int rank_isotropic = 0, rank_anisotropic = 0;
  long long df1 = 0, df2 = 0;
  int n_incidence_azimuths = 0;  // distinct incidence azimuths (theta_i > 1 degree)
  double anisotropy_l2 = 0;      // pooled ||d|| / ||y||
  double f_statistic = 0;        // NaN when not determined
  double p_value = 1;            // NaN when not determined
  bool determined = false;
  bool anisotropic = false;
  std::string reason;            // one sentence: the verdict and why
};

AnisotropyTest TestAnisotropy(const Measurements& data, const AnisotropyOptions& options = {});

}  // namespace hshfit
