// Design matrices and Gram (normal) matrices of a basis at a set of samples,
// built in parallel row blocks (the hot path of every fit).
//
// Row s of the design matrix is w_s B_j(u_i[s], u_o[s]), j = 0..P-1, with
// per-row weight w_s (1/sigma_s for weighted fits, 1 otherwise).
//
// Threads: the rows are split into one contiguous range per worker thread;
// each thread evaluates its rows block by block and updates its own P x P
// Gram with a single-threaded OpenBLAS dsyrk (OpenBLAS's own threading
// barely uses a second core at these sizes), and the per-thread results are
// added at the end. OpenBLAS is switched to one thread while the workers
// run and restored afterwards, so concurrent fits in one process should
// share one set of workers (HSHFIT_THREADS) rather than run side by side.
// Sums are per thread in row order, so results depend on the thread count
// only through the final addition of the per-thread partial sums.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "hsh/basis.h"

namespace hshfit {

// Number of worker threads used by the builders (hardware concurrency, at
// least 1; HSHFIT_THREADS overrides).
int WorkerThreads();

// Rows per block of the streaming builders for P columns (about 8 MB of
// doubles per block: long enough for BLAS-3 rates, short enough for L2/L3).
Eigen::Index StreamBlockRows(Eigen::Index P);

// Calls body(begin, count, thread) for consecutive blocks of at most `block`
// rows of [0, n): thread t gets the t-th contiguous share of the rows, in
// order; at most WorkerThreads() threads (fewer for small n). Exceptions in
// a worker are rethrown in the caller. OpenBLAS runs single-threaded inside.
void ForEachRowBlock(Eigen::Index n, Eigen::Index block,
                     const std::function<void(Eigen::Index begin, Eigen::Index count, int thread)>& body);
// The number of threads ForEachRowBlock will use for n rows.
int RowBlockThreads(Eigen::Index n);

// The S x P design matrix; `row_weight` empty means all ones.
Eigen::MatrixXd BuildDesignMatrix(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                  const Eigen::VectorXd& row_weight = Eigen::VectorXd());

// G = A^T A (full symmetric P x P) of a held matrix, row-split over the
// worker threads with BLAS dsyrk.
Eigen::MatrixXd Gram(const Eigen::MatrixXd& A);

// Normal equations accumulated over row blocks without holding S x P:
// G = A^T A (P x P), B = A^T Y (P x C), yy = diag(Y^T Y) with A's rows and
// Y's rows weighted by `row_weight`. Memory O(P^2 + block P) per thread.
struct NormalEquations {
  Eigen::MatrixXd G, B;
  Eigen::VectorXd yy;
  Eigen::Index n_samples = 0;
};
NormalEquations AccumulateNormalEquations(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                          const Eigen::MatrixXd& Y,
                                          const Eigen::VectorXd& row_weight = Eigen::VectorXd());
// The same for the columns of several bases side by side ([A_0, A_1, ...],
// e.g. a reciprocal basis and its complement in one pass over the samples).
NormalEquations AccumulateNormalEquations(const std::vector<const hsh::Basis*>& bases,
                                          const hsh::DirectionPairs& x, const Eigen::MatrixXd& Y,
                                          const Eigen::VectorXd& row_weight = Eigen::VectorXd());

// A c (S x C, weighted rows as above) without holding the design matrix.
Eigen::MatrixXd PredictRows(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                            const Eigen::MatrixXd& coefficients,
                            const Eigen::VectorXd& row_weight = Eigen::VectorXd());

}  // namespace hshfit
