// Private: the constrained solve of FitOptions::plausible (the convention
// and the method are in hshfit/plausible_fit.h).
#pragma once

#include <Eigen/Core>

#include "hsh/basis.h"
#include "hshfit/model.h"
#include "hshfit/plausible_fit.h"

namespace hshfit::internal {

// Replaces each column of *coefficients (the unconstrained minimisers of
// J for the normal matrix G + diag(penalty), in the basis' target units) by
// the constrained minimiser. `yy` = ||W y||^2 summed over channels scales
// the reported objective increase.
PlausibleFit ConstrainToPlausible(const Eigen::MatrixXd& G, const Eigen::VectorXd& penalty, const hsh::Basis& basis,
                                  Target target, double max_albedo, double yy, Eigen::MatrixXd* coefficients);

}  // namespace hshfit::internal
