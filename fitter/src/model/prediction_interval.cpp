// PredictInterval (model_evaluation.h): the mean prediction's standard error
// and the fitted measurement noise, combined with a Student t quantile.
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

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

// nu_phi: the degrees of freedom of the model-error factor phi (attribute
// se_inflation_dof), 0 when absent (phi then shares nu).
double InflationDof(const Model& model) {
  const auto it = model.numbers.find("se_inflation_dof");
  if (it == model.numbers.end()) return 0;
  if (!(std::isfinite(it->second) && it->second >= 1))
    throw hsh::Error("PredictInterval: attribute se_inflation_dof must be finite and >= 1, got " +
                     std::to_string(it->second));
  return it->second;
}

// nu rounded down to 4 significant digits (so that a few distinct quantiles
// serve many samples; rounding down only widens the interval).
double RoundDownDof(double nu) {
  if (std::isinf(nu)) return nu;
  const double unit = std::pow(10.0, std::floor(std::log10(nu)) - 3);
  return std::max(1.0, std::floor(nu / unit) * unit);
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
  Eigen::MatrixXd half = out.quantile * (var_mean.array() + var_noise.array()).sqrt().matrix();
  // Welch-Satterthwaite where phi was estimated from few held-out incidences
  // (model_evaluation.h): nu_eff per sample, its quantile cached.
  if (const double nu_phi = InflationDof(model); nu_phi > 0 && model.se_inflation.size()) {
    std::map<double, double> quantiles;
    for (int c = 0; c < C; ++c) {
      if (!(model.se_inflation[c] > 1)) continue;
      for (Eigen::Index s = 0; s < x.size(); ++s) {
        const double vm = var_mean(s, c), vn = var_noise(s, c);
        const double denominator = vm * vm / nu_phi + (std::isinf(out.dof) ? 0.0 : vn * vn / out.dof);
        if (!(denominator > 0)) continue;
        const double nu = RoundDownDof(std::min((vm + vn) * (vm + vn) / denominator, out.dof));
        auto [it, fresh] = quantiles.try_emplace(nu, 0.0);
        if (fresh) it->second = Quantile(0.5 * (1 + level), nu);
        half(s, c) = it->second * std::sqrt(vm + vn);
      }
    }
  }
  out.lo = out.prediction - half;
  out.hi = out.prediction + half;
  return out;
}

}  // namespace hshfit
