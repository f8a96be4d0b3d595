// Private: the constrained solve of FitOptions::plausible (the convention
// and the method are in hshfit/plausible_fit.h).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "hsh/basis.h"
#include "hshfit/model.h"
#include "hshfit/plausible_fit.h"

namespace hshfit::internal {

// Replaces each column of *coefficients (the unconstrained minimisers of
// J for the normal matrix G + diag(penalty), in the basis' target units) by
// the constrained minimiser. `yy` = ||W y||^2 summed over channels scales
// the reported objective increase.
// The same for many solves of one basis and target (the folds of a
// cross-validation, the final fit and its validation): the constraint sets'
// design is built once, and each solve starts from the constraints active
// in the last one (per channel), so it takes the rounds of what changed.
// `basis` must outlive the solver.
//
// Warm starts are kept in numbered slots: a solve starts from the
// constraints active at the end of the last solve recorded under
// `warm.from` (none recorded: from none, a cold solve) and records its own
// under `warm.to`. The default {kLast, kLast} chains every solve to the one
// before. The folds of a cross-validation use their fold number k >= 0, so
// that a later sequence over the same folds (the final fit's validation
// after the selection's constrained scores) starts each fold from its own
// earlier solution. Solves that record under different slots and read no
// slot another of them records may run at once on several threads; the
// result of a solve depends only on its problem and on the `from` slot's
// contents, so a given sequence of solves is deterministic on any number of
// threads.
struct PlausibleWarmStart {
  int from = -1;  // PlausibleSolver::kLast
  int to = -1;
};
class PlausibleSolver {
 public:
  static constexpr int kLast = -1;
  using WarmStart = PlausibleWarmStart;
  PlausibleSolver(const hsh::Basis& basis, Target target, double max_albedo);
  ~PlausibleSolver();
  PlausibleSolver(const PlausibleSolver&) = delete;
  PlausibleSolver& operator=(const PlausibleSolver&) = delete;
  PlausibleFit Constrain(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, double yy,
                         Eigen::MatrixXd* coefficients, WarmStart warm = {});
  // Whether a solve has recorded under `slot`.
  bool Has(int slot) const;
  // Whether this solver is the one of `basis` (the same functions), `target`
  // and `max_albedo` (its sets and warm starts serve such a fit).
  bool Serves(const hsh::Basis& basis, Target target, double max_albedo) const;

 private:
  struct Sets;
  std::unique_ptr<Sets> sets_;
  double max_albedo_;
};

// A solver together with the basis it serves (kept alive with it), to be
// handed on: model selection's for its chosen model, to the final fit.
struct OwnedPlausibleSolver {
  OwnedPlausibleSolver(std::unique_ptr<hsh::Basis> b, Target target, double max_albedo)
      : basis(std::move(b)), solver(*basis, target, max_albedo) {}
  std::unique_ptr<hsh::Basis> basis;
  PlausibleSolver solver;
};

// One solve: PlausibleSolver(basis, target, max_albedo).Constrain(...).
PlausibleFit ConstrainToPlausible(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, const hsh::Basis& basis,
                                  Target target, double max_albedo, double yy, Eigen::MatrixXd* coefficients);

}  // namespace hshfit::internal
