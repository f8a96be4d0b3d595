// Coefficient pruning by greedy backward elimination in blocks, scored by
// cross-validation (coefficient_pruning.h), and the fit of the kept functions.
#include "hshfit/coefficient_pruning.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "internal/cv_problem.h"
#include "hsh/error.h"
#include "hshfit/error_measures.h"
#include "hshfit/fit.h"
#include "hshfit/model_evaluation.h"

namespace hshfit {

Pruning PruneCoefficients(const Measurements& data, hsh::Family family, int order, Target target, double lambda,
                          const std::vector<int>& fold, int n_folds, const PruningOptions& options) {
  HSH_CHECK(options.drop_fraction > 0 && options.drop_fraction < 1, "drop_fraction must be in (0, 1)");
  const internal::ScoreSetup setup = internal::MakeScoreSetup(data, fold, n_folds, options.score_max_theta);
  const auto basis = hsh::MakeBasis(family, order, hsh::Part::kReciprocal, options.theta_h_warp, options.caps);
  const internal::CvProblem cv(data, *basis, target, setup, options.use_sigma);
  const int C = data.n_channels();

  std::vector<int> cols = internal::FirstColumns(basis->size());
  std::vector<std::vector<int>> sets;
  Pruning p;
  auto score = [&](const std::vector<int>& c) {
    const internal::CvScore s = internal::ScoreOf(setup, C, cv.FoldErrors(c, lambda));
    p.path.push_back({static_cast<int>(c.size()), s.score, s.se});
    sets.push_back(c);
  };
  score(cols);
  const double stop = p.path[0].score + options.stop_se * p.path[0].score_se;
  while (cols.size() > 1 && p.path.back().score <= stop) {
    Eigen::MatrixXd se;
    const Eigen::MatrixXd c = cv.FitAll(cols, lambda, &se);
    std::vector<double> t(cols.size());
    for (size_t j = 0; j < cols.size(); ++j) {
      double v = 0;
      for (int ch = 0; ch < C; ++ch) {
        const double a = std::abs(c(j, ch));
        v = std::max(v, se(j, ch) > 0 ? a / se(j, ch) : (a > 0 ? 1e300 : 0.0));
      }
      t[j] = v;
    }
    const size_t n_drop = std::max<size_t>(1, static_cast<size_t>(std::ceil(options.drop_fraction * cols.size())));
    std::vector<size_t> order_t(cols.size());
    std::iota(order_t.begin(), order_t.end(), 0);
    std::stable_sort(order_t.begin(), order_t.end(), [&](size_t a, size_t b) { return t[a] < t[b]; });
    std::vector<bool> drop(cols.size(), false);
    for (size_t k = 0; k < std::min(n_drop, cols.size() - 1); ++k) drop[order_t[k]] = true;
    std::vector<int> next;
    for (size_t j = 0; j < cols.size(); ++j)
      if (!drop[j]) next.push_back(cols[j]);
    cols = std::move(next);
    score(cols);
  }
  // The smallest set within one SE of the path's best and of start + SE.
  size_t best = 0;
  for (size_t k = 1; k < p.path.size(); ++k)
    if (p.path[k].score < p.path[best].score) best = k;
  const double threshold = std::min(p.path[best].score + p.path[best].score_se,
                                    p.path[0].score + options.tolerance_se * p.path[0].score_se);
  size_t chosen = 0;
  for (size_t k = 0; k < p.path.size(); ++k)
    if (p.path[k].score <= threshold && p.path[k].n_coefficients < p.path[chosen].n_coefficients) chosen = k;
  for (int c : sets[chosen]) p.kept.push_back(basis->index()[c]);
  p.n_before = p.path[0].n_coefficients;
  p.n_after = p.path[chosen].n_coefficients;
  p.score_before = p.path[0].score;
  p.score_se_before = p.path[0].score_se;
  p.score_after = p.path[chosen].score;
  p.score_se_after = p.path[chosen].score_se;
  return p;
}

}  // namespace hshfit
