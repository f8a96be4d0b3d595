#include "hshfit/fit.h"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <sstream>

#include "enum_names.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/tsqr.h"
#include "symmetric_eigen.h"

namespace hshfit {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Largest basis for which the covariance is kept (K x K doubles in the file).
constexpr int kMaxCovarianceSize = 3000;
// Largest reciprocal + complement size for the non-reciprocal energy check.
constexpr int kMaxComplementCheckSize = 2000;
// Singular values below this fraction of the largest count as zero for the
// reported rank: Gram eigenvalues resolve singular-value ratios down to ~1e-8.
constexpr double kRankThreshold = 1e-7;
// Largest design (S x P doubles, 1.6 GB) held for the dense solvers: above
// it, qr runs as tsqr (the same Householder QR, blocked over streamed rows).
constexpr double kMaxHeldDesign = 2e8;

std::string Format(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

constexpr internal::EnumName<LambdaRule> kLambdaRules[] = {
    {LambdaRule::kFixed, "fixed"}, {LambdaRule::kGcv, "gcv"}, {LambdaRule::kCv, "cv"}};

}  // namespace

std::string ToString(LambdaRule r) { return internal::EnumToString(kLambdaRules, r, "lambda rule"); }

LambdaRule LambdaRuleFromString(const std::string& name) {
  return internal::EnumFromString(kLambdaRules, name, "lambda rule");
}

std::string FitOptions::Invalid() const {
  if (order < 0 || order > hsh::kMaxOrder) return "order must be in [0, " + std::to_string(hsh::kMaxOrder) + "]";
  if (!(lambda >= 0) || !std::isfinite(lambda)) return "lambda must be finite and >= 0";
  if (lambda_rule == LambdaRule::kCv && folds < 2) return "cross-validation needs at least 2 folds";
  if (!(solver.rcond > 0 && solver.rcond < 1)) return "rcond must be in (0, 1)";
  if (solver.loss != Loss::kNone && solver.solver != Solver::kCeresDenseQr &&
      solver.solver != Solver::kCeresSparseNormalCholesky && solver.solver != Solver::kCeresCgnr)
    return "a robust loss needs a Ceres solver (ceres-dense-qr, ceres-sparse-normal-cholesky, ceres-cgnr)";
  return "";
}

Eigen::MatrixXd TargetValues(const Measurements& data, Target target) {
  Eigen::MatrixXd y = data.BrdfValues();
  if (target == Target::kBrdfCosCos) y = CosCos(data.x).asDiagonal() * y;
  return y;
}

FitReport Fit(const Measurements& data, const FitOptions& options) {
  const auto t0 = Clock::now();
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("fit options: " + why);
  auto progress = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  const Eigen::Index S = data.size();
  const int C = data.n_channels();

  // Per-channel sigmas that differ between channels need one weighting each:
  // fit the channels one by one and merge.
  if (options.use_sigma && data.sigma.cols() > 1 && C > 1) {
    FitReport merged;
    for (int c = 0; c < C; ++c) {
      FitOptions o = options;
      FitReport r = Fit(data.Channel(c), o);
      if (c == 0) {
        merged = r;
        continue;
      }
      merged.channels.push_back(r.channels[0]);
      Eigen::MatrixXd coef(r.model.coefficients.rows(), merged.model.coefficients.cols() + 1);
      coef << merged.model.coefficients, r.model.coefficients;
      merged.model.coefficients = coef;
      merged.model.channels.push_back(r.model.channels[0]);
      Eigen::VectorXd s2(merged.model.sigma2.size() + r.model.sigma2.size());
      s2 << merged.model.sigma2, r.model.sigma2;
      merged.model.sigma2 = s2;
      for (const auto& w : r.warnings) merged.warnings.push_back(data.channels[c] + ": " + w);
    }
    merged.warnings.push_back("per-channel sigmas: channels fitted one by one (covariance is channel 0's)");
    merged.time_total_s = Seconds(t0);
    return merged;
  }

  FitReport rep;
  rep.n_samples = S;
  const auto basis = hsh::MakeBasis(options.family, options.order);
  const int P = basis->size();
  const Eigen::MatrixXd Y = TargetValues(data, options.target);

  Eigen::VectorXd w;  // row weights 1/sigma (in target units)
  const bool weighted = options.use_sigma && data.sigma.size() > 0;
  if (weighted) {
    w = data.sigma.col(0).cwiseInverse();
    if (options.target == Target::kBrdfCosCos) w = w.cwiseQuotient(CosCos(data.x));
    if (data.quantity == Quantity::kBrdfCos) {
      // sigma is in the units of the stored values (f cos theta_o).
      for (Eigen::Index s = 0; s < S; ++s) w[s] *= std::cos(data.x.theta_o[s]);
    }
  }
  if (S < P)
    rep.warnings.push_back(std::to_string(S) + " samples for " + std::to_string(P) +
                           " coefficients: the data cannot determine the model without regularisation");

  Solver solver = options.solver.solver;
  if (solver == Solver::kQr && double(S) * double(P) > kMaxHeldDesign) {
    solver = Solver::kTsqr;
    rep.warnings.push_back("solver qr ran as tsqr (the " + std::to_string(S) + " x " + std::to_string(P) +
                           " design is not held in memory)");
  }
  // llt/ldlt stream the normal equations, tsqr the R factor; the others hold A.
  const bool need_A = !UsesNormalEquations(solver) && solver != Solver::kTsqr;

  // The complement (for the non-reciprocal energy) is streamed in the same
  // pass as the basis when the fit streams.
  const int Pc = hsh::BasisSize(options.family, options.order, hsh::Part::kComplement);
  const bool complement = options.nonreciprocal_check && Pc > 0 && P + Pc <= kMaxComplementCheckSize;
  const auto comp = complement ? hsh::MakeBasis(options.family, options.order, hsh::Part::kComplement) : nullptr;
  std::vector<const hsh::Basis*> bases{basis.get()};
  if (complement) bases.push_back(comp.get());

  // Design (dense solvers) or normal equations / R factor (streaming solvers).
  progress("building design", 0.0);
  const auto tb = Clock::now();
  Eigen::MatrixXd A;
  NormalEquations ne, joint;  // joint: of [basis, complement] when streamed
  TsqrFactor tsqr;
  const Eigen::MatrixXd Yw = weighted ? Eigen::MatrixXd(w.asDiagonal() * Y) : Y;
  if (need_A) {
    A = BuildDesignMatrix(*basis, data.x, w);
    ne.G = Gram(A);
    ne.B = A.transpose() * Yw;
    ne.yy = Yw.colwise().squaredNorm().transpose();
  } else if (solver == Solver::kTsqr) {
    tsqr = TsqrFactorise(bases, data.x, Y, w);
    TsqrNormalEquations(tsqr, P, &ne.G, &ne.B, &ne.yy);
    if (complement) TsqrNormalEquations(tsqr, P + Pc, &joint.G, &joint.B, &joint.yy);
  } else if (complement) {
    joint = AccumulateNormalEquations(bases, data.x, Y, w);
    ne.G = joint.G.topLeftCorner(P, P);
    ne.B = joint.B.topRows(P);
    ne.yy = joint.yy;
  } else {
    ne = AccumulateNormalEquations(*basis, data.x, Y, w);
  }
  ne.n_samples = S;
  rep.time_build_s = Seconds(tb);
  if (need_A) rep.design_zero_fraction = double((A.array() == 0.0).count()) / double(std::max<Eigen::Index>(A.size(), 1));
  progress("building design", 1.0);

  // Condition and rank of the weighted design from the Gram eigenvalues
  // (with eigenvectors when there is no penalty: they serve the statistics).
  const bool unpenalised = options.lambda_rule == LambdaRule::kFixed && options.lambda == 0;
  internal::SymmetricEigen eigG = internal::EigenDecompose(ne.G, unpenalised);
  {
    const Eigen::VectorXd sv = eigG.values.cwiseMax(0.0).cwiseSqrt();
    const double smax = sv.maxCoeff(), smin = sv.minCoeff();
    rep.condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
    rep.rank = static_cast<int>((sv.array() > kRankThreshold * smax).count());
  }

  // Lambda: the objective is (1/S) sum_s w_s r_s^2 + lambda sum_j R_j c_j^2,
  // so lambda does not scale with the number of samples.
  const Eigen::VectorXd R = PenaltyWeights(basis->index(), options.regulariser);
  double lambda = options.lambda;
  rep.lambda_rule = ToString(options.lambda_rule);
  if (options.lambda_rule != LambdaRule::kFixed) {
    progress("choosing lambda", 0.0);
    const RegularisationPath path(ne.G, ne.B, ne.yy, R, S);
    // Grid relative to the problem's scale trace(G) / (S trace(R)).
    const double base = path.scale() / double(S);
    rep.lambda_grid = LogSpace(1e-12 * base, 1e1 * base, 53);
    if (options.lambda_rule == LambdaRule::kGcv) {
      for (double l : rep.lambda_grid) rep.lambda_score.push_back(path.Gcv(l * S));
      lambda = rep.lambda_grid[std::min_element(rep.lambda_score.begin(), rep.lambda_score.end()) -
                               rep.lambda_score.begin()];
    } else {
      int n_folds = 0;
      const auto fold = MakeFolds(data.x, options.fold_kind, options.folds, hsh::IsIsotropic(options.family),
                                  options.seed, &n_folds);
      std::vector<double> abs_grid;
      for (double l : rep.lambda_grid) abs_grid.push_back(l * S);
      const CvCurve cv = CrossValidate(*basis, data.x, Y, w, fold, n_folds, R, abs_grid);
      rep.lambda_score = cv.mse;
      lambda = rep.lambda_grid[cv.best];
      rep.lambda_rule += " (" + std::to_string(n_folds) + " " + ToString(options.fold_kind) + " folds)";
    }
    progress("choosing lambda", 1.0);
  }
  rep.lambda = lambda;
  const Eigen::VectorXd penalty = (lambda * double(S)) * R;

  if (rep.rank < P && lambda == 0) {
    rep.warnings.push_back("design is rank deficient (rank " + std::to_string(rep.rank) + " of " +
                           std::to_string(P) + ", condition " + Format(rep.condition) +
                           "): coefficients are not determined by the data; use --lambda-rule gcv|cv, "
                           "--lambda or --regulariser smoothness, or a lower order");
  } else if (rep.condition > 1e8 && lambda == 0) {
    rep.warnings.push_back("design is ill-conditioned (condition " + Format(rep.condition) +
                           "): expect noise amplification away from the samples");
  }

  // Solve.
  progress("solving", 0.0);
  const auto ts = Clock::now();
  SolverOptions solver_options = options.solver;
  solver_options.solver = solver;
  Solution sol = solver == Solver::kTsqr           ? TsqrSolve(tsqr, P, penalty)
                 : UsesNormalEquations(solver) ? SolveNormalEquations(ne.G, ne.B, penalty, solver)
                                               : SolveLeastSquares(A, Yw, penalty, solver_options);
  rep.time_solve_s = Seconds(ts);
  rep.solver_rank = sol.rank;
  if (!sol.coefficients.allFinite())
    throw hsh::Error("solver " + ToString(solver) + " returned non-finite coefficients: the design is rank deficient (rank " +
                     std::to_string(rep.rank) + " of " + std::to_string(P) +
                     "); use a rank-revealing solver (cod, svd), --lambda-rule gcv|cv or --lambda, or a lower order");
  progress("solving", 1.0);

  // Statistics from one eigen-decomposition of N = G + D, D = diag(penalty)
  // (G's own when there is no penalty): with N^+ = Q diag(inv) Q^T,
  //   dof = trace(N^+ G) = sum_kept (1 - inv_k (Q^T D Q)_kk)     (O(P^2)),
  //   covariance N^+ G N^+ = N^+ - (N^+ D^1/2)(N^+ D^1/2)^T       (rank-k updates).
  const bool has_penalty = (penalty.array() > 0).any();
  internal::SymmetricEigen eigN_own;
  if (has_penalty || eigG.vectors.size() == 0) {
    Eigen::MatrixXd N = ne.G;
    N.diagonal() += penalty;
    eigN_own = internal::EigenDecompose(N, true);
  }
  const internal::SymmetricEigen& eigN = (has_penalty || eigG.vectors.size() == 0) ? eigN_own : eigG;
  const Eigen::VectorXd& ev = eigN.values;
  const Eigen::MatrixXd& Q = eigN.vectors;
  const double evmax = ev.maxCoeff();
  Eigen::VectorXd inv(P);
  for (int k = 0; k < P; ++k) inv[k] = ev[k] > 1e-14 * evmax ? 1.0 / ev[k] : 0.0;
  rep.dof = 0;
  {
    const Eigen::VectorXd qdq = has_penalty ? Eigen::VectorXd(Q.cwiseAbs2().transpose() * penalty)
                                            : Eigen::VectorXd::Zero(P).eval();
    for (int k = 0; k < P; ++k)
      if (inv[k] > 0) rep.dof += 1.0 - inv[k] * qdq[k];
  }

  Eigen::MatrixXd fit_target = need_A ? Eigen::MatrixXd(A * sol.coefficients)
                                      : PredictRows(*basis, data.x, sol.coefficients, w);
  // fit_target is weighted; residuals in weighted units for energies.
  const Eigen::MatrixXd resid_w = Yw - fit_target;
  rep.residual_energy_fraction = resid_w.squaredNorm() / std::max(Yw.squaredNorm(), 1e-300);
  if (weighted) fit_target = w.cwiseInverse().asDiagonal() * fit_target;
  Eigen::MatrixXd f_hat = fit_target, f = data.BrdfValues();
  if (options.target == Target::kBrdfCosCos) f_hat = CosCos(data.x).cwiseInverse().asDiagonal() * f_hat;

  Model& m = rep.model;
  m.family = options.family;
  m.order = options.order;
  m.target = options.target;
  m.index = basis->index();
  m.coefficients = sol.coefficients;
  m.channels = data.channels;
  m.lambda = lambda;
  m.solver = ToString(solver);
  m.sigma2.resize(C);
  for (int c = 0; c < C; ++c) {
    ChannelFit ch;
    ch.name = data.channels[c];
    ch.train = MeasureErrors(f_hat.col(c), f.col(c));
    const double rss = resid_w.col(c).squaredNorm();
    const double dfree = double(S) - rep.dof;
    ch.sigma2 = dfree > 0 ? rss / dfree : std::numeric_limits<double>::quiet_NaN();
    // Known sigmas: the covariance is absolute (scale 1); otherwise scaled by
    // the residual variance.
    m.sigma2[c] = weighted ? 1.0 : (std::isfinite(ch.sigma2) ? ch.sigma2 : 0.0);
    rep.channels.push_back(ch);
  }
  if (options.covariance && P <= kMaxCovarianceSize) {
    const Eigen::MatrixXd W = Q * inv.cwiseSqrt().asDiagonal();
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(P, P);
    cov.selfadjointView<Eigen::Lower>().rankUpdate(W);  // N^+
    if (has_penalty) {
      Eigen::MatrixXd Ninv = cov;
      Ninv.triangularView<Eigen::StrictlyUpper>() = Ninv.transpose();
      const Eigen::MatrixXd X = Ninv * penalty.cwiseSqrt().asDiagonal();
      cov.selfadjointView<Eigen::Lower>().rankUpdate(X, -1.0);
    }
    cov.triangularView<Eigen::StrictlyUpper>() = cov.transpose();
    m.covariance = std::move(cov);
  }

  // Energy the non-reciprocal complement would add (what the projection removed).
  if (complement) {
    progress("complement check", 0.0);
    // Normal equations of [B, complement] (streamed with the fit, or here
    // for the dense solvers); the residual of the joint fit is
    // yy - b^T N^+ b, with N^+ a truncated eigen pseudo-inverse (eigenvalues
    // below 1e-12 of the largest dropped). An estimate accurate to ~1e-12
    // cond^2 of ||y||^2, far below the energies it reports.
    if (need_A) joint = AccumulateNormalEquations(bases, data.x, Y, w);
    Eigen::MatrixXd& Nf = joint.G;
    Nf.diagonal().head(P) += penalty;
    Nf.diagonal().tail(Pc) += (lambda * double(S)) * PenaltyWeights(comp->index(), options.regulariser);
    const Eigen::MatrixXd& Bf = joint.B;
    const internal::SymmetricEigen eigF = internal::EigenDecompose(Nf, true);
    const Eigen::VectorXd& evf = eigF.values;
    const Eigen::MatrixXd z = eigF.vectors.transpose() * Bf;
    double explained_full = 0;
    for (Eigen::Index k = 0; k < evf.size(); ++k)
      if (evf[k] > 1e-12 * evf.maxCoeff()) explained_full += z.row(k).squaredNorm() / evf[k];
    const double rss_full = std::max(0.0, ne.yy.sum() - explained_full);
    rep.nonreciprocal_energy_fraction =
        std::max(0.0, resid_w.squaredNorm() - rss_full) / std::max(Yw.squaredNorm(), 1e-300);
    progress("complement check", 1.0);
  }

  if (options.validate) {
    progress("validating", 0.0);
    int n_folds = 0;
    const auto fold = MakeFolds(data.x, options.fold_kind, options.folds, hsh::IsIsotropic(options.family),
                                options.seed, &n_folds);
    Eigen::MatrixXd held = CrossValidatedPredictions(*basis, data.x, Y, w, fold, n_folds, R, lambda * double(S));
    if (options.target == Target::kBrdfCosCos) held = CosCos(data.x).cwiseInverse().asDiagonal() * held;
    for (int c = 0; c < C; ++c) rep.validation.push_back(MeasureErrors(held.col(c), f.col(c)));
    rep.validation_folds = std::to_string(n_folds) + " " + ToString(options.fold_kind) + " folds";
    m.numbers["validation_rel_rms"] = 0;
    m.numbers["validation_nrmse"] = 0;
    for (const auto& e : rep.validation) {
      m.numbers["validation_rel_rms"] += e.rel_rms / C;
      m.numbers["validation_nrmse"] += e.nrmse / C;
    }
    m.strings["validation_folds"] = rep.validation_folds;
    progress("validating", 1.0);
  }

  if (options.physical_checks) {
    progress("physical checks", 0.0);
    rep.physics = CheckPhysics(m, data);
    rep.physics_checked = true;
    if (rep.physics.min_value < 0)
      rep.warnings.push_back("model is negative somewhere (min " + Format(rep.physics.min_value) + " sr^-1 on " +
                             Format(100 * rep.physics.negative_fraction) + " % of the check grid)");
    if (rep.physics.albedo_max > 1)
      rep.warnings.push_back("directional albedo exceeds 1 (max " + Format(rep.physics.albedo_max) +
                             " at theta_i = " + Format(rep.physics.albedo_max_theta_i * 180 / hsh::kPi) + " deg)");
    progress("physical checks", 1.0);
  }

  // Provenance and statistics in the model file.
  m.numbers["n_samples"] = double(S);
  m.numbers["condition"] = rep.condition;
  m.numbers["rank"] = rep.rank;
  if (rep.solver_rank >= 0) m.numbers["solver_rank"] = rep.solver_rank;
  m.numbers["dof"] = rep.dof;
  m.numbers["residual_energy_fraction"] = rep.residual_energy_fraction;
  if (rep.nonreciprocal_energy_fraction >= 0) m.numbers["nonreciprocal_energy_fraction"] = rep.nonreciprocal_energy_fraction;
  m.numbers["train_rms"] = 0;
  m.numbers["train_nrmse"] = 0;
  m.numbers["train_rel_rms"] = 0;
  for (const auto& ch : rep.channels) {
    m.numbers["train_rms"] += ch.train.rms / C;
    m.numbers["train_nrmse"] += ch.train.nrmse / C;
    m.numbers["train_rel_rms"] += ch.train.rel_rms / C;
  }
  if (rep.physics_checked) {
    m.numbers["check_min_value"] = rep.physics.min_value;
    m.numbers["check_albedo_max"] = rep.physics.albedo_max;
    m.numbers["check_far_fraction"] = rep.physics.far_fraction;
  }
  m.strings["regulariser"] = ToString(options.regulariser);
  m.strings["lambda_rule"] = rep.lambda_rule;
  m.strings["weighted"] = weighted ? "sigma" : "none";
  if (options.solver.loss != Loss::kNone) m.strings["loss"] = ToString(options.solver.loss);
  std::string warn;
  for (const auto& s : rep.warnings) warn += (warn.empty() ? "" : "; ") + s;
  if (!warn.empty()) m.strings["warnings"] = warn;
  rep.time_total_s = Seconds(t0);
  m.numbers["time_build_s"] = rep.time_build_s;
  m.numbers["time_solve_s"] = rep.time_solve_s;
  m.numbers["time_s"] = rep.time_total_s;
  return rep;
}

}  // namespace hshfit
