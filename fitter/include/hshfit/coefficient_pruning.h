// Coefficient pruning (`fit --auto`, after family, quantity, order and lambda
// are chosen): drop the basis functions that do not pay for themselves, so
// the model can be smaller than a full order.
//
// Greedy backward elimination by blocks, scored by the selection's own
// cross-validation (model_selection.h: held-out rel_rms over the score
// domain, same folds, same lambda and smoothness penalty):
//   start from every function of the order (K_0 = P);
//   step: fit the kept functions on all samples, t_j = max_c |c_jc| / se_jc
//     (se from the covariance N^-1 G N^-1 times RSS / (S - K), N = G +
//     lambda S R); drop the ceil(drop_fraction K) functions of smallest t
//     (at least one), refit and score by CV;
//   stop at one function, or when the score exceeds the start's by more
//     than stop_se of its standard errors (the path only gets worse past
//     that in practice: dropping further functions loses signal);
//   choose the smallest kept set on the path whose score is within one
//     standard error of the best score on the path and no worse than the
//     start's score plus tolerance_se of its standard errors. The default
//     0 drops only functions whose removal costs no CV error at all: with
//     few folds the standard error is large, and a one-SE tolerance trades
//     measurable held-out error for size (docs/MODEL_SELECTION.md has the
//     numbers).
// Cost per step: K_folds + 1 Cholesky (or, at lambda = 0, eigen pseudo-
// inverse) solves of K x K systems from the fold Gram matrices, which are
// built once.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "hsh/basis.h"
#include "hshfit/fit.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"

namespace hshfit {

struct PruningOptions {
  double drop_fraction = 0.1;
  double stop_se = 3.0;
  double tolerance_se = 0.0;
  bool use_sigma = true;
  double score_max_theta = 85.0 * 3.14159265358979323846 / 180.0;  // radians, as AutoOptions
  double theta_h_warp = 1.0;  // the basis' warp exponent (half/difference families, basis.h)
  hsh::DegreeCaps caps;       // the basis' degree caps (half/difference families, basis.h)
};

struct PruningStep {
  int n_coefficients = 0;
  double score = 0, score_se = 0;
};

struct Pruning {
  std::vector<hsh::BasisIndex> kept;  // in basis order
  int n_before = 0, n_after = 0;
  double score_before = 0, score_se_before = 0;  // all functions of the order
  double score_after = 0, score_se_after = 0;    // the kept ones
  std::vector<PruningStep> path;                 // path[0] is the start
};

// `fold` / `n_folds`: the folds of the selection (one per sample).
Pruning PruneCoefficients(const Measurements& data, hsh::Family family, int order, Target target, double lambda,
                          const std::vector<int>& fold, int n_folds, const PruningOptions& options = {});

}  // namespace hshfit
