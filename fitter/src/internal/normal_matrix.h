// Private: solving with a normal matrix N = A^T A + diag(penalty) (symmetric
// positive semi-definite) that knows its numerical rank. Every path that
// factors a Gram (solvers llt / ldlt, the streamed and distributed fits,
// texels, cross-validation, the GCV path) goes through this file, so the
// rank test and its threshold exist once.
//
// Rank test, from the factor itself. For a Cholesky N = L L^T or a pivoted
// N = P^T L D L^T P with pivots d_j (d_j = L_jj^2 for LLT), in exact arithmetic
//   lambda_min(N) <= min_j d_j   and   max_j N_jj <= lambda_max(N)
// (each pivot is a Schur-complement diagonal, 1 / (N_k^-1)_kk of a leading
// block N_k; interlacing), so the pivot ratio
//   rho = min_j d_j / max_j N_jj >= 1 / cond_2(N).                       (1)
// Eigen's 1-norm estimate rcond_1 ~ 1 / cond_1(N) >= 1 / (P cond_2(N)).   (2)
// N is declared rank deficient when rho < kRankRatio, or rcond_1 <
// kRankRatio / P, or the factorisation fails (a pivot <= 0): by (1) and (2)
// each test fires only when cond_2(N) > 1 / kRankRatio, so a matrix is never
// refused that the fit's reported rank (singular values of A above 1e-7 of
// the largest, i.e. eigenvalues of N above 1e-14 of the largest) calls full.
#pragma once

#include <Eigen/Core>
#include <string>

namespace hshfit::internal {

// kRankRatio = 1e-14 (~45 eps): the eigenvalue ratio below which the fit
// counts a direction as not determined (FitReport::rank). It is also above
// the rounding floor of the pivots of an exactly singular N: the computed
// factor is exact for N + dN with |dN| <~ c sqrt(P) u max N_jj (Higham,
// Accuracy and Stability, Thm 10.3, typical rather than worst case), i.e.
// below 1e-14 max N_jj for P up to several thousand, so an exactly rank
// deficient N is refused whatever kernel rounded it. A full-rank N near the
// threshold (cond_2 ~ 1e14) leaves about P eps cond ~ 1e-2 relative accuracy
// in the coefficients of a normal-equation solve: not worth returning.
constexpr double kRankRatio = 1e-14;

enum class Factorisation { kLlt, kLdlt };

// What the factor says about N.
struct RankCheck {
  bool full_rank = false;   // none of the tests of the file comment fired
  bool factored = false;    // the factorisation ran to the end with pivots > 0
  double pivot_ratio = 0;   // rho of (1); 0 when a pivot is <= 0
  double rcond = 0;         // Eigen's rcond() estimate of (2); 0 when not factored
  std::string Describe() const;  // "pivot ratio 3e-17, rcond 1e-18 (threshold 1e-14)"
};

struct NormalSolution {
  Eigen::MatrixXd x;        // N^-1 B, or N^+ B after the minimum-norm fallback
  Eigen::MatrixXd inverse;  // N^-1 or N^+, when asked for
  RankCheck check;          // of the factor
  int rank = 0;             // P when the factor was used, else the eigen rank
  bool fallback = false;    // true: x is the minimum-norm eigen solve
};

// Factors N (lower triangle used) and runs the rank test. When N is full
// rank, x = N^-1 B from the factor. Otherwise, with `minimum_norm_fallback`,
// x = N^+ B from an eigen-decomposition of N with eigenvalues below
// `pinv_ratio` lambda_max dropped (the minimum-norm least-squares solution;
// rank = the number kept); without it, x is left empty (the caller refuses,
// naming its own settings). `accept_ratio` (>= kRankRatio) lets a caller
// demand healthier pivots before it trusts the factor.
NormalSolution SolveNormalMatrix(const Eigen::MatrixXd& N, const Eigen::MatrixXd& B, Factorisation f,
                                 bool minimum_norm_fallback, bool want_inverse = false,
                                 double accept_ratio = kRankRatio, double pinv_ratio = kRankRatio);

// The rank test of the file comment on N alone (an LLT), for callers that
// factor N themselves (the generalised eigenproblem of the GCV path); `L`
// receives the Cholesky factor when not null and the factorisation ran.
RankCheck CheckNormalMatrix(const Eigen::MatrixXd& N, Eigen::MatrixXd* L = nullptr);

}  // namespace hshfit::internal
