#include "hshfit/error_measures.h"

#include <algorithm>
#include <cmath>

#include "hsh/error.h"

namespace hshfit {

ErrorMeasures MeasureErrors(const Eigen::VectorXd& predicted, const Eigen::VectorXd& truth) {
  HSH_CHECK(predicted.size() == truth.size(), "predictions and truth differ in length");
  ErrorMeasures e;
  e.n = truth.size();
  if (e.n == 0) return e;
  const Eigen::VectorXd d = predicted - truth;
  e.rms = std::sqrt(d.squaredNorm() / double(e.n));
  const double tn = truth.norm();
  e.nrmse = tn > 0 ? d.norm() / tn : 0.0;
  double rel2 = 0;
  Eigen::Index npos = 0;
  for (Eigen::Index s = 0; s < e.n; ++s) {
    if (truth[s] > 0) {
      const double r = d[s] / truth[s];
      rel2 += r * r;
      e.max_rel = std::max(e.max_rel, std::abs(r));
      ++npos;
    }
  }
  e.rel_rms = npos ? std::sqrt(rel2 / double(npos)) : 0.0;
  return e;
}

}  // namespace hshfit
