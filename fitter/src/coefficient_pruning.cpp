// Coefficient pruning by greedy backward elimination in blocks, scored by
// cross-validation (coefficient_pruning.h), and the fit of the kept functions.
#include "hshfit/coefficient_pruning.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "cv_problem.h"
#include "hsh/error.h"
#include "hshfit/error_measures.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/physical_checks.h"

namespace hshfit {
namespace {

// Singular values below this fraction of the largest count as zero for the
// reported rank (as fit.cpp's kRankThreshold).
constexpr double kRankThreshold = 1e-7;
// Largest model for which the covariance is kept (as fit.cpp).
constexpr int kMaxCovarianceSize = 3000;

std::string Format(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

Pruning PruneCoefficients(const Measurements& data, hsh::Family family, int order, Target target, double lambda,
                          const std::vector<int>& fold, int n_folds, const PruningOptions& options) {
  HSH_CHECK(options.drop_fraction > 0 && options.drop_fraction < 1, "drop_fraction must be in (0, 1)");
  const internal::ScoreSetup setup = internal::MakeScoreSetup(data, fold, n_folds, options.score_max_theta);
  const auto basis = hsh::MakeBasis(family, order);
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

FitReport FitKept(const Measurements& data, hsh::Family family, int order, Target target, double lambda,
                  const std::vector<hsh::BasisIndex>& kept, const std::vector<int>& fold, int n_folds,
                  bool use_sigma, bool physical_checks) {
  const auto t0 = std::chrono::steady_clock::now();
  const internal::ScoreSetup setup = internal::MakeScoreSetup(data, fold, n_folds, hsh::kPi);
  const auto basis = hsh::MakeBasis(family, order);
  const internal::CvProblem cv(data, *basis, target, setup, use_sigma);
  std::vector<int> cols = cv.ColumnsOf(kept);
  std::sort(cols.begin(), cols.end());
  const Eigen::Index S = data.size();
  const int C = data.n_channels(), K = static_cast<int>(cols.size());

  FitReport rep;
  rep.n_samples = S;
  rep.lambda = lambda;
  rep.lambda_rule = "fixed";
  Model& m = rep.model;
  m.family = family;
  m.order = order;
  m.target = target;
  for (int c : cols) m.index.push_back(basis->index()[c]);
  m.channels = data.channels;
  m.lambda = lambda;
  m.solver = "llt";  // normal equations (eigen pseudo-inverse where not positive definite)

  const Eigen::MatrixXd G = cv.Gram(cols), B = cv.Rhs(cols);
  Eigen::VectorXd pen(K);
  for (int j = 0; j < K; ++j) pen[j] = lambda * double(S) * cv.penalty_weights()[cols[j]];
  Eigen::MatrixXd Ninv;
  m.coefficients = internal::SolvePenalised(G, pen, B, &Ninv);
  {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G, Eigen::EigenvaluesOnly);
    const Eigen::VectorXd sv = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    const double smax = sv.maxCoeff(), smin = sv.minCoeff();
    rep.condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
    rep.rank = static_cast<int>((sv.array() > kRankThreshold * smax).count());
  }
  const Eigen::MatrixXd NG = Ninv * G;
  rep.dof = NG.trace();
  const Eigen::MatrixXd f = data.BrdfValues();
  const Eigen::MatrixXd fit = PredictBrdf(m, data.x);
  double rss_all = 0;
  m.sigma2.resize(C);
  for (int c = 0; c < C; ++c) {
    const Eigen::VectorXd cc = m.coefficients.col(c);
    const double rss = std::max(0.0, cv.yy()[c] - 2 * cc.dot(B.col(c)) + cc.dot(G * cc));
    rss_all += rss;
    ChannelFit ch;
    ch.name = data.channels[c];
    ch.train = MeasureErrors(fit.col(c), f.col(c));
    const double dfree = double(S) - rep.dof;
    ch.sigma2 = dfree > 0 ? rss / dfree : std::numeric_limits<double>::quiet_NaN();
    m.sigma2[c] = cv.weighted() ? 1.0 : (std::isfinite(ch.sigma2) ? ch.sigma2 : 0.0);
    rep.channels.push_back(ch);
  }
  rep.residual_energy_fraction = rss_all / std::max(cv.yy().sum(), 1e-300);
  if (K <= kMaxCovarianceSize) m.covariance = NG * Ninv;  // N^-1 G N^-1

  const Eigen::MatrixXd held = cv.HeldOutBrdf(cols, lambda);
  for (int c = 0; c < C; ++c) rep.validation.push_back(MeasureErrors(held.col(c), f.col(c)));
  rep.validation_folds = std::to_string(n_folds) + " folds";
  m.numbers["validation_rel_rms"] = 0;
  m.numbers["validation_nrmse"] = 0;
  for (const auto& e : rep.validation) {
    m.numbers["validation_rel_rms"] += e.rel_rms / C;
    m.numbers["validation_nrmse"] += e.nrmse / C;
  }

  if (physical_checks) {
    rep.physics = CheckPhysics(m, data);
    rep.physics_checked = true;
    if (rep.physics.min_value < 0)
      rep.warnings.push_back("model is negative somewhere (min " + Format(rep.physics.min_value) + " sr^-1 on " +
                             Format(100 * rep.physics.negative_fraction) + " % of the check grid)");
    if (rep.physics.albedo_max > 1)
      rep.warnings.push_back("directional albedo exceeds 1 (max " + Format(rep.physics.albedo_max) +
                             " at theta_i = " + Format(rep.physics.albedo_max_theta_i * 180 / hsh::kPi) + " deg)");
    m.numbers["check_min_value"] = rep.physics.min_value;
    m.numbers["check_albedo_max"] = rep.physics.albedo_max;
    m.numbers["check_far_fraction"] = rep.physics.far_fraction;
  }
  m.numbers["n_samples"] = double(S);
  m.numbers["condition"] = rep.condition;
  m.numbers["rank"] = rep.rank;
  m.numbers["dof"] = rep.dof;
  m.numbers["residual_energy_fraction"] = rep.residual_energy_fraction;
  m.numbers["pruned_from"] = basis->size();
  m.numbers["train_rms"] = 0;
  m.numbers["train_nrmse"] = 0;
  m.numbers["train_rel_rms"] = 0;
  for (const auto& ch : rep.channels) {
    m.numbers["train_rms"] += ch.train.rms / C;
    m.numbers["train_nrmse"] += ch.train.nrmse / C;
    m.numbers["train_rel_rms"] += ch.train.rel_rms / C;
  }
  m.strings["regulariser"] = ToString(Regulariser::kSmoothness);
  m.strings["lambda_rule"] = rep.lambda_rule;
  m.strings["weighted"] = cv.weighted() ? "sigma" : "none";
  std::string warn;
  for (const auto& s : rep.warnings) warn += (warn.empty() ? "" : "; ") + s;
  if (!warn.empty()) m.strings["warnings"] = warn;
  rep.time_total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.numbers["time_s"] = rep.time_total_s;
  return rep;
}

}  // namespace hshfit
