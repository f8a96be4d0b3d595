// Linear least-squares solvers behind one interface, so they can be compared.
//
// Every solver minimises, for each right-hand-side column y_c,
//   || A c - y_c ||^2 + sum_j penalty_j c_j^2                          (1)
// where A is the (already weighted) S x P design matrix and `penalty` the
// diagonal lambda R of the Tikhonov term (zeros allowed). Dense QR-type and
// SVD solvers factor the augmented matrix [A; diag(sqrt(penalty))]; normal
// equation solvers factor A^T A + diag(penalty); Ceres and LSQR iterate.
// One factorisation serves all C columns where the method allows.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hshfit {

enum class Solver {
  kAuto,         // "auto" (the default): Fit() runs the streamed normal equations when the
                 // design's condition allows, else tsqr or cod; the rule is ChooseSolver in fit.cpp
  kQr,           // "qr": Householder QR of the augmented matrix
  kColPivQr,     // "colpiv-qr": column-pivoting QR (rank revealing)
  kCod,          // "cod": complete orthogonal decomposition (minimum norm)
  kLlt,          // "llt": normal equations, Cholesky; refuses a numerically rank-deficient
                 // normal matrix (hsh::Error naming the remedies)
  kLdlt,         // "ldlt": normal equations, pivoted LDL^T; on a numerically rank-deficient
                 // normal matrix, the minimum-norm solution with Solution::warning set
  kSvd,          // "svd": SVD of the augmented matrix, truncated at rcond
  kCeresDenseQr, // "ceres-dense-qr"
  kCeresSparseNormalCholesky,  // "ceres-sparse-normal-cholesky"
  kCeresCgnr,    // "ceres-cgnr": conjugate gradients on the normal equations
  kLsqr,         // "lsqr": matrix-free LSQR (Paige-Saunders)
  kSparseQr,     // "sparse-qr": Eigen::SparseQR on the design with zeros dropped
  kTsqr,         // "tsqr": tall-skinny QR over row blocks (hshfit/tsqr.h); QR accuracy,
                 // and in Fit() streamed from the basis without holding S x P
};
std::string ToString(Solver s);
Solver SolverFromString(const std::string& name);  // throws hsh::Error
std::vector<Solver> AllSolvers();
bool IsRankRevealing(Solver s);
bool UsesNormalEquations(Solver s);

enum class Loss { kNone, kHuber, kCauchy };  // robust losses (Ceres solvers only)
std::string ToString(Loss l);
Loss LossFromString(const std::string& name);

struct SolverOptions {
  Solver solver = Solver::kAuto;
  double rcond = 1e-12;       // SVD truncation / rank threshold, relative to sigma_max
  Loss loss = Loss::kNone;
  double loss_scale = 0.0;    // residual scale of the robust loss (0: 1.4826 * MAD of LS residuals)
  int max_iterations = 0;     // iterative solvers (0: a default from P)
  double tolerance = 1e-14;   // iterative solvers: relative residual tolerance
};

struct Solution {
  Eigen::MatrixXd coefficients;  // P x C
  int rank = -1;                 // numerical rank where the method reveals it, else -1
  int iterations = 0;            // iterative solvers
  std::string message;           // e.g. Ceres' brief report
  std::string warning;           // what the caller must report (Fit: FitReport::warnings),
                                 // e.g. ldlt's minimum-norm fallback on a rank-deficient matrix
};

// Solves (1). Throws hsh::Error when the method cannot (e.g. LLT of a matrix
// that is not positive definite), naming the remedy.
Solution SolveLeastSquares(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                           const Eigen::VectorXd& penalty, const SolverOptions& options);

// Solve (1) from the normal equations G = A^T A, B = A^T Y (streaming path).
// llt / ldlt only. The rank test and its threshold are those of the factor
// (fitter/src/internal/normal_matrix.h: pivot ratio and condition estimate against
// 1e-14): Solution::rank is P when the factor is used; ldlt's fallback sets
// the eigen rank and Solution::warning.
Solution SolveNormalEquations(const Eigen::MatrixXd& G, const Eigen::MatrixXd& B,
                              const Eigen::VectorXd& penalty, Solver solver);

}  // namespace hshfit
