#include "hshfit/fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "internal/enum_names.h"
#include "hsh/error.h"
#include "hshfit/design_matrix.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/subset_basis.h"
#include "hshfit/tsqr.h"
#include "internal/log_link_fit.h"
#include "internal/nonreciprocal_energy.h"
#include "internal/noise_model.h"
#include "internal/fit_with_solver.h"
#include "internal/plausible_fit.h"
#include "internal/symmetric_eigen.h"
#include "internal/text_format.h"

namespace hshfit {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Largest basis for which the covariance is kept (K x K doubles in the file).
constexpr int kMaxCovarianceSize = 3000;
// Singular values below this fraction of the largest count as zero for the
// reported rank: Gram eigenvalues resolve singular-value ratios down to ~1e-8.
constexpr double kRankThreshold = 1e-7;
// Largest design (S x P doubles, 1.6 GB) held for the dense solvers: above
// it, qr runs as tsqr (the same Householder QR, blocked over streamed rows).
constexpr double kMaxHeldDesign = 2e8;
// The default solver `auto` runs the normal equations up to this condition
// (ChooseSolver states the rule and why).
constexpr double kMaxNormalEquationsCondition = 1e4;

using internal::Format;

// Status and message from the warnings of a finished fit.
void SetStatus(FitReport* rep) {
  rep->status = rep->warnings.empty() ? FitStatus::kOk : FitStatus::kWarnings;
  rep->message = rep->warnings.empty() ? std::string() : rep->warnings.front();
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
  if (const std::string why = ThetaHWarpProblem(family, theta_h_warp); !why.empty()) return why;
  if (const std::string why = DegreeCapsProblem(family, order, caps); !why.empty()) return why;
  if (link == Link::kLog && lambda_rule != LambdaRule::kFixed)
    return "the log link takes a fixed --lambda (no gcv or cv lambda rule)";
  if (!(lambda >= 0) || !std::isfinite(lambda)) return "lambda must be finite and >= 0";
  if (lambda_rule == LambdaRule::kCv && folds < 2) return "cross-validation needs at least 2 folds";
  if (!(solver.rcond > 0 && solver.rcond < 1)) return "rcond must be in (0, 1)";
  if (plausible && link == Link::kLog)
    return "the plausible constraints are for the identity link (the log link is positive by construction)";
  if (!(max_albedo > 0) || !std::isfinite(max_albedo)) return "max_albedo must be finite and > 0";
  if (solver.loss != Loss::kNone && link == Link::kIdentity && solver.solver != Solver::kCeresDenseQr &&
      solver.solver != Solver::kCeresSparseNormalCholesky && solver.solver != Solver::kCeresCgnr)
    return "a robust loss needs a Ceres solver (ceres-dense-qr, ceres-sparse-normal-cholesky, ceres-cgnr) or the log link";
  return "";
}

namespace {

// The functions a fit uses: the whole order, or options.columns of it.
std::unique_ptr<hsh::Basis> FitBasis(const FitOptions& options) {
  if (options.columns.empty())
    return hsh::MakeBasis(options.family, options.order, hsh::Part::kReciprocal, options.theta_h_warp, options.caps);
  return MakeSubsetBasis(options.family, options.order, options.columns, options.theta_h_warp, options.caps);
}

// Order of the complement the non-reciprocal check fits beside a basis of
// P functions (nonreciprocal_energy.h: the fit's order up to a joint size,
// else bounded so the check stays a small part of the Gram); -1: no check.
int ComplementOrder(const FitOptions& options, int P) {
  return options.nonreciprocal_check ? internal::ComplementCheckOrder(options.family, options.order, P) : -1;
}

// That complement of the fit's family (same warp and degree caps).
std::unique_ptr<hsh::Basis> ComplementBasis(const FitOptions& options, int P) {
  return hsh::MakeBasis(options.family, ComplementOrder(options, P), hsh::Part::kComplement, options.theta_h_warp,
                        options.caps);
}

// Its size (0: no check).
int ComplementSize(const FitOptions& options, int P) {
  const int n = ComplementOrder(options, P);
  return n < 0 ? 0 : hsh::BasisSize(options.family, n, hsh::Part::kComplement, options.caps);
}

// A fit's samples prepared once and handed to every stage, so the samples
// flow one way: the target y and row weights w (fit_target.h), the weighted
// target W y, the BRDF values the errors are measured against, and the folds
// of the cv lambda rule and of held-out validation.
struct FitProblem {
  const Measurements& data;
  const FitOptions& options;
  Eigen::MatrixXd Y;   // target values, S x C
  Eigen::VectorXd w;   // row weights 1 / sigma_y; empty: unweighted
  Eigen::MatrixXd Yw;  // W Y
  Eigen::MatrixXd f;   // BRDF values, S x C
  std::vector<int> fold;  // fold of each sample (empty unless the cv rule or validation needs it)
  int n_folds = 0;
  bool weighted() const { return w.size() > 0; }
};

FitProblem PrepareFitProblem(const Measurements& data, const FitOptions& options) {
  FitProblem p{data, options, TargetValues(data, options.target), FitRowWeights(data, options), {}, {}, {}, 0};
  p.Yw = p.weighted() ? Eigen::MatrixXd(p.w.asDiagonal() * p.Y) : p.Y;
  p.f = options.target == Target::kBrdf ? p.Y : data.BrdfValues();
  const bool validation_folds = options.validate && options.validation_fold.empty();
  if (options.lambda_rule == LambdaRule::kCv || validation_folds)
    p.fold = MakeFolds(data.x, options.fold_kind, options.folds, hsh::IsIsotropic(options.family), options.seed,
                       &p.n_folds);
  return p;
}

// Residual sums of weighted predictions fit_target = W A c against the data.
ResidualSums ResidualsOf(Eigen::MatrixXd fit_target, const FitProblem& p) {
  ResidualSums r;
  r.rss = (p.Yw - fit_target).colwise().squaredNorm().transpose();
  if (p.weighted()) fit_target = p.w.cwiseInverse().asDiagonal() * fit_target;
  if (p.options.target != Target::kBrdf)
    fit_target = TargetFactor(p.data.x, p.options.target).cwiseInverse().asDiagonal() * fit_target;
  r.errors.resize(p.f.cols());
  for (Eigen::Index c = 0; c < p.f.cols(); ++c) r.errors[c].Add(fit_target.col(c), p.f.col(c));
  return r;
}

// Streamed sums of the problem's rows for `solver` (llt, ldlt: normal
// equations, of [basis, complement] too for the non-reciprocal check; tsqr:
// the R factor of [basis, complement, Y]).
FitSums AccumulateSums(const FitProblem& p, const hsh::Basis& basis, Solver solver) {
  HSH_CHECK(solver == Solver::kTsqr || UsesNormalEquations(solver), "fit sums: solver must stream (llt, ldlt, tsqr)");
  const int P = basis.size();
  const int Pc = ComplementSize(p.options, P);
  const auto comp = Pc > 0 ? ComplementBasis(p.options, P) : nullptr;
  std::vector<const hsh::Basis*> bases{&basis};
  if (comp) bases.push_back(comp.get());
  FitSums sums;
  sums.solver = solver;
  sums.complement = Pc > 0;
  if (solver == Solver::kTsqr) {
    sums.tsqr = TsqrFactorise(bases, p.data.x, p.Y, p.w);
  } else if (comp) {
    sums.joint = AccumulateNormalEquations(bases, p.data.x, p.Y, p.w);
    sums.ne.G = sums.joint.G.topLeftCorner(P, P);
    sums.ne.B = sums.joint.B.topRows(P);
    sums.ne.yy = sums.joint.yy;
  } else {
    sums.ne = AccumulateNormalEquations(basis, p.data.x, p.Y, p.w);
  }
  sums.ne.n_samples = sums.joint.n_samples = p.data.size();
  return sums;
}

// The samples-dependent parts of the solve stage, supplied by Fit (the
// dense solvers and cross-validation need the samples); empty in a fit from
// sums alone.
struct SampleHooks {
  std::function<Solution(const Eigen::VectorXd& penalty, const SolverOptions&)> dense_solve;
  // The tsqr R factor of the basis alone over the samples (a second pass,
  // when the default solver finds the normal equations unsafe).
  std::function<FitSums()> stream_qr;
  std::function<CvCurve(const Eigen::VectorXd& R, const std::vector<double>& abs_grid, int* n_folds)> cross_validate;
  // The constrained solve (options.plausible) of this basis, kept for the
  // validation's folds; null: Solve makes its own. The solve on all samples
  // starts from the warm-start slot plausible_from (plausible_fit.h).
  internal::PlausibleSolver* plausible = nullptr;
  int plausible_from = internal::PlausibleSolver::kLast;
};

// --- The stages of a solve, in the order Solve runs them ---

// The normal equations of the basis (and of [basis, complement] when Pc > 0):
// those accumulated in the sums, or (tsqr) formed from the R factor.
class NormalSystem {
 public:
  NormalSystem(const FitSums& sums, int P, int Pc) {
    if (sums.solver != Solver::kTsqr) {
      ne_ = &sums.ne;
      joint_ = &sums.joint;
      return;
    }
    TsqrNormalEquations(sums.tsqr, P, &tsqr_ne_.G, &tsqr_ne_.B, &tsqr_ne_.yy);
    tsqr_ne_.n_samples = sums.tsqr.n_rows;
    if (Pc > 0) TsqrNormalEquations(sums.tsqr, P + Pc, &tsqr_joint_.G, &tsqr_joint_.B, &tsqr_joint_.yy);
  }
  const NormalEquations& ne() const { return *ne_; }
  const NormalEquations& joint() const { return *joint_; }

 private:
  NormalEquations tsqr_ne_, tsqr_joint_;
  const NormalEquations* ne_ = &tsqr_ne_;
  const NormalEquations* joint_ = &tsqr_joint_;
};

// Warnings about the problem's size and the solver that runs it.
void WarnAboutSize(Eigen::Index S, int P, Solver asked, Solver runs, FitReport* rep) {
  if (S < P)
    rep->warnings.push_back(std::to_string(S) + " samples for " + std::to_string(P) +
                            " coefficients: the data cannot determine the model without regularisation");
  if (runs != asked && asked != Solver::kAuto)
    rep->warnings.push_back("solver " + ToString(asked) + " ran as " + ToString(runs) + " (the " + std::to_string(S) +
                            " x " + std::to_string(P) + " design is not held in memory)");
}

// Condition and numerical rank of the weighted design from the Gram
// eigenvalues lambda_k = sigma_k^2: condition = sigma_max / sigma_min, rank =
// #{sigma_k > kRankThreshold sigma_max}. The eigenvectors are kept when
// `vectors` (they serve the statistics of an unpenalised fit).
internal::SymmetricEigen AnalyseConditioning(const Eigen::MatrixXd& G, bool vectors, FitReport* rep) {
  internal::SymmetricEigen eig = internal::EigenDecompose(G, vectors);
  const Eigen::VectorXd sv = eig.values.cwiseMax(0.0).cwiseSqrt();
  const double smax = sv.maxCoeff(), smin = sv.minCoeff();
  rep->condition = smin > 0 ? smax / smin : std::numeric_limits<double>::infinity();
  rep->rank = static_cast<int>((sv.array() > kRankThreshold * smax).count());
  return eig;
}

// Lambda of the objective (1/S) sum_s w_s r_s^2 + lambda sum_j R_j c_j^2 (so
// lambda does not scale with the number of samples): fixed, or the GCV / CV
// minimum on a grid relative to the problem's scale trace(G) / (S trace(R)).
void ChooseLambda(const NormalEquations& ne, const Eigen::VectorXd& R, const FitOptions& options,
                  const SampleHooks& hooks, FitReport* rep) {
  const Eigen::Index S = ne.n_samples;
  rep->lambda = options.lambda;
  rep->lambda_rule = ToString(options.lambda_rule);
  if (options.lambda_rule == LambdaRule::kFixed) return;
  const RegularisationPath path(ne.G, ne.B, ne.yy, R, S);
  const double base = path.scale() / double(S);
  rep->lambda_grid = LogSpace(1e-12 * base, 1e1 * base, 53);
  if (options.lambda_rule == LambdaRule::kGcv) {
    for (double l : rep->lambda_grid) rep->lambda_score.push_back(path.Gcv(l * S));
    rep->lambda = rep->lambda_grid[std::min_element(rep->lambda_score.begin(), rep->lambda_score.end()) -
                                   rep->lambda_score.begin()];
    return;
  }
  if (!hooks.cross_validate) throw hsh::Error("fit: the cv lambda rule needs the samples in one process (use gcv)");
  int n_folds = 0;
  std::vector<double> abs_grid;
  for (double l : rep->lambda_grid) abs_grid.push_back(l * S);
  const CvCurve cv = hooks.cross_validate(R, abs_grid, &n_folds);
  rep->lambda_score = cv.mse;
  rep->lambda = rep->lambda_grid[cv.best];
  rep->lambda_rule += " (" + std::to_string(n_folds) + " " + ToString(options.fold_kind) + " folds)";
}

// Warnings about a rank-deficient or ill-conditioned unpenalised problem.
void WarnAboutConditioning(int P, FitReport* rep) {
  if (rep->lambda != 0) return;
  if (rep->rank < P) {
    rep->warnings.push_back("design is rank deficient (rank " + std::to_string(rep->rank) + " of " +
                            std::to_string(P) + ", condition " + Format(rep->condition) +
                            "): coefficients are not determined by the data; use FitOptions::lambda_rule gcv or cv, "
                            "lambda > 0 or regulariser smoothness, or a lower order");
  } else if (rep->condition > 1e8) {
    rep->warnings.push_back("design is ill-conditioned (condition " + Format(rep->condition) +
                            "): expect noise amplification away from the samples");
  }
}

// The solver that runs and why (FitReport::solver_reason). For the default
// `auto` (whose sums are the streamed normal equations, FitSolver), decided
// from kappa = sqrt(ev_max / ev_min), ev the eigenvalues of G + D
// (D = diag(penalty); G's own from AnalyseConditioning, `ev`, when there is no
// penalty): the condition of the penalised design [A; D^1/2] that QR would
// factor. Then
//   kappa <= 1e4 (kMaxNormalEquationsCondition): llt on the streamed Gram;
//   1e4 < kappa <= 1e7 = 1/kRankThreshold: tsqr (streamed Householder QR);
//   kappa > 1e7 (rank below P at the reported rank's threshold): cod of the
//     tsqr R factor (A = Q R: the same singular values and minimum-norm
//     solution as cod of A, rank threshold rcond).
// Why: the normal equations square the condition. Their coefficients differ
// from QR's by ~ eps kappa^2 relative where QR's own error is ~ eps kappa
// (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., 19-20),
// so up to kappa = 1e4 they agree with qr to ~ 2e-8, far below the
// coefficients' statistical error on measured data and invisible in the
// residual (its change is quadratic in the coefficient change); beyond it,
// or where the Gram eigenvalues no longer resolve sigma_min (~1e-8 sigma_max),
// QR accuracy is needed. Without the samples (a fit from sums) the normal
// equations are kept, with a warning, since a second pass is not possible.
// Fewer samples than coefficients without a penalty is refused: no solver
// can determine such a model from the data (an explicit cod or svd still
// returns the minimum-norm one).
Solver ChooseSolver(const FitSums& sums, const Eigen::VectorXd& ev, const Eigen::VectorXd& penalty,
                    const FitOptions& options, const SampleHooks& hooks, FitReport* rep) {
  const Solver asked = options.solver.solver;
  if (asked != Solver::kAuto) {
    rep->solver_reason = sums.solver == asked ? "as asked"
                                              : "asked for " + ToString(asked) + ", ran as " + ToString(sums.solver) +
                                                    " (the design is too big to hold)";
    return sums.solver;
  }
  HSH_CHECK(UsesNormalEquations(sums.solver), "auto solver: the sums must be normal equations");
  const bool penalised = penalty.size() && (penalty.array() > 0).any();
  const Eigen::Index S = sums.ne.n_samples, P = sums.ne.G.rows();
  if (S < P && !penalised)
    throw hsh::Error(std::to_string(S) + " samples for " + std::to_string(P) +
                     " coefficients: too few to determine the model; use a lower order, FitOptions::lambda > 0 "
                     "or lambda_rule gcv or cv, or SolverOptions::solver cod for the minimum-norm solution");
  Eigen::VectorXd ev_own;
  if (penalised) {
    Eigen::MatrixXd N = sums.ne.G;
    N.diagonal() += penalty;
    ev_own = internal::EigenDecompose(N, false).values;  // values only: ~P^3, small beside the Gram
  }
  const Eigen::VectorXd& evn = penalised ? ev_own : ev;
  const double lo = evn.minCoeff();
  const double kappa = lo > 0 ? std::sqrt(evn.maxCoeff() / lo) : std::numeric_limits<double>::infinity();
  const std::string cond = "condition " + Format(kappa) + (penalised ? " (penalised)" : "");
  if (kappa <= kMaxNormalEquationsCondition) {
    rep->solver_reason = "auto: " + cond + " <= " + Format(kMaxNormalEquationsCondition) +
                         ": normal equations (llt), within ~eps cond^2 of qr";
    return sums.solver;
  }
  const bool rank_deficient = !(kappa <= 1.0 / kRankThreshold);
  const Solver want = rank_deficient ? Solver::kCod : Solver::kTsqr;
  if (!hooks.stream_qr) {
    rep->solver_reason = "auto: " + cond + " needs " + ToString(want) + ", but the samples are not here";
    rep->warnings.push_back("auto solver: " + cond + " > " + Format(kMaxNormalEquationsCondition) +
                            ", normal equations kept (a fit from sums cannot re-read the samples): coefficients may "
                            "lose ~eps cond^2; use --solver tsqr");
    return sums.solver;
  }
  rep->solver_reason = rank_deficient ? "auto: " + cond + " > " + Format(1.0 / kRankThreshold) +
                                            " (rank deficient): cod of the streamed tsqr R factor (minimum norm)"
                                      : "auto: " + cond + " > " + Format(kMaxNormalEquationsCondition) +
                                            ": tsqr (normal equations would lose ~eps cond^2)";
  return want;
}

// The coefficients from the solver that runs (`runs`): normal equations, the
// tsqr R factor (solved by back substitution, or cod of R for the auto
// rule), or a dense solver of the held design.
Solution SolveCoefficients(const FitSums& sums, const NormalEquations& ne, int P, const Eigen::VectorXd& penalty,
                           Solver runs, const FitOptions& options, const SampleHooks& hooks, FitReport* rep) {
  const Solver solver = runs;
  SolverOptions solver_options = options.solver;
  solver_options.solver = solver;
  const bool dense = sums.solver != Solver::kTsqr && !UsesNormalEquations(solver);
  if (dense && !hooks.dense_solve)
    throw hsh::Error("fit: solver " + ToString(solver) + " needs the design in one process (use llt, ldlt or tsqr)");
  const auto ts = Clock::now();
  auto cod_of_r = [&] {
    const Eigen::Index K = sums.tsqr.n_columns, C = sums.tsqr.R.cols() - K;
    const Eigen::MatrixXd R11 = sums.tsqr.R.topLeftCorner(P, P).triangularView<Eigen::Upper>();
    return SolveLeastSquares(R11, sums.tsqr.R.block(0, K, P, C), penalty, solver_options);
  };
  Solution sol = sums.solver == Solver::kTsqr ? (solver == Solver::kCod ? cod_of_r() : TsqrSolve(sums.tsqr, P, penalty))
                 : UsesNormalEquations(solver) ? SolveNormalEquations(ne.G, ne.B, penalty, solver)
                                               : hooks.dense_solve(penalty, solver_options);
  rep->time_solve_s = Seconds(ts);
  rep->solver_rank = sol.rank;
  if (!sol.warning.empty()) rep->warnings.push_back(sol.warning);
  if (!sol.coefficients.allFinite())
    throw hsh::Error("solver " + ToString(solver) + " returned non-finite coefficients: the design is rank deficient (rank " +
                     std::to_string(rep->rank) + " of " + std::to_string(P) +
                     "); use a rank-revealing solver (SolverOptions::solver cod or svd), FitOptions::lambda_rule gcv or cv "
                     "or lambda > 0, or a lower order");
  return sol;
}

// Degrees of freedom and covariance from one eigen-decomposition of
// N = G + D, D = diag(penalty) (G's own, `eigG`, when there is no penalty and
// it holds vectors): with N^+ = Q diag(inv) Q^T (eigenvalues below 1e-14 of
// the largest dropped),
//   dof = trace(N^+ G) = sum_kept (1 - inv_k (Q^T D Q)_kk)     (O(P^2)),
//   covariance N^+ G N^+ = N^+ - (N^+ D^1/2)(N^+ D^1/2)^T       (rank-k updates).
// The covariance (into the model) only when `covariance`.
void ComputeCoefficientStatistics(const NormalEquations& ne, const internal::SymmetricEigen& eigG,
                                  const Eigen::VectorXd& penalty, bool covariance, FitReport* rep) {
  const int P = static_cast<int>(ne.G.rows());
  const bool has_penalty = (penalty.array() > 0).any();
  const bool own = has_penalty || eigG.vectors.size() == 0;
  internal::SymmetricEigen eigN_own;
  if (own) {
    Eigen::MatrixXd N = ne.G;
    N.diagonal() += penalty;
    eigN_own = internal::EigenDecompose(N, true);
  }
  const internal::SymmetricEigen& eigN = own ? eigN_own : eigG;
  const Eigen::VectorXd& ev = eigN.values;
  const Eigen::MatrixXd& Q = eigN.vectors;
  const double evmax = ev.maxCoeff();
  Eigen::VectorXd inv(P);
  for (int k = 0; k < P; ++k) inv[k] = ev[k] > 1e-14 * evmax ? 1.0 / ev[k] : 0.0;
  rep->dof = 0;
  const Eigen::VectorXd qdq =
      has_penalty ? Eigen::VectorXd(Q.cwiseAbs2().transpose() * penalty) : Eigen::VectorXd::Zero(P).eval();
  for (int k = 0; k < P; ++k)
    if (inv[k] > 0) rep->dof += 1.0 - inv[k] * qdq[k];
  if (!covariance) return;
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
  rep->model.covariance = std::move(cov);
}

// The model (basis, coefficients, lambda, solver) and its per-channel
// statistics: training errors and the residual variance
// sigma2 = RSS / (S - dof). Known sigmas make the covariance absolute
// (scale 1); otherwise it is scaled by sigma2.
void RecordModel(const FitOptions& options, const hsh::Basis& basis, Solver solver,
                 const std::vector<std::string>& channels, bool weighted, Eigen::MatrixXd coefficients,
                 const ResidualSums& res, FitReport* rep) {
  const int C = static_cast<int>(channels.size());
  Model& m = rep->model;
  m.family = options.family;
  m.order = options.order;
  m.theta_h_warp = options.theta_h_warp;
  m.caps = basis.degree_caps();
  m.target = options.target;
  m.index = basis.index();
  if (!options.columns.empty())
    m.numbers["pruned_from"] = hsh::BasisSize(options.family, options.order, hsh::Part::kReciprocal, options.caps);
  m.coefficients = std::move(coefficients);
  m.channels = channels;
  m.lambda = rep->lambda;
  m.solver = ToString(solver);
  m.sigma2.resize(C);
  const double dfree = double(rep->n_samples) - rep->dof;
  for (int c = 0; c < C; ++c) {
    ChannelFit ch;
    ch.name = channels[c];
    ch.train = res.errors[c].Measures();
    ch.sigma2 = dfree > 0 ? res.rss[c] / dfree : std::numeric_limits<double>::quiet_NaN();
    m.sigma2[c] = weighted ? 1.0 : (std::isfinite(ch.sigma2) ? ch.sigma2 : 0.0);
    rep->channels.push_back(ch);
  }
  m.strings["weighted"] = weighted ? "sigma" : "none";
}

// The solve from the sums, as a sequence of the stages above.
FitReport Solve(const FitSums& sums, const FitOptions& options, const std::vector<std::string>& channels,
                bool weighted, const std::function<ResidualSums(const Eigen::MatrixXd&)>& residuals,
                const SampleHooks& hooks) {
  auto progress = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  const auto basis = FitBasis(options);
  const int P = basis->size();
  const int Pc = sums.complement ? ComplementSize(options, P) : 0;
  HSH_CHECK(sums.complement == (Pc > 0), "fit sums: complement columns do not match the options");
  const NormalSystem sys(sums, P, Pc);
  const NormalEquations& ne = sys.ne();
  const int C = static_cast<int>(ne.B.cols());
  HSH_CHECK(static_cast<int>(channels.size()) == C, "fit sums: channel names do not match the values");

  FitReport rep;
  rep.n_samples = ne.n_samples;
  WarnAboutSize(ne.n_samples, P, options.solver.solver, sums.solver, &rep);
  const bool unpenalised = options.lambda_rule == LambdaRule::kFixed && options.lambda == 0;
  const internal::SymmetricEigen eigG = AnalyseConditioning(ne.G, unpenalised, &rep);

  const bool choose_lambda = options.lambda_rule != LambdaRule::kFixed;
  if (choose_lambda) progress("choosing lambda", 0.0);
  const Eigen::VectorXd R = PenaltyWeights(basis->index(), options.regulariser);
  ChooseLambda(ne, R, options, hooks, &rep);
  if (choose_lambda) progress("choosing lambda", 1.0);
  const Eigen::VectorXd penalty = (rep.lambda * double(ne.n_samples)) * R;
  WarnAboutConditioning(P, &rep);

  progress("solving", 0.0);
  const Solver runs = ChooseSolver(sums, eigG.values, penalty, options, hooks, &rep);
  FitSums qr_sums;
  const auto tq = Clock::now();
  if (runs != sums.solver) qr_sums = hooks.stream_qr();
  const double time_stream_qr = Seconds(tq);
  Solution sol = SolveCoefficients(runs != sums.solver ? qr_sums : sums, ne, P, penalty, runs, options, hooks, &rep);
  rep.time_solve_s += time_stream_qr;  // the second pass over the samples is part of this solver's solve
  progress("solving", 1.0);
  if (options.plausible) {
    progress("plausible constraints", 0.0);
    const auto tp = Clock::now();
    std::unique_ptr<internal::PlausibleSolver> own;
    internal::PlausibleSolver* solver = hooks.plausible;
    if (!solver) solver = (own = std::make_unique<internal::PlausibleSolver>(*basis, options.target, options.max_albedo)).get();
    rep.plausible = solver->Constrain(ne.G, penalty, ne.yy.sum(), &sol.coefficients,
                                      {hooks.plausible_from, internal::PlausibleSolver::kLast});
    rep.time_solve_s += Seconds(tp);
    progress("plausible constraints", 1.0);
  }

  ComputeCoefficientStatistics(ne, eigG, penalty, options.covariance && P <= kMaxCovarianceSize, &rep);
  const ResidualSums res = residuals(sol.coefficients);
  HSH_CHECK(res.rss.size() == C && static_cast<int>(res.errors.size()) == C, "residual sums: one per channel");
  rep.residual_energy_fraction = res.rss.sum() / std::max(ne.yy.sum(), 1e-300);
  RecordModel(options, *basis, runs, channels, weighted, std::move(sol.coefficients), res, &rep);

  if (Pc > 0) {
    progress("complement check", 0.0);
    const auto comp = ComplementBasis(options, P);
    const Eigen::VectorXd complement_penalty =
        (rep.lambda * double(ne.n_samples)) * PenaltyWeights(comp->index(), options.regulariser);
    rep.nonreciprocal_energy_fraction =
        internal::NonreciprocalEnergyFraction(sys.joint(), P, penalty, complement_penalty, res.rss.sum());
    rep.model.numbers["nonreciprocal_complement_order"] = ComplementOrder(options, P);
    progress("complement check", 1.0);
  }
  return rep;
}

}  // namespace

Eigen::VectorXd FitRowWeights(const Measurements& data, const FitOptions& options) {
  return TargetRowWeights(data, options.target, options.use_sigma);
}

Solver FitSolver(const FitOptions& options, Eigen::Index S, bool streaming) {
  Solver solver = options.solver.solver;
  if (solver == Solver::kAuto) solver = Solver::kLlt;  // the Gram first; ChooseSolver may switch
  const double P = options.columns.empty() ? hsh::BasisSize(options.family, options.order, hsh::Part::kReciprocal)
                                            : double(options.columns.size());
  if (solver == Solver::kQr && double(S) * P > kMaxHeldDesign) solver = Solver::kTsqr;
  if (streaming && solver != Solver::kTsqr && !UsesNormalEquations(solver))
    throw hsh::Error("solver " + ToString(solver) + " holds the whole design: a fit from sums needs llt, ldlt or tsqr");
  return solver;
}

FitSums AccumulateFitSums(const Measurements& data, const FitOptions& options, Solver solver) {
  FitOptions no_folds = options;
  no_folds.lambda_rule = LambdaRule::kFixed;
  no_folds.validate = false;
  return AccumulateSums(PrepareFitProblem(data, no_folds), *FitBasis(options), solver);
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
  FitOptions no_folds = options;
  no_folds.lambda_rule = LambdaRule::kFixed;
  no_folds.validate = false;
  const FitProblem p = PrepareFitProblem(data, no_folds);
  return ResidualsOf(PredictRows(*FitBasis(options), data.x, coefficients, p.w), p);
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
  const ErrorMeasures train = rep.MeanTrain();
  m.numbers["train_rms"] = train.rms;
  m.numbers["train_nrmse"] = train.nrmse;
  m.numbers["train_rel_rms"] = train.rel_rms;
  if (rep.physics_checked) {
    m.numbers["check_min_value"] = rep.physics.min_value;
    m.numbers["check_albedo_max"] = rep.physics.albedo_max;
    m.numbers["check_far_fraction"] = rep.physics.far_fraction;
  }
  if (rep.plausible.applied) {
    const PlausibleFit& q = rep.plausible;
    m.strings["constraints"] = "plausible: f >= 0 at " + std::to_string(q.n_pairs) + " pairs, albedo <= " +
                               Format(q.max_albedo) + " at " + std::to_string(q.n_incidences) + " incidences";
    m.numbers["constraints_active_nonnegative"] = q.active_nonnegative;
    m.numbers["constraints_active_albedo"] = q.active_albedo;
    m.numbers["unconstrained_min_value"] = q.unconstrained_min;
    m.numbers["unconstrained_albedo_max"] = q.unconstrained_albedo_max;
    m.numbers["constraints_objective_increase"] = q.objective_increase;
    if (q.ridge > 0)
      rep.warnings.push_back("plausible fit: the normal matrix is singular; a ridge of " + Format(q.ridge) +
                             " decided the undetermined directions");
    if (!q.converged)
      rep.warnings.push_back("plausible fit: the constraints did not converge in their round limit; the model is "
                             "negative or above the albedo bound by up to " + Format(q.unconverged_violation) +
                             " of its largest value on the constraint set");
  }
  m.strings["regulariser"] = ToString(options.regulariser);
  m.strings["lambda_rule"] = rep.lambda_rule;
  if (!rep.solver_reason.empty()) m.strings["solver_reason"] = rep.solver_reason;
  if (options.solver.loss != Loss::kNone) m.strings["loss"] = ToString(options.solver.loss);
  std::string warn;
  for (const auto& s : rep.warnings) warn += (warn.empty() ? "" : "; ") + s;
  if (!warn.empty()) m.strings["warnings"] = warn;
  SetStatus(&rep);
  rep.time_total_s = total_seconds;
  m.numbers["time_build_s"] = rep.time_build_s;
  m.numbers["time_solve_s"] = rep.time_solve_s;
  m.numbers["time_s"] = rep.time_total_s;
}

namespace {

// Per-channel sigmas that differ between channels need one weighting each:
// the channels are fitted one by one and merged.
FitReport FitChannelsOneByOne(const Measurements& data, const FitOptions& options) {
  FitReport merged;
  for (int c = 0; c < data.n_channels(); ++c) {
    FitReport r = Fit(data.Channel(c), options);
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
    Eigen::MatrixXd noise(merged.model.noise.rows() + r.model.noise.rows(), 2);
    noise << merged.model.noise, r.model.noise;
    merged.model.noise = noise;
    if (merged.model.se_inflation.size() && r.model.se_inflation.size()) {
      Eigen::VectorXd phi(merged.model.se_inflation.size() + r.model.se_inflation.size());
      phi << merged.model.se_inflation, r.model.se_inflation;
      merged.model.se_inflation = phi;
    } else {
      merged.model.se_inflation.resize(0);
    }
    merged.model.strings["noise_model"] += "; " + r.model.strings["noise_model"];
    for (const auto& w : r.warnings) merged.warnings.push_back(data.channels[c] + ": " + w);
  }
  merged.warnings.push_back("per-channel sigmas: channels fitted one by one (covariance is channel 0's)");
  return merged;
}

// The design a dense solver holds (empty for the streaming solvers) and the
// sums every solve works from: normal equations of the held design, or the
// streamed normal equations / R factor.
struct DesignAndSums {
  Eigen::MatrixXd A;
  FitSums sums;
  double zero_fraction = -1;  // exact zeros in A (when held)
};

DesignAndSums BuildDesignOrSums(const FitProblem& p, const hsh::Basis& basis, Solver solver) {
  DesignAndSums d;
  const bool hold_design = !UsesNormalEquations(solver) && solver != Solver::kTsqr;
  if (!hold_design) {
    d.sums = AccumulateSums(p, basis, solver);
    return d;
  }
  d.A = BuildDesignMatrix(basis, p.data.x, p.w);
  d.sums.solver = solver;
  d.sums.ne.G = Gram(d.A);
  d.sums.ne.B = d.A.transpose() * p.Yw;
  d.sums.ne.yy = p.Yw.colwise().squaredNorm().transpose();
  d.sums.ne.n_samples = p.data.size();
  if (ComplementSize(p.options, basis.size()) > 0) {
    const auto comp = ComplementBasis(p.options, basis.size());
    d.sums.complement = true;
    d.sums.joint = AccumulateNormalEquations({&basis, comp.get()}, p.data.x, p.Y, p.w);
  }
  d.zero_fraction = double((d.A.array() == 0.0).count()) / double(std::max<Eigen::Index>(d.A.size(), 1));
  return d;
}

// Held-out errors at the chosen lambda: every sample predicted by the fit
// without its fold (the options' validation folds, else the problem's), in
// BRDF units; recorded in the report and the model's attributes.
void ValidateHeldOut(const FitProblem& p, const hsh::Basis& basis, internal::PlausibleSolver* plausible,
                     FitReport* rep) {
  const FitOptions& options = p.options;
  std::vector<int> fold = options.validation_fold.empty() ? p.fold : options.validation_fold;
  int n_folds = p.n_folds;
  if (!options.validation_fold.empty()) {
    if (static_cast<Eigen::Index>(fold.size()) != p.data.size())
      throw hsh::Error("fit: " + std::to_string(fold.size()) + " validation folds for " +
                       std::to_string(p.data.size()) + " samples");
    n_folds = *std::max_element(fold.begin(), fold.end()) + 1;
  }
  const Eigen::VectorXd R = PenaltyWeights(basis.index(), options.regulariser);
  // A plausible fit is validated as it was fitted: each fold's fit
  // constrained, by the final fit's solver, warm-started from the same
  // fold's earlier solution when the solver has one (a selection's
  // constrained scores over these folds, FitChosen), else from the fit's
  // own; the folds run at once (cross_validation.h).
  FoldCoefficientAdjust constrain;
  if (plausible)
    constrain = [&](int k, const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, Eigen::MatrixXd* c) {
      plausible->Constrain(G, penalty, 1.0, c, {plausible->Has(k) ? k : internal::PlausibleSolver::kLast, k});
    };
  Eigen::MatrixXd held = CrossValidatedPredictions(basis, p.data.x, p.Y, p.w, fold, n_folds, R,
                                                   rep->lambda * double(p.data.size()), constrain);
  if (options.target != Target::kBrdf) held = TargetFactor(p.data.x, options.target).cwiseInverse().asDiagonal() * held;
  const int C = static_cast<int>(p.f.cols());
  for (int c = 0; c < C; ++c) rep->validation.push_back(MeasureErrors(held.col(c), p.f.col(c)));
  rep->validation_folds = std::to_string(n_folds) + " " + ToString(options.fold_kind) + " folds";
  Model& m = rep->model;
  const ErrorMeasures mean = rep->MeanValidation();
  m.numbers["validation_rel_rms"] = mean.rel_rms;
  m.numbers["validation_nrmse"] = mean.nrmse;
  m.strings["validation_folds"] = rep->validation_folds;
}

}  // namespace

FitReport Fit(const Measurements& data, const FitOptions& options) {
  return internal::FitWithPlausibleSolver(data, options, nullptr);
}

FitReport internal::FitWithPlausibleSolver(const Measurements& data, const FitOptions& options,
                                           PlausibleSolver* shared) {
  const auto t0 = Clock::now();
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("fit options: " + why);
  data.Validate("Fit: measurements");
  auto progress = [&](const std::string& stage, double f) {
    if (options.progress) options.progress(stage, f);
  };
  if (options.use_sigma && data.sigma.cols() > 1 && data.n_channels() > 1) {
    FitReport merged = FitChannelsOneByOne(data, options);
    SetStatus(&merged);
    merged.time_total_s = Seconds(t0);
    return merged;
  }

  // y = exp(B c): Levenberg-Marquardt, its own stages (log_link_fit.h).
  if (options.link == Link::kLog) {
    FitReport rep = internal::FitLogLink(data, options);
    internal::FitNoiseModel(data, options, &rep);
    return rep;
  }

  const FitProblem problem = PrepareFitProblem(data, options);
  const auto basis = FitBasis(options);
  const Solver solver = FitSolver(options, data.size(), false);

  progress("building design", 0.0);
  const auto tb = Clock::now();
  const DesignAndSums design = BuildDesignOrSums(problem, *basis, solver);
  const double time_build = Seconds(tb);
  progress("building design", 1.0);

  SampleHooks hooks;
  std::unique_ptr<internal::PlausibleSolver> own;
  if (options.plausible) {
    if (shared && shared->Serves(*basis, options.target, options.max_albedo)) {
      hooks.plausible = shared;
      // A selection's solver has solved its folds (slots 0, 1, ...), not yet all samples.
      if (!shared->Has(internal::PlausibleSolver::kLast) && shared->Has(0)) hooks.plausible_from = 0;
    } else {
      hooks.plausible =
          (own = std::make_unique<internal::PlausibleSolver>(*basis, options.target, options.max_albedo)).get();
    }
  }
  hooks.dense_solve = [&](const Eigen::VectorXd& penalty, const SolverOptions& so) {
    return SolveLeastSquares(design.A, problem.Yw, penalty, so);
  };
  hooks.stream_qr = [&] {
    FitSums s;
    s.solver = Solver::kTsqr;
    s.tsqr = TsqrFactorise({basis.get()}, data.x, problem.Y, problem.w);
    s.ne.n_samples = data.size();
    return s;
  };
  hooks.cross_validate = [&](const Eigen::VectorXd& R, const std::vector<double>& abs_grid, int* n_folds) {
    *n_folds = problem.n_folds;
    return CrossValidate(*basis, data.x, problem.Y, problem.w, problem.fold, problem.n_folds, R, abs_grid);
  };
  auto residuals = [&](const Eigen::MatrixXd& c) {
    return ResidualsOf(design.A.size() ? Eigen::MatrixXd(design.A * c) : PredictRows(*basis, data.x, c, problem.w),
                       problem);
  };
  FitReport rep = Solve(design.sums, options, data.channels, problem.weighted(), residuals, hooks);
  rep.time_build_s = time_build;
  rep.design_zero_fraction = design.zero_fraction;
  internal::FitNoiseModel(data, options, &rep);  // for prediction intervals (noise_model.h)

  if (options.validate) {
    progress("validating", 0.0);
    ValidateHeldOut(problem, *basis, hooks.plausible, &rep);
    progress("validating", 1.0);
  }
  PhysicalCheck physics;
  if (options.physical_checks) {
    progress("physical checks", 0.0);
    physics = CheckPhysics(rep.model, data);
    progress("physical checks", 1.0);
  }
  FinishFitReport(&rep, options, options.physical_checks ? &physics : nullptr, Seconds(t0));
  return rep;
}

FitReport TryFit(const Measurements& data, const FitOptions& options) {
  if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("fit options: " + why);
  try {
    return Fit(data, options);
  } catch (const hsh::Error& e) {
    FitReport failed;
    failed.status = FitStatus::kFailed;
    failed.message = e.what();
    failed.n_samples = data.size();
    return failed;
  }
}

}  // namespace hshfit
