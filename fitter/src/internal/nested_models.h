// Private: the pieces of a nested-model F test shared by the reciprocity
// model test (reciprocity_model_comparison.cpp) and the anisotropy test
// (anisotropy.cpp): a rank-revealing least-squares fit of each model and
// the upper tail of the F distribution of
//   F = ((RSS_small - RSS_big) / d1) / (RSS_big / d2),
// d1 = rank_big - rank_small, d2 = S - rank_big.
#pragma once

#include <Eigen/Core>

namespace hshfit::internal {

struct RankRevealingFit {
  int rank = 0;
  Eigen::MatrixXd coefficients;
};

// Minimum-norm least squares min ||A c - Y|| by complete orthogonal
// decomposition; pivots below rank_tolerance times the largest count as zero.
RankRevealingFit SolveCod(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y, double rank_tolerance);

// P(F(d1, d2) > f): 1 for f <= 0 (or NaN), 0 for f = inf and where it underflows.
double FisherUpperTail(double f, double d1, double d2);

}  // namespace hshfit::internal
