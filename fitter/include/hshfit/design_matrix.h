// Design matrices and Gram (normal) matrices of a basis at a set of samples,
// built in parallel row blocks (the hot path of every fit).
//
// Row s of the design matrix is w_s B_j(u_i[s], u_o[s]), j = 0..P-1, with
// per-row weight w_s (1/sigma_s for weighted fits, 1 otherwise).
#pragma once

#include <Eigen/Core>

#include "hsh/basis.h"

namespace hshfit {

// Number of worker threads used by the builders (hardware concurrency, at
// least 1; HSHFIT_THREADS overrides).
int WorkerThreads();

// The S x P design matrix; `row_weight` empty means all ones.
Eigen::MatrixXd BuildDesignMatrix(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                  const Eigen::VectorXd& row_weight = Eigen::VectorXd());

// Normal equations accumulated over row blocks without holding S x P:
// G = A^T A (P x P), B = A^T Y (P x C), yy = diag(Y^T Y) with A's rows and
// Y's rows weighted by `row_weight`.
struct NormalEquations {
  Eigen::MatrixXd G, B;
  Eigen::VectorXd yy;
  Eigen::Index n_samples = 0;
};
NormalEquations AccumulateNormalEquations(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                          const Eigen::MatrixXd& Y,
                                          const Eigen::VectorXd& row_weight = Eigen::VectorXd());

}  // namespace hshfit
