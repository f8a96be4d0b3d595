// Tall-skinny QR (TSQR) over row blocks: Householder-QR accuracy with
// bounded memory, for fits whose normal equations would lose digits
// (cond(A)^2 * eps no longer small) and whose design is too big to hold.
//
// The augmented matrix M = [A_0, A_1, ..., Y] (weighted rows, the columns of
// one or more bases, then the C right-hand sides) is reduced block by block:
// each worker thread keeps an upper-triangular R_t ((P + C) x (P + C)) and
// absorbs each new row block with LAPACK dtpqrt (QR of [R_t; block], the
// triangular-pentagonal QR that skips R's zeros), then the threads' R_t are
// merged the same way. R is the R factor of M, so with P columns of the
// first basis:
//   R = [R11 z; 0 r]  ->  coefficients solve R11 c = z (Householder QR of A),
//   residual sums of squares per channel are the column norms of r, and
//   A^T A = R11^T R11, A^T Y = R11^T z exactly in exact arithmetic.
// Prefix columns keep their meaning: the R factor of the first k columns is
// the leading k x k block (so a basis and its complement share one pass).
// Memory O((P + C)^2 + block (P + C)) per thread; flops about 2 S (P + C)^2,
// twice the Gram's.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hsh/basis.h"
#include "hshfit/solver.h"

namespace hshfit {

struct TsqrFactor {
  Eigen::MatrixXd R;          // upper triangular (K + C) x (K + C), K = sum of basis sizes
  Eigen::Index n_columns = 0; // K
  Eigen::Index n_rows = 0;    // rows absorbed (samples)
};

// Streams the rows w_s [B(x_s), y_s] of `bases` (side by side) and Y.
TsqrFactor TsqrFactorise(const std::vector<const hsh::Basis*>& bases, const hsh::DirectionPairs& x,
                         const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight = Eigen::VectorXd());
// The same for a held matrix A (rows already weighted).
TsqrFactor TsqrFactorise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y);

// Combines the factor of another set of rows (e.g. another process's share
// of the samples) into *f: f->R <- R factor of [f->R; other.R] (dtpqrt, as
// the worker threads' factors are merged), rows added. Both must have the
// same columns.
void TsqrCombine(TsqrFactor* f, const TsqrFactor& other);

// Least squares (1) of solver.h on the first P columns of the factor (P <= K),
// with the Tikhonov rows diag(sqrt(penalty)) absorbed into R (penalty may be
// empty). Throws hsh::Error when R11 is singular.
Solution TsqrSolve(const TsqrFactor& f, Eigen::Index P, const Eigen::VectorXd& penalty);

// Normal equations of the first P columns recovered from the factor:
// G = R11^T R11 (P x P), B = R11^T z (P x C), yy per channel.
void TsqrNormalEquations(const TsqrFactor& f, Eigen::Index P, Eigen::MatrixXd* G, Eigen::MatrixXd* B,
                         Eigen::VectorXd* yy);

}  // namespace hshfit
