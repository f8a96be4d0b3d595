// Private: solver back ends that pull in heavy headers live in their own
// translation units (Ceres in ceres_least_squares.cpp, LSQR in lsqr.cpp).
#pragma once

#include "hshfit/solver.h"

namespace hshfit::internal {

Solution SolveWithCeres(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                        const Eigen::VectorXd& penalty, const SolverOptions& options);
Solution SolveWithLsqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                       const Eigen::VectorXd& penalty, const SolverOptions& options);

}  // namespace hshfit::internal
