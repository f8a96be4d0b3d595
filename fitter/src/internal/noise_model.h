// Private: the measurement-noise model a fit stores for prediction intervals
// (Model::noise, model.h; the intervals themselves: PredictionIntervals,
// model_evaluation.h). Fitted once, after the coefficients, by Fit() for every
// linear solver (held, streamed, tsqr, cod) and the log link; a fit from sums
// (hshfit-mpi) has no samples and records none.
//
// Per channel c, in the units of the fitted target y (f, or f cos theta_i
// cos theta_o: fit_target.h), whatever the link:
//   var_noise,c(x) = a_c + b_c y_hat_c(x)^2,   a_c, b_c >= 0               (1)
// (b_c = 0: constant noise; a_c = 0: relative noise, sd proportional to y,
// i.e. to f for either target). In the target's units because that is where
// the residuals are noise: in BRDF units the residuals of a brdf-coscos fit
// near grazing are dominated by the mean's estimation error divided by
// cos cos, which is not noise (and se already counts it).
// From the given sigmas (a weighted fit, FitOptions::use_sigma): (1) fitted
// to sigma_y,s^2 (the row weights' sigma, fit_target.h) by least squares
// relative to the variance itself (weights 1 / v_s^2), so a new x gets the
// noise its y_hat calls for. Else from the training residuals r_s = y_s - y_hat_s, Gaussian
// with variance v_s: the constant model (v = mean r^2) and the affine model
// (1) at its maximum likelihood (iteratively reweighted least squares of r^2
// on f_hat^2 with weights 1 / v_s^2, the Gaussian score equations) are
// compared by their log-likelihoods
//   LL = -1/2 sum_s (log v_s + r_s^2 / v_s)
// and the affine one is kept only when 2 (LL_affine - LL_constant) > log S
// (BIC for its one extra parameter). Either is then scaled by S / (S - dof)
// (training residuals are smaller than new ones by the fit's leverage, on
// average dof / S).
#pragma once

#include <Eigen/Core>
#include <string>

#include "hshfit/fit.h"

namespace hshfit::internal {

// The chosen model of one channel.
struct ChannelNoise {
  double a = 0, b = 0;
  std::string kind;  // "constant" | "relative" | "affine"
  double ll_constant = 0, ll_affine = 0;  // training log-likelihoods (residual models)
};

// Model (1) of one channel: z_s the squared residuals (from_sigma false) or
// the given variances sigma_y,s^2 (from_sigma true), g_s = y_hat_s^2; dof the
// fit's degrees of freedom (residual models are scaled by S / (S - dof)).
ChannelNoise FitChannelNoise(const Eigen::VectorXd& z, const Eigen::VectorXd& g, bool from_sigma, double dof);

// Fits (1) for every channel of a finished fit of `data` and records it in
// rep->model (noise, strings["noise_model"]).
void FitNoiseModel(const Measurements& data, const FitOptions& options, FitReport* rep);

}  // namespace hshfit::internal
