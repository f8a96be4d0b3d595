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

// The sums behind ErrorMeasures, for samples seen in parts (row blocks, or
// the processes of a distributed fit): sum (f_hat - f)^2, sum f^2,
// sum ((f_hat - f) / f)^2 and max |f_hat - f| / f over f > 0, and counts.
// Parts combine by Add; Measures() of the whole equals MeasureErrors of
// the concatenation up to the order of the additions.
struct ErrorSums {
  double d2 = 0, t2 = 0, rel2 = 0, max_rel = 0;
  Eigen::Index n = 0, n_positive = 0;
  void Add(const Eigen::VectorXd& predicted, const Eigen::VectorXd& truth);
  void Add(const ErrorSums& part);
  ErrorMeasures Measures() const;
};

}  // namespace hshfit
