#include "hshfit/fit_target.h"

#include <cmath>

#include "hshfit/model_evaluation.h"

namespace hshfit {

Eigen::MatrixXd TargetValues(const Measurements& data, Target target) {
  Eigen::MatrixXd y = data.BrdfValues();
  if (target != Target::kBrdf) y = TargetFactor(data.x, target).asDiagonal() * y;
  return y;
}

Eigen::VectorXd TargetRowWeights(const Measurements& data, Target target, bool use_sigma, int channel) {
  Eigen::VectorXd w;
  if (!use_sigma || data.sigma.size() == 0) return w;
  w = data.sigma.col(data.sigma.cols() == 1 ? 0 : channel).cwiseInverse();
  if (target != Target::kBrdf) w = w.cwiseQuotient(TargetFactor(data.x, target));
  if (data.quantity == Quantity::kBrdfCos) {
    // sigma is in the units of the stored values (f cos theta_o).
    for (Eigen::Index s = 0; s < data.size(); ++s) w[s] *= std::cos(data.x.theta_o[s]);
  }
  return w;
}

}  // namespace hshfit
