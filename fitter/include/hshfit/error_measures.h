// Error measures of predictions against values (CONVENTIONS.md section 5):
//   rms     = sqrt(mean((f_hat - f)^2))
//   nrmse   = ||f_hat - f|| / ||f||
//   rel_rms = sqrt(mean(((f_hat - f) / f)^2)) over samples with f > 0
//   max_rel = max |f_hat - f| / f over samples with f > 0
#pragma once

#include <Eigen/Core>

namespace hshfit {

struct ErrorMeasures {
  double rms = 0, nrmse = 0, rel_rms = 0, max_rel = 0;
  Eigen::Index n = 0;
};

ErrorMeasures MeasureErrors(const Eigen::VectorXd& predicted, const Eigen::VectorXd& truth);

}  // namespace hshfit
