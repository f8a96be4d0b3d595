// Private: the per-fold normal equations of a held, weighted design, shared
// by model selection's cross-validation (cv_problem.cpp) and the anisotropy
// test (anisotropy.cpp). For fold k with rows R_k:
//   A_k = A[R_k, :], Y_k = Y[R_k, :], G_k = A_k^T A_k, B_k = A_k^T Y_k,
//   yy_k = column norms^2 of Y_k,
// and their totals G, B, yy (summed in fold order). The training system of
// fold k is the total minus fold k's (cross_validation.h); A_k predicts its
// held-out rows.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hshfit::internal {

struct FoldSystems {
  std::vector<Eigen::MatrixXd> A, Y, G, B;
  std::vector<Eigen::VectorXd> yy;
  Eigen::MatrixXd G_total, B_total;
  Eigen::VectorXd yy_total;
};

// `rows[k]`: the rows of fold k (every row in at most one fold).
FoldSystems SplitIntoFolds(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                           const std::vector<std::vector<Eigen::Index>>& rows);

}  // namespace hshfit::internal
