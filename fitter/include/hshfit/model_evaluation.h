// Evaluating a fitted model: BRDF values (whatever the fitted target) and
// their standard errors from the coefficient covariance.
#pragma once

#include <Eigen/Core>

#include "hsh/direction.h"
#include "hshfit/model.h"

namespace hshfit {

// f(u_i, u_o) per channel: S x C (the log link's exp applied). For target brdf-coscos the fitted
// quantity is divided by cos theta_i cos theta_o (clamped at 1e-6 so the
// horizon stays finite).
Eigen::MatrixXd PredictBrdf(const Model& model, const hsh::DirectionPairs& x);

// Standard error of PredictBrdf: sqrt(a^T Cov_c a) per sample and channel,
// Cov_c = model.covariance * model.sigma2[c] (log link: y_hat sqrt(a^T Cov_c a),
// the first-order error of exp). Empty if the model has no covariance.
Eigen::MatrixXd PredictionStandardError(const Model& model, const hsh::DirectionPairs& x);

// The design matrix of the model's functions (its own index, which may be a
// subset of the full basis) at x, without the target factor.
Eigen::MatrixXd ModelDesignMatrix(const Model& model, const hsh::DirectionPairs& x);

// cos theta_i cos theta_o per sample, clamped below at 1e-6.
Eigen::VectorXd CosCos(const hsh::DirectionPairs& x);

}  // namespace hshfit
