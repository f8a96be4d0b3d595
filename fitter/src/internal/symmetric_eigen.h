// Private: eigen-decomposition of a symmetric matrix through LAPACK dsyevd
// (OpenBLAS, threaded), several times faster than Eigen's
// SelfAdjointEigenSolver at the P ~ 10^3 of the fit's statistics.
#pragma once

#include <Eigen/Core>

namespace hshfit::internal {

struct SymmetricEigen {
  Eigen::VectorXd values;   // ascending
  Eigen::MatrixXd vectors;  // columns, orthonormal (empty unless requested)
};

// Uses the lower triangle of A. Throws hsh::Error if LAPACK does not converge.
SymmetricEigen EigenDecompose(const Eigen::MatrixXd& A, bool vectors);

}  // namespace hshfit::internal
