// Evaluating a fitted model: BRDF values (whatever the fitted target) and
// their standard errors from the coefficient covariance.
#pragma once

#include <Eigen/Core>
#include <string>

#include "hsh/direction.h"
#include "hshfit/model.h"

namespace hshfit {

// f(u_i, u_o) per channel: S x C (the log link's exp applied). The fitted
// quantity is divided by the target factor (TargetFactor: cos theta_i cos
// theta_o for brdf-coscos, clamped at 1e-6 so the horizon stays finite).
Eigen::MatrixXd PredictBrdf(const Model& model, const hsh::DirectionPairs& x);

// Standard error of PredictBrdf: sqrt(a^T Cov_c a) per sample and channel,
// Cov_c = model.covariance * model.sigma2[c] (log link: y_hat sqrt(a^T Cov_c a),
// the first-order error of exp). Empty if the model has no covariance.
Eigen::MatrixXd PredictionStandardError(const Model& model, const hsh::DirectionPairs& x);

// A prediction interval at `level` for ONE NEW MEASUREMENT of f at each x
// (CONVENTIONS 5), per sample and channel, in BRDF units (sr^-1):
//   lo, hi = f_hat_c(x) -+ t_{(1+level)/2, nu} sqrt(phi_c se_c(x)^2 + var_noise,c(x))
// with phi_c >= 1 the model's factor on the coefficient variance for model
// error (Model::se_inflation, fitted to held-out residuals; 1 when absent),
// se the standard error of the mean prediction (PredictionStandardError),
// var_noise,c(x) = (a_c + b_c y_hat_c(x)^2) / k(x)^2 the model's noise model
// (Model::noise, fitted by Fit, in the fitted target's units: y_hat = k f_hat,
// k = cos theta_i cos theta_o for brdf-coscos, else 1), t the Student t quantile with nu = n_samples - dof of the fit
// (the model's attributes; the normal quantile when they are absent). When
// phi_c > 1 was estimated from G held-out incidences (attribute
// se_inflation_dof = nu_phi = G - 1), the two variances have different
// degrees of freedom and t takes the Welch-Satterthwaite nu per sample:
//   nu_eff = (v_m + v_n)^2 / (v_m^2 / nu_phi + v_n^2 / nu),
//   v_m = phi_c se_c^2, v_n = var_noise,c
// (nu_eff rounded down to 4 significant digits; the interval only widens). It
// covers a new measurement under the fitted noise model and the model error
// that held-out residuals show, not bias beyond it (docs/INTERVALS.md). A model without Model::noise (files written before it)
// falls back to constant noise sigma2[c] in the fitted target's units (divided
// by (cos theta_i cos theta_o)^2 for brdf-coscos), and says so in `note`.
struct PredictionInterval {
  Eigen::MatrixXd prediction;      // S x C, PredictBrdf
  Eigen::MatrixXd standard_error;  // S x C, PredictionStandardError
  Eigen::MatrixXd lo, hi;          // S x C
  double level = 0, quantile = 0;  // t_{(1+level)/2, nu}; per sample >= this with se_inflation_dof
  double dof = 0;                  // nu (infinity: the normal quantile)
  std::string note;                // non-empty for the constant-noise fallback
};

// Empty when PredictInterval can run on `model`, else why not (no covariance;
// fitted with sigmas but no noise model recorded).
std::string PredictionIntervalUnavailable(const Model& model);

// Throws hsh::Error when level is not in (0, 1) (NaN included), when
// PredictionIntervalUnavailable says why not, or for a malformed model.
PredictionInterval PredictInterval(const Model& model, const hsh::DirectionPairs& x, double level);

// The design matrix of the model's functions (its own index, which may be a
// subset of the full basis) at x, without the target factor.
Eigen::MatrixXd ModelDesignMatrix(const Model& model, const hsh::DirectionPairs& x);

// cos theta_i cos theta_o per sample, clamped below at 1e-6.
Eigen::VectorXd CosCos(const hsh::DirectionPairs& x);

// The target factor k per sample, y = k f (model.h, Target): 1 for brdf,
// CosCos(x) for brdf-coscos, sqrt(cos^2 theta_i + eps^2) sqrt(cos^2 theta_o +
// eps^2) for brdf-coscos-soft.
Eigen::VectorXd TargetFactor(const hsh::DirectionPairs& x, Target target);

}  // namespace hshfit
