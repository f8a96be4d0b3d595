// Fitting a reciprocal basis to measurements: the core job of `hshfit fit`.
//
// min_c sum_s w_s (B(u_s) c - y_s)^2 + lambda sum_j R_j c_j^2 per channel,
// with w_s = 1/sigma_s^2 when sigmas are given (and use_sigma), y the BRDF (or
// f cos theta_i cos theta_o for target brdf-coscos). Fitting the reciprocal
// basis is the least-squares projection of the data onto the reciprocal
// subspace; the report says how much energy that removed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hshfit/cross_validation.h"
#include "hshfit/design_matrix.h"
#include "hshfit/error_measures.h"
#include "hshfit/fit_target.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"
#include "hshfit/physical_checks.h"
#include "hshfit/plausible_fit.h"
#include "hshfit/regularisation.h"
#include "hshfit/solver.h"
#include "hshfit/tsqr.h"

namespace hshfit {

enum class LambdaRule { kFixed, kGcv, kCv };
std::string ToString(LambdaRule r);                       // "fixed" | "gcv" | "cv"
LambdaRule LambdaRuleFromString(const std::string& name);

struct FitOptions {
  hsh::Family family = hsh::Family::kIsotropicHsh;
  int order = 4;
  Target target = Target::kBrdf;
  // Warp exponent gamma of theta_h, half/difference families only (basis.h).
  double theta_h_warp = 1.0;
  // Degree caps in theta_d and phi_d, half/difference families only
  // (basis.h; -1 = none).
  hsh::DegreeCaps caps;
  // Log link (model.h): y = exp(B c), fitted by Levenberg-Marquardt from
  // the linear fit of log y (log_link_fit.h); fixed lambda only.
  Link link = Link::kIdentity;
  SolverOptions solver;
  Regulariser regulariser = Regulariser::kRidge;
  LambdaRule lambda_rule = LambdaRule::kFixed;
  // Tikhonov weight in  (1/S) sum_s w_s r_s^2 + lambda sum_j R_j c_j^2,
  // used when lambda_rule == kFixed (independent of the number of samples).
  double lambda = 0.0;
  int folds = 5;
  FoldKind fold_kind = FoldKind::kRandom;
  std::uint64_t seed = 1;
  bool use_sigma = true;          // weight by /samples/sigma when present
  bool covariance = true;         // compute the coefficient covariance (K <= 3000)
  bool physical_checks = true;
  bool nonreciprocal_check = true;  // also fit the complement to measure removed energy
  // Physically plausible fit (plausible_fit.h): the least-squares minimum
  // under f >= 0 on a dense set of pairs (grazing included) and directional
  // albedo <= max_albedo; identity link only (the log link is positive by
  // construction).
  bool plausible = false;
  double max_albedo = 1.0;
  // The prediction-interval noise model (noise_model.h) from cross-validated
  // residuals with a model-error factor on the coefficient variance (K
  // refits from fold normal equations, about two more passes over the
  // design: --auto's choice, where the selection costs more), instead of the
  // in-sample residuals (linear fits; the log link always uses in-sample).
  bool held_out_noise = false;
  // Held-out validation at the chosen lambda (folds as fold_kind / folds):
  // every sample predicted by the fit without its fold.
  bool validate = false;
  // Given folds for validate (one per sample, 0..K-1), e.g. those of a model
  // selection; empty: made from fold_kind / folds / seed.
  std::vector<int> validation_fold;
  // Fit only these functions of the order (a pruned model, in any order;
  // they are kept in basis order); empty: every function of the order.
  std::vector<hsh::BasisIndex> columns;
  // Called with (stage, fraction done in [0, 1]) during long fits.
  std::function<void(const std::string&, double)> progress;

  // Empty if valid, else why not.
  std::string Invalid() const;
};

struct ChannelFit {
  std::string name;
  ErrorMeasures train;
  double sigma2 = 0;  // residual variance estimate (weighted), RSS / (S - dof)
};

// How a fit ended (compare Ceres' Solver::Summary::termination_type).
enum class FitStatus {
  kOk,        // fitted, nothing to warn about
  kWarnings,  // fitted, with warnings (FitReport::warnings; message holds the first)
  kFailed,    // not fitted (message says why); used where a failure is a result, e.g. one texel of many
};
std::string ToString(FitStatus s);  // "ok" | "warnings" | "failed"

// The one result of a fit: read by the model file writer (the attributes
// FinishFitReport records), the JSON writer (report_json.h) and the human
// summaries below.
struct FitReport {
  FitStatus status = FitStatus::kOk;
  std::string message;  // one line: the first warning, or why the fit failed
  Model model;
  std::vector<ChannelFit> channels;
  Eigen::Index n_samples = 0;
  double condition = 0;       // 2-norm condition of the weighted design (from Gram eigenvalues)
  int rank = 0;               // numerical rank (singular values > 1e-7 sigma_max)
  int solver_rank = -1;       // from the rank-revealing solver, if any
  std::string solver_reason;  // why the solver that ran (model.solver) did: the auto rule, or as asked
  double dof = 0;             // trace of the hat matrix
  double lambda = 0;
  std::string lambda_rule;
  std::vector<double> lambda_grid, lambda_score;  // GCV or CV curve
  double residual_energy_fraction = 0;  // ||y - y_hat||^2 / ||y||^2 (weighted, all channels)
  double nonreciprocal_energy_fraction = -1;  // energy the complement would add, / ||y||^2 (-1: not computed)
  PhysicalCheck physics;
  bool physics_checked = false;
  PlausibleFit plausible;  // the constraints of FitOptions::plausible (applied = false without them)
  std::vector<ErrorMeasures> validation;  // per channel, BRDF units (empty unless validate)
  std::string validation_folds;           // e.g. "6 incidence folds"
  std::vector<std::string> warnings;
  double design_zero_fraction = -1;  // exact zeros in the design (when built; sparse-qr pays only if high)
  double time_build_s = 0, time_solve_s = 0, time_total_s = 0;

  // Mean of the per-channel training errors (rms, nrmse, rel_rms; max_rel
  // is the largest), and the same of the held-out errors.
  ErrorMeasures MeanTrain() const;
  ErrorMeasures MeanValidation() const;
  // One line: family, order, size, samples, solver, training errors.
  std::string BriefReport() const;
  // The summary `hshfit fit` prints: the line above, lambda, condition,
  // rank, dof, held-out and training errors per channel, residual and
  // non-reciprocal energy, physical checks, time.
  std::string FullReport() const;
};

// Throws hsh::Error for invalid options and for data the fit cannot use
// (too few samples, a problem the solver refuses, ...).
FitReport Fit(const Measurements& data, const FitOptions& options);
// The same, but a fit the data cannot support is a result: status kFailed
// and the reason in `message` (used where one failure must not stop the
// rest, e.g. the texels of a texture). Invalid options still throw.
FitReport TryFit(const Measurements& data, const FitOptions& options);


// --- The same fit in stages, for samples spread over several processes ---
// Fit of the streaming solvers (llt, ldlt, tsqr) is AccumulateFitSums over
// the samples followed by SolveFitSums. Sums over disjoint row sets combine
// by addition (normal equations) or TsqrCombine (R factors), so a
// distributed fit (fitter/mpi) accumulates each process's rows, combines,
// and calls the same SolveFitSums: one solve and one set of statistics.

// Row weights of the fit (TargetRowWeights of options.target and use_sigma).
Eigen::VectorXd FitRowWeights(const Measurements& data, const FitOptions& options);

// What a streaming fit accumulates over the samples (rows weighted by w_s).
struct FitSums {
  Solver solver = Solver::kLlt;  // llt, ldlt or tsqr
  bool complement = false;       // joint / tsqr include the complement columns (non-reciprocal check)
  NormalEquations ne;            // of the basis (llt, ldlt)
  NormalEquations joint;         // of [basis, complement] (llt, ldlt, when complement)
  TsqrFactor tsqr;               // tsqr: R factor of [basis, complement, Y]
};
// The solver a fit of S samples runs (qr of a design too big to hold runs
// as tsqr); throws unless it streams (llt, ldlt, tsqr) when `streaming`.
Solver FitSolver(const FitOptions& options, Eigen::Index S, bool streaming);
// Sums over all rows of `data` for `solver`.
FitSums AccumulateFitSums(const Measurements& data, const FitOptions& options, Solver solver);
// Adds the sums of other rows (same options) into *sums.
void CombineFitSums(FitSums* sums, const FitSums& other);

// Per-channel sums of the residuals of coefficients c over samples:
// rss_c = sum_s w_s^2 (y_sc - B(u_s) c_c)^2 (target units), and the error
// sums of the predicted BRDF against the measured one.
struct ResidualSums {
  Eigen::VectorXd rss;
  std::vector<ErrorSums> errors;
  void Add(const ResidualSums& part);
};
ResidualSums FitResiduals(const Measurements& data, const FitOptions& options, const Eigen::MatrixXd& coefficients);

// Lambda (fixed or GCV), solve, condition, rank, dof, covariance and the
// non-reciprocal energy from the sums; the training errors through
// `residuals`, called once with the coefficients and returning the sums over
// all samples. `channels` names the columns of Y; `weighted` says whether
// rows carry 1/sigma weights. Throws for the cv lambda rule (it needs the
// samples). Validation and physical checks are left to the caller, then
// FinishFitReport.
FitReport SolveFitSums(const FitSums& sums, const FitOptions& options, const std::vector<std::string>& channels,
                       bool weighted, const std::function<ResidualSums(const Eigen::MatrixXd&)>& residuals);
// Records physical checks (when given: their warnings too), the statistics
// and `total_seconds` in the model's attributes.
void FinishFitReport(FitReport* report, const FitOptions& options, const PhysicalCheck* physics,
                     double total_seconds);

}  // namespace hshfit
