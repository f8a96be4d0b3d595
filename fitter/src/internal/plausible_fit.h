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
// `basis` must outlive the solver. Solves run one at a time (not
// thread-safe); a sequence of solves is deterministic.
class PlausibleSolver {
 public:
  PlausibleSolver(const hsh::Basis& basis, Target target, double max_albedo);
  ~PlausibleSolver();
  PlausibleSolver(const PlausibleSolver&) = delete;
  PlausibleSolver& operator=(const PlausibleSolver&) = delete;
  PlausibleFit Constrain(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, double yy,
                         Eigen::MatrixXd* coefficients);

 private:
  struct Sets;
  std::unique_ptr<Sets> sets_;
  double max_albedo_;
};

// One solve: PlausibleSolver(basis, target, max_albedo).Constrain(...).
PlausibleFit ConstrainToPlausible(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, const hsh::Basis& basis,
                                  Target target, double max_albedo, double yy, Eigen::MatrixXd* coefficients);

}  // namespace hshfit::internal
