// Private: the per-fold normal equations of a weighted design, shared by
// model selection's cross-validation (cv_problem.cpp) and the anisotropy
// test (anisotropy.cpp). For fold k with rows R_k and row weights w:
//   A_k = A[R_k, :], Y_k = Y[R_k, :], W_k = diag(w[R_k]),
//   G_k = A_k^T W_k^2 A_k, B_k = A_k^T W_k^2 Y_k, yy_k = column norms^2 of W_k Y_k,
// and their totals G, B, yy (summed in fold order). The training system of
// fold k is the total minus fold k's (cross_validation.h); A_k predicts its
// held-out rows. Each G_k is one BLAS dsyrk over the fold's rows (no row
// split), so with BLAS single-threaded (internal/blas_threads.h) the sums
// do not depend on how many folds or problems run at once.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hsh/basis.h"

namespace hshfit::internal {

// The whole system of a held, already weighted design (w = 1).
struct FoldSystems {
  std::vector<Eigen::MatrixXd> A, Y, G, B;
  std::vector<Eigen::VectorXd> yy;
  Eigen::MatrixXd G_total, B_total;
  Eigen::VectorXd yy_total;
};

// `rows[k]`: the rows of fold k (every row in at most one fold).
FoldSystems SplitIntoFolds(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                           const std::vector<std::vector<Eigen::Index>>& rows);

// The unweighted design A_k of `basis` at the samples rows[k] of x, in that
// order, one matrix per fold (the S x P design is never held whole).
std::vector<Eigen::MatrixXd> FoldDesigns(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                         const std::vector<std::vector<Eigen::Index>>& rows);

// G_k of fold designs A_k (FoldDesigns) with row weights w (S entries,
// indexed by sample; empty: none).
struct FoldGrams {
  std::vector<Eigen::MatrixXd> G;
  Eigen::MatrixXd total;
};
FoldGrams MakeFoldGrams(const std::vector<Eigen::MatrixXd>& A, const Eigen::VectorXd& w,
                        const std::vector<std::vector<Eigen::Index>>& rows);

// B_k and yy_k of fold designs A_k for the S x C values Y (unweighted) and
// row weights w (empty: none).
struct FoldRhs {
  std::vector<Eigen::MatrixXd> B;
  std::vector<Eigen::VectorXd> yy;
  Eigen::MatrixXd B_total;
  Eigen::VectorXd yy_total;
};
FoldRhs MakeFoldRhs(const std::vector<Eigen::MatrixXd>& A, const Eigen::MatrixXd& Y, const Eigen::VectorXd& w,
                    const std::vector<std::vector<Eigen::Index>>& rows);

}  // namespace hshfit::internal
