// Private: the pieces of a nested-model F test shared by the reciprocity
// model test (reciprocity_model_comparison.cpp) and the anisotropy test
// (anisotropy.cpp): a rank-revealing least-squares fit of each model and
// the upper tail of the F distribution of
//   F = ((RSS_small - RSS_big) / d1) / (RSS_big / d2),
// d1 = rank_big - rank_small, d2 = S - rank_big.
#pragma once

#include <Eigen/Core>
#include <utility>

namespace hshfit::internal {

struct RankRevealingFit {
  int rank = 0;
  Eigen::MatrixXd coefficients;
};

// Minimum-norm least squares min ||A c - Y|| by complete orthogonal
// decomposition; pivots below rank_tolerance times the largest count as zero.
RankRevealingFit SolveCod(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, double rank_tolerance);
// The same through the R factor of [A, Y] (TSQR, tsqr.h: row blocks on
// every worker thread): with [A, Y] = Q [R11 z; 0 r], ||A c - Y||^2 =
// ||R11 c - z||^2 + ||r||^2 and R11 has A's column norms, inner products
// and singular values, so the COD of R11 has the same pivots, rank and
// minimum-norm solution (to rounding) at a fraction of the cost when A is
// tall (S >> P).
RankRevealingFit SolveCodOfTall(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, double rank_tolerance);
// SolveCodOfTall of the first P_small columns of A and of all of A (nested
// models), from one R factor of [A, Y]: Householder QR's first P_small steps
// see only those columns, so the R factor of [A_small, Y] is R's leading
// P_small x P_small block with the leading P_small entries of Y's columns
// (||A_small c - Y||^2 = ||R11_small c - z_small||^2 + the rest of z's
// squares, a constant).
std::pair<RankRevealingFit, RankRevealingFit> SolveNestedCodsOfTall(const Eigen::MatrixXd& A, Eigen::Index P_small,
                                                                    const Eigen::MatrixXd& Y, double rank_tolerance);

// P(F(d1, d2) > f): 1 for f <= 0 (or NaN), 0 for f = inf and where it underflows.
double FisherUpperTail(double f, double d1, double d2);

}  // namespace hshfit::internal
