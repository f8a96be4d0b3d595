#include "internal/log_link_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/subset_basis.h"
#include "internal/symmetric_eigen.h"
#include "internal/ceres_pieces.h"

namespace hshfit::internal {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Largest eta accepted in a trial step: exp(700) ~ 1e304. Larger steps are
// reported to Ceres as failed evaluations, which shrinks the trust region.
constexpr double kMaxEta = 700;
// Singular values below this fraction of the largest count as zero for the
// reported rank (as the linear fit's).
constexpr double kRankThreshold = 1e-7;
// Largest basis for which the covariance is kept (as the linear fit's).
constexpr int kMaxCovarianceSize = 3000;

// r = w (exp(a . c) - y) for one sample; dr/dc = w exp(a . c) a.
class LogLinkRow final : public ceres::CostFunction {
 public:
  LogLinkRow(const double* row, int p, double y, double w) : row_(row), p_(p), y_(y), w_(w) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(p);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* c = parameters[0];
    double eta = 0;
    for (int j = 0; j < p_; ++j) eta += row_[j] * c[j];
    if (!(eta <= kMaxEta)) return false;
    const double e = std::exp(eta);
    residuals[0] = w_ * (e - y_);
    if (jacobians && jacobians[0]) {
      const double g = w_ * e;
      for (int j = 0; j < p_; ++j) jacobians[0][j] = g * row_[j];
    }
    return true;
  }

 private:
  const double* row_;
  int p_;
  double y_, w_;
};

// The start: weighted linear least squares of log(max(y, floor)) with rows
// weighted by w_s max(y_s, floor), the penalty as given.
Eigen::VectorXd LogSpaceStart(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                              const Eigen::VectorXd& penalty) {
  const double ymax = y.maxCoeff();
  if (!(ymax > 0)) throw hsh::Error("log link: the fitted values are nowhere positive");
  const Eigen::VectorXd yc = y.cwiseMax(kLogFloor * ymax);
  Eigen::VectorXd rw = yc;
  if (w.size()) rw = rw.cwiseProduct(w);
  // Scale-free weights: the penalty is relative to the mean squared row weight.
  rw /= std::sqrt(rw.squaredNorm() / double(rw.size()));
  const Eigen::MatrixXd Aw = rw.asDiagonal() * A;
  const Eigen::VectorXd z = rw.cwiseProduct(yc.array().log().matrix());
  SolverOptions qr;
  qr.solver = Solver::kCod;
  return SolveLeastSquares(Aw, z, penalty, qr).coefficients;
}

// Residuals w (exp(A c) - y).
Eigen::VectorXd Residuals(const Eigen::MatrixXd& A, const Eigen::VectorXd& c, const Eigen::VectorXd& y,
                          const Eigen::VectorXd& w) {
  Eigen::VectorXd r = (A * c).array().exp().matrix() - y;
  if (w.size()) r = r.cwiseProduct(w);
  return r;
}

// Objective (1) without a robust loss; infinite where exp overflows.
double Cost(const Eigen::MatrixXd& A, const Eigen::VectorXd& c, const Eigen::VectorXd& y, const Eigen::VectorXd& w,
            const Eigen::VectorXd& penalty) {
  if (!((A * c).array() <= kMaxEta).all()) return std::numeric_limits<double>::infinity();
  return Residuals(A, c, y, w).squaredNorm() + penalty.dot(c.cwiseAbs2());
}

// The level-only start: the best multiple of the first column of log of
// the weighted mean of y (exp(A c) then stays within the data's range).
Eigen::VectorXd ConstantStart(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& w) {
  const Eigen::VectorXd w2 = w.size() ? Eigen::VectorXd(w.cwiseAbs2()) : Eigen::VectorXd::Ones(y.size());
  const double mean = std::max(w2.dot(y) / w2.sum(), kLogFloor * y.maxCoeff());
  Eigen::VectorXd c = Eigen::VectorXd::Zero(A.cols());
  const double a2 = A.col(0).squaredNorm();
  if (a2 > 0) c[0] = std::log(mean) * A.col(0).sum() / a2;
  return c;
}

// The whole fit's basis: every function of the order, or options.columns.
std::unique_ptr<hsh::Basis> LogLinkBasis(const FitOptions& options) {
  if (options.columns.empty())
    return hsh::MakeBasis(options.family, options.order, hsh::Part::kReciprocal, options.theta_h_warp, options.caps);
  return MakeSubsetBasis(options.family, options.order, options.columns, options.theta_h_warp, options.caps);
}

}  // namespace

LogLinkSolution SolveLogLink(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                             const Eigen::VectorXd& penalty, const SolverOptions& options) {
  const int P = static_cast<int>(A.cols());
  const Eigen::Index S = A.rows();
  HSH_CHECK(y.size() == S && (w.size() == 0 || w.size() == S) && penalty.size() == P, "log link: shapes");
  LogLinkSolution sol;
  // The log-space fit is the good start when log y is well represented; where
  // it is not (a sharp lobe in an unwarped basis), its exp overshoots by
  // orders of magnitude between the samples' lobe values and LM stalls far
  // from the optimum. Of it and the level-only start, the lower cost.
  Eigen::VectorXd c = LogSpaceStart(A, y, w, penalty);
  {
    const Eigen::VectorXd c0 = ConstantStart(A, y, w);
    if (Cost(A, c0, y, w, penalty) < Cost(A, c, y, w, penalty)) {
      c = c0;
      sol.start = "level";
    }
  }
  const RowMajor rows = A;

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;  // J is as ill-conditioned as A: no normal equations
  // From the log-space start a few to a hundred LM steps (measured 26 and
  // ~130 at halfdiff-hsh order 6 on a sharp lobe, warp 0.35 and 0.5); 1e-10
  // relative change of the cost is far below the noise of any measurement.
  so.max_num_iterations = options.max_iterations > 0 ? options.max_iterations : 200;
  so.function_tolerance = 1e-10;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-10;
  so.num_threads = 2;
  so.logging_type = ceres::SILENT;

  double scale = options.loss_scale;
  if (options.loss != Loss::kNone && scale <= 0) scale = std::max(1.4826 * internal::MedianAbs(Residuals(A, c, y, w)), 1e-300);
  // With an automatic scale, alternate the robust fit with re-estimating
  // the scale from its residuals (1.4826 MAD), as the linear Ceres solvers do.
  const int rounds = (options.loss != Loss::kNone && options.loss_scale <= 0) ? 6 : 1;
  for (int round = 0; round < rounds; ++round) {
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (Eigen::Index s = 0; s < S; ++s) {
      ceres::LossFunction* loss = nullptr;
      if (options.loss == Loss::kHuber) loss = new ceres::HuberLoss(scale);
      if (options.loss == Loss::kCauchy) loss = new ceres::CauchyLoss(scale);
      problem.AddResidualBlock(new LogLinkRow(rows.row(s).data(), P, y[s], w.size() ? w[s] : 1.0), loss, c.data());
    }
    if (auto* pb = internal::MakePenaltyBlock(penalty)) problem.AddResidualBlock(pb, nullptr, c.data());
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (!summary.IsSolutionUsable()) throw hsh::Error("log link: Ceres failed: " + summary.message);
    sol.iterations += static_cast<int>(summary.iterations.size());
    sol.converged = summary.termination_type == ceres::CONVERGENCE;
    sol.message = summary.BriefReport();
    if (rounds > 1) {
      const double next = std::max(1.4826 * internal::MedianAbs(Residuals(A, c, y, w)), 1e-300);
      const bool settled = std::abs(next - scale) <= 0.02 * scale;
      scale = next;
      if (settled) break;
    }
  }
  sol.coefficients = c;
  return sol;
}

FitReport FitLogLink(const Measurements& data, const FitOptions& options) {
  const auto t0 = Clock::now();
  auto progress = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  const auto basis = LogLinkBasis(options);
  const int P = basis->size();
  const Eigen::Index S = data.size();
  const int C = data.n_channels();
  const Eigen::MatrixXd Y = TargetValues(data, options.target);
  const Eigen::VectorXd w = FitRowWeights(data, options);
  const bool weighted = w.size() > 0;
  const Eigen::VectorXd penalty = (options.lambda * double(S)) * PenaltyWeights(basis->index(), options.regulariser);

  progress("building design", 0.0);
  const auto tb = Clock::now();
  const Eigen::MatrixXd A = BuildDesignMatrix(*basis, data.x);
  FitReport rep;
  rep.time_build_s = Seconds(tb);
  progress("building design", 1.0);
  rep.n_samples = S;
  if (S < P)
    rep.warnings.push_back(std::to_string(S) + " samples for " + std::to_string(P) +
                           " coefficients: the data cannot determine the model without regularisation");

  // Levenberg-Marquardt per channel.
  progress("solving (log link)", 0.0);
  const auto ts = Clock::now();
  Eigen::MatrixXd coef(P, C);
  int iterations = 0;
  std::string starts;
  for (int c = 0; c < C; ++c) {
    const LogLinkSolution sol = SolveLogLink(A, Y.col(c), w, penalty, options.solver);
    coef.col(c) = sol.coefficients;
    iterations += sol.iterations;
    starts += (c ? "," : "") + sol.start;
    if (!sol.converged)
      rep.warnings.push_back("log link: Levenberg-Marquardt stopped before converging for channel " +
                             data.channels[c] + " (" + sol.message + ")");
    progress("solving (log link)", double(c + 1) / C);
  }
  rep.time_solve_s = Seconds(ts);

  // Statistics at the solution from the Jacobian J = W diag(y_hat) A of
  // channel 0: eigen-decomposition of J^T J (condition, rank) and of
  // N = J^T J + diag(penalty) (dof, covariance), as the linear fit does.
  const Eigen::MatrixXd Yhat = (A * coef).array().exp().matrix();
  Eigen::VectorXd jw = Yhat.col(0);
  if (weighted) jw = jw.cwiseProduct(w);
  const Eigen::MatrixXd J = jw.asDiagonal() * A;
  const Eigen::MatrixXd G = Gram(J);
  const SymmetricEigen eigG = EigenDecompose(G, false);
  {
    const Eigen::VectorXd sv = eigG.values.cwiseMax(0.0).cwiseSqrt();
    const double smax = sv.maxCoeff(), smin = sv.minCoeff();
    rep.condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
    rep.rank = static_cast<int>((sv.array() > kRankThreshold * smax).count());
  }
  Eigen::MatrixXd N = G;
  N.diagonal() += penalty;
  const SymmetricEigen eigN = EigenDecompose(N, true);
  const double evmax = eigN.values.maxCoeff();
  Eigen::VectorXd inv(P);
  for (int k = 0; k < P; ++k) inv[k] = eigN.values[k] > 1e-14 * evmax ? 1.0 / eigN.values[k] : 0.0;
  const Eigen::MatrixXd Ninv = eigN.vectors * inv.asDiagonal() * eigN.vectors.transpose();
  const Eigen::MatrixXd NinvG = Ninv * G;
  rep.dof = NinvG.trace();
  rep.lambda = options.lambda;
  rep.lambda_rule = ToString(LambdaRule::kFixed);
  if (rep.rank < P && options.lambda == 0)
    rep.warnings.push_back("log link: the Jacobian is rank deficient (rank " + std::to_string(rep.rank) + " of " +
                           std::to_string(P) + "): coefficients are not determined by the data; use --lambda or a lower order");

  Model& m = rep.model;
  m.family = options.family;
  m.order = options.order;
  m.theta_h_warp = options.theta_h_warp;
  m.caps = basis->degree_caps();
  m.target = options.target;
  m.link = Link::kLog;
  m.index = basis->index();
  if (!options.columns.empty())
    m.numbers["pruned_from"] = hsh::BasisSize(options.family, options.order, hsh::Part::kReciprocal, options.caps);
  m.coefficients = coef;
  m.channels = data.channels;
  m.lambda = options.lambda;
  m.solver = "ceres-levenberg-marquardt";
  m.numbers["link_iterations"] = iterations;
  m.strings["link_start"] = starts;  // per channel: log-space or level
  m.sigma2.resize(C);
  const Eigen::MatrixXd f = data.BrdfValues();
  Eigen::MatrixXd fhat = Yhat;
  if (options.target != Target::kBrdf) fhat = TargetFactor(data.x, options.target).cwiseInverse().asDiagonal() * fhat;
  double rss_total = 0, yy_total = 0;
  for (int c = 0; c < C; ++c) {
    Eigen::VectorXd r = Yhat.col(c) - Y.col(c), yw = Y.col(c);
    if (weighted) {
      r = r.cwiseProduct(w);
      yw = yw.cwiseProduct(w);
    }
    ChannelFit ch;
    ch.name = data.channels[c];
    ch.train = MeasureErrors(fhat.col(c), f.col(c));
    const double dfree = double(S) - rep.dof;
    ch.sigma2 = dfree > 0 ? r.squaredNorm() / dfree : std::numeric_limits<double>::quiet_NaN();
    m.sigma2[c] = weighted ? 1.0 : (std::isfinite(ch.sigma2) ? ch.sigma2 : 0.0);
    rss_total += r.squaredNorm();
    yy_total += yw.squaredNorm();
    rep.channels.push_back(ch);
  }
  rep.residual_energy_fraction = rss_total / std::max(yy_total, 1e-300);
  if (options.covariance && P <= kMaxCovarianceSize) {
    Eigen::MatrixXd cov = NinvG * Ninv;
    m.covariance = 0.5 * (cov + cov.transpose());
  }
  if (C > 1) rep.warnings.push_back("log link: the stored covariance is channel 0's (its Jacobian)");
  m.strings["weighted"] = weighted ? "sigma" : "none";

  if (options.validate) {
    progress("validating", 0.0);
    int n_folds = 0;
    std::vector<int> fold = options.validation_fold;
    if (fold.empty()) {
      fold = MakeFolds(data.x, options.fold_kind, options.folds, hsh::IsIsotropic(options.family), options.seed,
                       &n_folds);
    } else {
      if (static_cast<Eigen::Index>(fold.size()) != S)
        throw hsh::Error("fit: " + std::to_string(fold.size()) + " validation folds for " + std::to_string(S) +
                         " samples");
      n_folds = *std::max_element(fold.begin(), fold.end()) + 1;
    }
    Eigen::MatrixXd held(S, C);
    for (int k = 0; k < n_folds; ++k) {
      std::vector<Eigen::Index> train, test;
      for (Eigen::Index s = 0; s < S; ++s) (fold[s] == k ? test : train).push_back(s);
      if (test.empty()) continue;
      const Eigen::MatrixXd At = A(train, Eigen::all);
      const Eigen::VectorXd wt = weighted ? Eigen::VectorXd(w(train)) : Eigen::VectorXd();
      const Eigen::VectorXd pen = (options.lambda * double(train.size())) * PenaltyWeights(basis->index(), options.regulariser);
      for (int c = 0; c < C; ++c) {
        const Eigen::VectorXd yt = Y(train, c);
        const LogLinkSolution sol = SolveLogLink(At, yt, wt, pen, options.solver);
        held(test, c) = (A(test, Eigen::all) * sol.coefficients).array().exp().matrix();
      }
      progress("validating", double(k + 1) / n_folds);
    }
    if (options.target != Target::kBrdf) held = TargetFactor(data.x, options.target).cwiseInverse().asDiagonal() * held;
    for (int c = 0; c < C; ++c) rep.validation.push_back(MeasureErrors(held.col(c), f.col(c)));
    rep.validation_folds = std::to_string(n_folds) + " " + ToString(options.fold_kind) + " folds";
    m.numbers["validation_rel_rms"] = 0;
    m.numbers["validation_nrmse"] = 0;
    for (const auto& e : rep.validation) {
      m.numbers["validation_rel_rms"] += e.rel_rms / C;
      m.numbers["validation_nrmse"] += e.nrmse / C;
    }
    m.strings["validation_folds"] = rep.validation_folds;
  }

  PhysicalCheck physics;
  if (options.physical_checks) {
    progress("physical checks", 0.0);
    physics = CheckPhysics(m, data);
    progress("physical checks", 1.0);
  }
  FinishFitReport(&rep, options, options.physical_checks ? &physics : nullptr, Seconds(t0));
  return rep;
}

}  // namespace hshfit::internal
