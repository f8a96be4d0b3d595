// Private: cross-validated residuals of a fitted linear model and the
// leverage of each held-out sample under its fold's fit, for the model-error
// term of prediction intervals (noise_model.h).
//
// Folds: grouped by incidence when the data lie on incidence planes (at least
// kMinSamplesPerIncidence samples per distinct u_i on average, theta_i only
// for isotropic families): a gonioreflectometer predicts a new incidence from
// the others, so held-out incidences measure the error between and beyond
// the measured ones; else random. At most kFolds folds (leave-one-incidence-
// out when there are no more incidences than that).
//
// Fold f refits the model's own functions (its index: a pruned subset stays
// a subset) on the other folds, in the fitted target's units (y = k f, k = 1
// or cos theta_i cos theta_o, modelled as y = a^T c) with the fit's row weights w and penalty
// D = lambda S diag(R) (unconstrained, even for a plausible fit):
//   N_f = G - G_f + D,  c_f = N_f^+ (B - B_f),  Cov_f = N_f^+ (G - G_f) N_f^+
// (G = A_w^T A_w, B = A_w^T y_w; N^+ drops eigenvalues below 1e-14 of the
// largest, as the fit's own covariance does), and for s in fold f
//   r_s = y_s - a_s^T c_f,   h_s = a_s^T Cov_f a_s                        (1)
// h_s is unscaled like Model::covariance: sigma2 h_s is the variance of the
// fold's prediction at s as the fit's statistics state it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hshfit/fit.h"

namespace hshfit::internal {

constexpr int kFolds = 10;
constexpr int kMinSamplesPerIncidence = 20;

struct HeldOutResiduals {
  Eigen::MatrixXd residual;  // S x C, r_s of (1), target units; empty: not computed
  Eigen::VectorXd leverage;  // S, h_s of (1)
  std::vector<int> fold;     // S, the fold of each sample
  int n_folds = 0;
  int n_incidences = 0;      // incidence folds: the distinct incidences held out; 0: random folds
  std::string folds;         // e.g. "5 incidence folds"
  std::string why_not;       // non-empty when not computed
};

// (1) for `model` fitted to `data` with `options` (linear link). Not
// computed (why_not says why) for fewer than 2 folds or more than
// kMaxHeldOutCoefficients functions (kFolds K x K matrices held).
constexpr int kMaxHeldOutCoefficients = 1000;
HeldOutResiduals CrossValidatedResiduals(const Measurements& data, const FitOptions& options, const Model& model);

}  // namespace hshfit::internal
