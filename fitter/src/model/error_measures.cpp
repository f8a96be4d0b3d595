#include "hshfit/error_measures.h"

#include <algorithm>
#include <cmath>

#include "hsh/error.h"

namespace hshfit {

ErrorMeasures MeasureErrors(const Eigen::VectorXd& predicted, const Eigen::VectorXd& truth) {
  ErrorSums sums;
  sums.Add(predicted, truth);
  return sums.Measures();
}

void ErrorSums::Add(const Eigen::VectorXd& predicted, const Eigen::VectorXd& truth) {
  HSH_CHECK(predicted.size() == truth.size(), "predictions and truth differ in length");
  const Eigen::VectorXd d = predicted - truth;
  d2 += d.squaredNorm();
  t2 += truth.squaredNorm();
  n += truth.size();
  for (Eigen::Index s = 0; s < truth.size(); ++s) {
    if (truth[s] > 0) {
      const double r = d[s] / truth[s];
      rel2 += r * r;
      max_rel = std::max(max_rel, std::abs(r));
      ++n_positive;
    }
  }
}

void ErrorSums::Add(const ErrorSums& part) {
  d2 += part.d2;
  t2 += part.t2;
  rel2 += part.rel2;
  max_rel = std::max(max_rel, part.max_rel);
  n += part.n;
  n_positive += part.n_positive;
}

ErrorMeasures ErrorSums::Measures() const {
  ErrorMeasures e;
  e.n = n;
  if (n == 0) return e;
  e.rms = std::sqrt(d2 / double(n));
  e.nrmse = t2 > 0 ? std::sqrt(d2) / std::sqrt(t2) : 0.0;
  e.rel_rms = n_positive ? std::sqrt(rel2 / double(n_positive)) : 0.0;
  e.max_rel = max_rel;
  return e;
}

}  // namespace hshfit
