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
// average dof / S). That is the fallback (log link, no covariance, too few
// samples or too many coefficients for held-out residuals).
//
// Model error, from held-out residuals. In-sample residuals miss the error of
// predicting where the fit had no data (a withheld incidence, beyond the
// measured ones). So for a linear fit with a covariance the noise model is
// fitted to cross-validated residuals r_s (held_out_residuals.h: folds by
// incidence on gonioreflectometer data, else random), whose variance at s is
//   v_s = a + b y_hat_s^2 + phi sigma2 h_s,   phi >= 1                    (3)
// with h_s the leverage of s under its fold's fit (sigma2 h_s: the fold's
// stated variance of its prediction). phi = 1 says the coefficient
// uncertainty as stated covers the prediction error away from the training
// data; phi > 1 is model error that grows where the prediction is poorly
// constrained (extrapolation), where h is large. Fitted by maximum
// likelihood: first phi = 1 (constant vs affine by the BIC test above),
// then a, b, phi sigma2 free; phi is kept only when 2 (LL_phi - LL_1) >
// log S and phi > 1 (never below the stated uncertainty). With sigmas given,
// a + b y_hat^2 from them is kept, and the held-out residuals choose by BIC
// (LL - k/2 log S) between nothing more, an excess a' + b' y_hat^2 (a', b'
// >= 0: e.g. bias the sigmas do not carry, k = 2), phi (k = 1) and both
// (k = 3). No leverage scaling: held-out residuals are new-sample errors. Stored as Model::se_inflation; the interval's variance is then
// phi se^2 + var_noise. With folds by incidence, phi is a variance estimated
// from G held-out incidences (the model error is shared within one), so it
// has G - 1 degrees of freedom, not S - dof: stored as the attribute
// se_inflation_dof = G - 1 (absent for random folds), which widens the
// interval's quantile where phi se^2 dominates (PredictInterval).
#pragma once

#include <Eigen/Core>
#include <vector>
#include <string>

#include "hshfit/fit.h"

namespace hshfit::internal {

// The chosen model of one channel.
struct ChannelNoise {
  double a = 0, b = 0;
  std::string kind;  // "constant" | "relative" | "affine"
  double ll_constant = 0, ll_affine = 0;  // training log-likelihoods (residual models)
  // Held-out residuals (FitChannelNoiseHeldOut): the factor phi >= 1 on the
  // coefficient variance, and the log-likelihoods of phi = 1 and phi free.
  double inflation = 1;
  double ll_nominal = 0, ll_inflated = 0;
};

// Model (1) of one channel: z_s the squared residuals (from_sigma false) or
// the given variances sigma_y,s^2 (from_sigma true), g_s = y_hat_s^2; dof the
// fit's degrees of freedom (residual models are scaled by S / (S - dof)).
ChannelNoise FitChannelNoise(const Eigen::VectorXd& z, const Eigen::VectorXd& g, bool from_sigma, double dof);

// Model (3) of one channel from held-out residuals: z_s their squares, g_s =
// y_hat_s^2 (the full fit's), h_s the fold leverages (held_out_residuals.h),
// sigma2 the fit's residual variance (Model::sigma2). `from_sigma`: the
// noise model (1) already fitted to the given sigmas (a, b kept, plus an
// excess when the held-out residuals call for one), else a, b are fitted here.
ChannelNoise FitChannelNoiseHeldOut(const Eigen::VectorXd& z, const Eigen::VectorXd& g, const Eigen::VectorXd& h,
                                    double sigma2, const ChannelNoise* from_sigma);

// Fits (1) for every channel of a finished fit of `data` and records it in
// rep->model (noise, strings["noise_model"]).
void FitNoiseModel(const Measurements& data, const FitOptions& options, FitReport* rep);

}  // namespace hshfit::internal
