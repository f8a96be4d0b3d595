#include "hshfit/fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "enum_names.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/subset_basis.h"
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

namespace {

// The functions a fit uses: the whole order, or options.columns of it.
std::unique_ptr<hsh::Basis> FitBasis(const FitOptions& options) {
  if (options.columns.empty()) return hsh::MakeBasis(options.family, options.order);
  return MakeSubsetBasis(options.family, options.order, options.columns);
}

// Size of the complement the non-reciprocal check fits beside the basis
// (0: no check).
int ComplementSize(const FitOptions& options, int P) {
  const int Pc = hsh::BasisSize(options.family, options.order, hsh::Part::kComplement);
  return options.nonreciprocal_check && Pc > 0 && P + Pc <= kMaxComplementCheckSize ? Pc : 0;
}

// Residual sums of weighted predictions fit_target = W A c against the data.
ResidualSums ResidualsOf(Eigen::MatrixXd fit_target, const Measurements& data, const FitOptions& options,
                         const Eigen::MatrixXd& Y, const Eigen::VectorXd& w) {
  const Eigen::MatrixXd Yw = w.size() ? Eigen::MatrixXd(w.asDiagonal() * Y) : Y;
  ResidualSums r;
  r.rss = (Yw - fit_target).colwise().squaredNorm().transpose();
  if (w.size()) fit_target = w.cwiseInverse().asDiagonal() * fit_target;
  if (options.target == Target::kBrdfCosCos) fit_target = CosCos(data.x).cwiseInverse().asDiagonal() * fit_target;
  const Eigen::MatrixXd f = data.BrdfValues();
  r.errors.resize(f.cols());
  for (Eigen::Index c = 0; c < f.cols(); ++c) r.errors[c].Add(fit_target.col(c), f.col(c));
  return r;
}

// The samples-dependent parts of the solve stage, supplied by Fit (the
// dense solvers and cross-validation need the samples); empty in a fit from
// sums alone.
struct SampleHooks {
  std::function<Solution(const Eigen::VectorXd& penalty, const SolverOptions&)> dense_solve;
  std::function<CvCurve(const Eigen::VectorXd& R, const std::vector<double>& abs_grid, int* n_folds)> cross_validate;
};

FitReport Solve(const FitSums& sums_in, const FitOptions& options, const std::vector<std::string>& channels,
                bool weighted, const std::function<ResidualSums(const Eigen::MatrixXd&)>& residuals,
                const SampleHooks& hooks) {
  auto progress = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  const Solver solver = sums_in.solver;
  const auto basis = FitBasis(options);
  const int P = basis->size();
  const int Pc = sums_in.complement ? ComplementSize(options, P) : 0;
  const bool complement = Pc > 0;
  HSH_CHECK(sums_in.complement == complement, "fit sums: complement columns do not match the options");

  // Normal equations (of [basis, complement] too): accumulated, or from the R factor.
  NormalEquations tsqr_ne, tsqr_joint;
  if (solver == Solver::kTsqr) {
    TsqrNormalEquations(sums_in.tsqr, P, &tsqr_ne.G, &tsqr_ne.B, &tsqr_ne.yy);
    tsqr_ne.n_samples = sums_in.tsqr.n_rows;
    if (complement) TsqrNormalEquations(sums_in.tsqr, P + Pc, &tsqr_joint.G, &tsqr_joint.B, &tsqr_joint.yy);
  }
  const NormalEquations& ne = solver == Solver::kTsqr ? tsqr_ne : sums_in.ne;
  const Eigen::Index S = ne.n_samples;
  const int C = static_cast<int>(ne.B.cols());
  HSH_CHECK(static_cast<int>(channels.size()) == C, "fit sums: channel names do not match the values");

  FitReport rep;
  rep.n_samples = S;
  if (S < P)
    rep.warnings.push_back(std::to_string(S) + " samples for " + std::to_string(P) +
                           " coefficients: the data cannot determine the model without regularisation");
  if (solver != options.solver.solver)
    rep.warnings.push_back("solver " + ToString(options.solver.solver) + " ran as " + ToString(solver) + " (the " +
                           std::to_string(S) + " x " + std::to_string(P) + " design is not held in memory)");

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
      if (!hooks.cross_validate) throw hsh::Error("fit: the cv lambda rule needs the samples in one process (use gcv)");
      int n_folds = 0;
      std::vector<double> abs_grid;
      for (double l : rep.lambda_grid) abs_grid.push_back(l * S);
      const CvCurve cv = hooks.cross_validate(R, abs_grid, &n_folds);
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
                           "): coefficients are not determined by the data; use FitOptions::lambda_rule gcv or cv, "
                           "lambda > 0 or regulariser smoothness, or a lower order");
  } else if (rep.condition > 1e8 && lambda == 0) {
    rep.warnings.push_back("design is ill-conditioned (condition " + Format(rep.condition) +
                           "): expect noise amplification away from the samples");
  }

  // Solve.
  progress("solving", 0.0);
  const auto ts = Clock::now();
  SolverOptions solver_options = options.solver;
  solver_options.solver = solver;
  const bool dense = solver != Solver::kTsqr && !UsesNormalEquations(solver);
  if (dense && !hooks.dense_solve)
    throw hsh::Error("fit: solver " + ToString(solver) + " needs the design in one process (use llt, ldlt or tsqr)");
  Solution sol = solver == Solver::kTsqr           ? TsqrSolve(sums_in.tsqr, P, penalty)
                 : UsesNormalEquations(solver) ? SolveNormalEquations(ne.G, ne.B, penalty, solver)
                                               : hooks.dense_solve(penalty, solver_options);
  rep.time_solve_s = Seconds(ts);
  rep.solver_rank = sol.rank;
  if (!sol.warning.empty()) rep.warnings.push_back(sol.warning);
  if (!sol.coefficients.allFinite())
    throw hsh::Error("solver " + ToString(solver) + " returned non-finite coefficients: the design is rank deficient (rank " +
                     std::to_string(rep.rank) + " of " + std::to_string(P) +
                     "); use a rank-revealing solver (SolverOptions::solver cod or svd), FitOptions::lambda_rule gcv or cv "
                     "or lambda > 0, or a lower order");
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

  // Residuals over all samples (weighted units for energies).
  const ResidualSums res = residuals(sol.coefficients);
  HSH_CHECK(res.rss.size() == C && static_cast<int>(res.errors.size()) == C, "residual sums: one per channel");
  const double yy_total = std::max(ne.yy.sum(), 1e-300);
  rep.residual_energy_fraction = res.rss.sum() / yy_total;

  Model& m = rep.model;
  m.family = options.family;
  m.order = options.order;
  m.target = options.target;
  m.index = basis->index();
  if (!options.columns.empty()) m.numbers["pruned_from"] = hsh::BasisSize(options.family, options.order);
  m.coefficients = sol.coefficients;
  m.channels = channels;
  m.lambda = lambda;
  m.solver = ToString(solver);
  m.sigma2.resize(C);
  for (int c = 0; c < C; ++c) {
    ChannelFit ch;
    ch.name = channels[c];
    ch.train = res.errors[c].Measures();
    const double rss = res.rss[c];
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
    // Normal equations of [B, complement] (streamed with the fit, or
    // accumulated beside the held design); the residual of the joint fit is
    // yy - b^T N^+ b, with N^+ a truncated eigen pseudo-inverse (eigenvalues
    // below 1e-12 of the largest dropped). An estimate accurate to ~1e-12
    // cond^2 of ||y||^2, far below the energies it reports.
    const auto comp = hsh::MakeBasis(options.family, options.order, hsh::Part::kComplement);
    const NormalEquations& joint = solver == Solver::kTsqr ? tsqr_joint : sums_in.joint;
    Eigen::MatrixXd Nf = joint.G;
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
    rep.nonreciprocal_energy_fraction = std::max(0.0, res.rss.sum() - rss_full) / yy_total;
    progress("complement check", 1.0);
  }
  m.strings["weighted"] = weighted ? "sigma" : "none";
  return rep;
}

}  // namespace

Eigen::VectorXd FitRowWeights(const Measurements& data, const FitOptions& options) {
  Eigen::VectorXd w;
  if (!options.use_sigma || data.sigma.size() == 0) return w;
  w = data.sigma.col(0).cwiseInverse();
  if (options.target == Target::kBrdfCosCos) w = w.cwiseQuotient(CosCos(data.x));
  if (data.quantity == Quantity::kBrdfCos) {
    // sigma is in the units of the stored values (f cos theta_o).
    for (Eigen::Index s = 0; s < data.size(); ++s) w[s] *= std::cos(data.x.theta_o[s]);
  }
  return w;
}

Solver FitSolver(const FitOptions& options, Eigen::Index S, bool streaming) {
  Solver solver = options.solver.solver;
  const double P = options.columns.empty() ? hsh::BasisSize(options.family, options.order, hsh::Part::kReciprocal)
                                            : double(options.columns.size());
  if (solver == Solver::kQr && double(S) * P > kMaxHeldDesign) solver = Solver::kTsqr;
  if (streaming && solver != Solver::kTsqr && !UsesNormalEquations(solver))
    throw hsh::Error("solver " + ToString(solver) + " holds the whole design: a fit from sums needs llt, ldlt or tsqr");
  return solver;
}

FitSums AccumulateFitSums(const Measurements& data, const FitOptions& options, Solver solver) {
  HSH_CHECK(solver == Solver::kTsqr || UsesNormalEquations(solver), "fit sums: solver must stream (llt, ldlt, tsqr)");
  const auto basis = FitBasis(options);
  const int P = basis->size();
  const int Pc = ComplementSize(options, P);
  const auto comp = Pc > 0 ? hsh::MakeBasis(options.family, options.order, hsh::Part::kComplement) : nullptr;
  std::vector<const hsh::Basis*> bases{basis.get()};
  if (comp) bases.push_back(comp.get());
  const Eigen::MatrixXd Y = TargetValues(data, options.target);
  const Eigen::VectorXd w = FitRowWeights(data, options);
  FitSums sums;
  sums.solver = solver;
  sums.complement = Pc > 0;
  if (solver == Solver::kTsqr) {
    sums.tsqr = TsqrFactorise(bases, data.x, Y, w);
  } else if (comp) {
    sums.joint = AccumulateNormalEquations(bases, data.x, Y, w);
    sums.ne.G = sums.joint.G.topLeftCorner(P, P);
    sums.ne.B = sums.joint.B.topRows(P);
    sums.ne.yy = sums.joint.yy;
  } else {
    sums.ne = AccumulateNormalEquations(*basis, data.x, Y, w);
  }
  sums.ne.n_samples = sums.joint.n_samples = data.size();
  return sums;
}

void CombineFitSums(FitSums* sums, const FitSums& other) {
  HSH_CHECK(sums->solver == other.solver && sums->complement == other.complement, "fit sums of different fits");
  if (sums->solver == Solver::kTsqr) {
    TsqrCombine(&sums->tsqr, other.tsqr);
  } else {
    for (auto [a, b] : {std::pair{&sums->ne, &other.ne}, std::pair{&sums->joint, &other.joint}}) {
      if (b->G.size() == 0) continue;
      a->G += b->G;
      a->B += b->B;
      a->yy += b->yy;
    }
  }
  sums->ne.n_samples += other.ne.n_samples;
  sums->joint.n_samples += other.joint.n_samples;
}

void ResidualSums::Add(const ResidualSums& part) {
  if (rss.size() == 0) {
    *this = part;
    return;
  }
  HSH_CHECK(rss.size() == part.rss.size(), "residual sums of different channel counts");
  rss += part.rss;
  for (size_t c = 0; c < errors.size(); ++c) errors[c].Add(part.errors[c]);
}

ResidualSums FitResiduals(const Measurements& data, const FitOptions& options, const Eigen::MatrixXd& coefficients) {
  const auto basis = FitBasis(options);
  const Eigen::VectorXd w = FitRowWeights(data, options);
  return ResidualsOf(PredictRows(*basis, data.x, coefficients, w), data, options, TargetValues(data, options.target), w);
}

FitReport SolveFitSums(const FitSums& sums, const FitOptions& options, const std::vector<std::string>& channels,
                       bool weighted, const std::function<ResidualSums(const Eigen::MatrixXd&)>& residuals) {
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("fit options: " + why);
  return Solve(sums, options, channels, weighted, residuals, SampleHooks{});
}

void FinishFitReport(FitReport* report, const FitOptions& options, const PhysicalCheck* physics,
                     double total_seconds) {
  FitReport& rep = *report;
  Model& m = rep.model;
  const int C = static_cast<int>(rep.channels.size());
  if (physics) {
    rep.physics = *physics;
    rep.physics_checked = true;
    if (rep.physics.min_value < 0)
      rep.warnings.push_back("model is negative somewhere (min " + Format(rep.physics.min_value) + " sr^-1 on " +
                             Format(100 * rep.physics.negative_fraction) + " % of the check grid)");
    if (rep.physics.albedo_max > 1)
      rep.warnings.push_back("directional albedo exceeds 1 (max " + Format(rep.physics.albedo_max) +
                             " at theta_i = " + Format(rep.physics.albedo_max_theta_i * 180 / hsh::kPi) + " deg)");
  }

  // Provenance and statistics in the model file.
  m.numbers["n_samples"] = double(rep.n_samples);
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
  if (options.solver.loss != Loss::kNone) m.strings["loss"] = ToString(options.solver.loss);
  std::string warn;
  for (const auto& s : rep.warnings) warn += (warn.empty() ? "" : "; ") + s;
  if (!warn.empty()) m.strings["warnings"] = warn;
  rep.time_total_s = total_seconds;
  m.numbers["time_build_s"] = rep.time_build_s;
  m.numbers["time_solve_s"] = rep.time_solve_s;
  m.numbers["time_s"] = rep.time_total_s;
}

FitReport Fit(const Measurements& data, const FitOptions& options) {
  const auto t0 = Clock::now();
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("fit options: " + why);
  data.Validate("Fit: measurements");
  auto progress = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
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

  const auto basis = FitBasis(options);
  const int P = basis->size();
  const Eigen::MatrixXd Y = TargetValues(data, options.target);
  const Eigen::VectorXd w = FitRowWeights(data, options);
  const bool weighted = w.size() > 0;
  const Solver solver = FitSolver(options, data.size(), false);
  // llt/ldlt stream the normal equations, tsqr the R factor; the others hold A.
  const bool need_A = !UsesNormalEquations(solver) && solver != Solver::kTsqr;

  // Design (dense solvers) or normal equations / R factor (streaming solvers).
  progress("building design", 0.0);
  const auto tb = Clock::now();
  Eigen::MatrixXd A;
  FitSums sums;
  double zero_fraction = -1;
  if (need_A) {
    A = BuildDesignMatrix(*basis, data.x, w);
    const Eigen::MatrixXd Yw = weighted ? Eigen::MatrixXd(w.asDiagonal() * Y) : Y;
    sums.solver = solver;
    sums.ne.G = Gram(A);
    sums.ne.B = A.transpose() * Yw;
    sums.ne.yy = Yw.colwise().squaredNorm().transpose();
    sums.ne.n_samples = data.size();
    const int Pc = ComplementSize(options, P);
    if (Pc > 0) {
      const auto comp = hsh::MakeBasis(options.family, options.order, hsh::Part::kComplement);
      sums.complement = true;
      sums.joint = AccumulateNormalEquations({basis.get(), comp.get()}, data.x, Y, w);
    }
    zero_fraction = double((A.array() == 0.0).count()) / double(std::max<Eigen::Index>(A.size(), 1));
  } else {
    sums = AccumulateFitSums(data, options, solver);
  }
  const double time_build = Seconds(tb);
  progress("building design", 1.0);

  SampleHooks hooks;
  hooks.dense_solve = [&](const Eigen::VectorXd& penalty, const SolverOptions& so) {
    const Eigen::MatrixXd Yw = weighted ? Eigen::MatrixXd(w.asDiagonal() * Y) : Y;
    return SolveLeastSquares(A, Yw, penalty, so);
  };
  hooks.cross_validate = [&](const Eigen::VectorXd& R, const std::vector<double>& abs_grid, int* n_folds) {
    const auto fold = MakeFolds(data.x, options.fold_kind, options.folds, hsh::IsIsotropic(options.family),
                                options.seed, n_folds);
    return CrossValidate(*basis, data.x, Y, w, fold, *n_folds, R, abs_grid);
  };
  auto residuals = [&](const Eigen::MatrixXd& c) {
    return need_A ? ResidualsOf(A * c, data, options, Y, w) : FitResiduals(data, options, c);
  };
  FitReport rep = Solve(sums, options, data.channels, weighted, residuals, hooks);
  rep.time_build_s = time_build;
  rep.design_zero_fraction = zero_fraction;
  const double lambda = rep.lambda;
  Model& m = rep.model;

  if (options.validate) {
    progress("validating", 0.0);
    int n_folds = 0;
    std::vector<int> fold = options.validation_fold;
    if (fold.empty()) {
      fold = MakeFolds(data.x, options.fold_kind, options.folds, hsh::IsIsotropic(options.family), options.seed,
                       &n_folds);
    } else {
      if (static_cast<Eigen::Index>(fold.size()) != data.size())
        throw hsh::Error("fit: " + std::to_string(fold.size()) + " validation folds for " +
                         std::to_string(data.size()) + " samples");
      n_folds = *std::max_element(fold.begin(), fold.end()) + 1;
    }
    const Eigen::VectorXd R = PenaltyWeights(basis->index(), options.regulariser);
    Eigen::MatrixXd held = CrossValidatedPredictions(*basis, data.x, Y, w, fold, n_folds, R, lambda * double(data.size()));
    if (options.target == Target::kBrdfCosCos) held = CosCos(data.x).cwiseInverse().asDiagonal() * held;
    const Eigen::MatrixXd f = data.BrdfValues();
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

  PhysicalCheck physics;
  if (options.physical_checks) {
    progress("physical checks", 0.0);
    physics = CheckPhysics(m, data);
    progress("physical checks", 1.0);
  }
  FinishFitReport(&rep, options, options.physical_checks ? &physics : nullptr, Seconds(t0));
  return rep;
}

}  // namespace hshfit
