// PredictInterval (model_evaluation.h): the mean prediction's standard error
// and the fitted measurement noise, combined with a Student t quantile.
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

#include "hsh/error.h"
#include "hshfit/model_evaluation.h"

namespace hshfit {
namespace {

// nu = n_samples - dof from the fit's attributes; infinity when absent or
// not positive (then the normal quantile is used).
double ResidualDof(const Model& model) {
  const auto n = model.numbers.find("n_samples"), d = model.numbers.find("dof");
  if (n == model.numbers.end() || d == model.numbers.end()) return std::numeric_limits<double>::infinity();
  const double nu = n->second - d->second;
  return nu > 0 && std::isfinite(nu) ? nu : std::numeric_limits<double>::infinity();
}

double Quantile(double p, double nu) {
  if (std::isinf(nu)) return boost::math::quantile(boost::math::normal(), p);
  return boost::math::quantile(boost::math::students_t(nu), p);
}

bool WeightedBySigma(const Model& model) {
  const auto w = model.strings.find("weighted");
  return w != model.strings.end() && w->second == "sigma";
}

}  // namespace

std::string PredictionIntervalUnavailable(const Model& model) {
  const int K = model.n_coefficients();
  if (model.covariance.rows() != K || model.covariance.cols() != K || model.sigma2.size() != model.n_channels())
    return "the model has no coefficient covariance (fitted without it, or too many coefficients)";
  if (model.noise.size() == 0 && WeightedBySigma(model))
    return "the model was fitted with sigmas but records no noise model (written before prediction intervals): "
           "refit it to get intervals";
  return "";
}

PredictionInterval PredictInterval(const Model& model, const hsh::DirectionPairs& x, double level) {
  if (!(level > 0 && level < 1))
    throw hsh::Error("PredictInterval: level must be in (0, 1), got " + std::to_string(level));
  if (const std::string why = PredictionIntervalUnavailable(model); !why.empty())
    throw hsh::Error("PredictInterval: " + why);
  const int C = model.n_channels();
  if (model.noise.size() && (model.noise.rows() != C || model.noise.cols() != 2 || !model.noise.allFinite() ||
                             (model.noise.array() < 0).any()))
    throw hsh::Error("PredictInterval: Model::noise must be C x 2 (a, b per channel), finite and >= 0");
  if (model.se_inflation.size() && (model.se_inflation.size() != C || !model.se_inflation.allFinite() ||
                                    (model.se_inflation.array() < 1).any()))
    throw hsh::Error("PredictInterval: Model::se_inflation must have C entries, finite and >= 1");
  PredictionInterval out;
  out.prediction = PredictBrdf(model, x);
  out.standard_error = PredictionStandardError(model, x);
  out.level = level;
  out.dof = ResidualDof(model);
  out.quantile = Quantile(0.5 * (1 + level), out.dof);
  // Noise variances in the fitted target's units (y = k f with the target
  // factor k, y_hat = k f_hat), then in BRDF units: var_f = var_y / k^2.
  const Eigen::ArrayXd cc = TargetFactor(x, model.target).array();
  Eigen::MatrixXd var_noise(x.size(), C);
  if (model.noise.size()) {
    for (int c = 0; c < C; ++c) {
      const Eigen::ArrayXd yhat = out.prediction.col(c).array() * cc;
      var_noise.col(c) = ((model.noise(c, 0) + model.noise(c, 1) * yhat.square()) / cc.square()).matrix();
    }
  } else {
    // sigma2 is the residual variance of the fitted target y.
    for (int c = 0; c < C; ++c) var_noise.col(c) = (model.sigma2[c] / cc.square()).matrix();
    out.note = "the model records no noise model (written before prediction intervals): intervals assume constant "
               "noise, the fit's residual variance sigma2";
  }
  // The coefficient variance times phi_c (model error from held-out
  // residuals, noise_model.h; 1 when the model records none).
  Eigen::MatrixXd var_mean = out.standard_error.array().square().matrix();
  if (model.se_inflation.size()) var_mean = var_mean * model.se_inflation.asDiagonal();
  const Eigen::MatrixXd half = out.quantile * (var_mean.array() + var_noise.array()).sqrt().matrix();
  out.lo = out.prediction - half;
  out.hi = out.prediction + half;
  return out;
}

}  // namespace hshfit
