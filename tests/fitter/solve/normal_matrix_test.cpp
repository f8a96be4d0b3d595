// The rank test of the normal-matrix solve (fitter/src/internal/normal_matrix.h):
// exactly and nearly singular matrices are refused by both factorisations,
// well- and moderately ill-conditioned ones are not; the minimum-norm
// fallback returns N^+ B.
#include "internal/normal_matrix.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace hshfit::internal {
namespace {

Eigen::MatrixXd Random(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index k = 0; k < M.size(); ++k) M.data()[k] = n(rng);
  return M;
}

// N = L diag(d) L^T with L unit lower triangular, off-diagonal entries
// 0.1 x N(0, 1) (cond(L) ~ 2): the Cholesky pivots of N are d (up to
// rounding of ~P eps max d), and cond_2(N) ~ max d / min d.
Eigen::MatrixXd WithPivots(const Eigen::VectorXd& d, unsigned seed) {
  const Eigen::Index P = d.size();
  Eigen::MatrixXd L = Eigen::MatrixXd::Identity(P, P);
  const Eigen::MatrixXd r = Random(P, P, seed);
  for (Eigen::Index j = 0; j < P; ++j)
    for (Eigen::Index i = j + 1; i < P; ++i) L(i, j) = 0.1 * r(i, j);
  return L * d.asDiagonal() * L.transpose();
}

constexpr Factorisation kBoth[] = {Factorisation::kLlt, Factorisation::kLdlt};

TEST(NormalMatrix, ExactlyRankDeficientGramIsRefused) {
  // A column repeated exactly: N = A^T A is singular in exact arithmetic;
  // whatever pivot rounding leaves (~sqrt(P) eps max N_jj) is far below
  // the threshold kRankRatio = 1e-14.
  Eigen::MatrixXd A = Random(300, 12, 1);
  A.col(7) = A.col(3);
  const Eigen::MatrixXd N = A.transpose() * A, B = A.transpose() * Random(300, 2, 2);
  for (Factorisation f : kBoth) {
    const NormalSolution s = SolveNormalMatrix(N, B, f, false);
    EXPECT_FALSE(s.check.full_rank) << s.check.Describe();
    EXPECT_EQ(s.x.size(), 0);  // refused: nothing returned
    EXPECT_FALSE(s.fallback);
  }
  EXPECT_FALSE(CheckNormalMatrix(N).full_rank);
}

TEST(NormalMatrix, NearlySingularMatrixIsRefused) {
  // cond_2(N) ~ 1e15: the smallest pivot 1e-15 max d, computed to within
  // ~1e-16 max d (absolute rounding of the factorisation), is 10x below
  // kRankRatio whichever kernel or factorisation runs.
  Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(20, 1.0, 2.0);
  d[19] = 1e-15;
  const Eigen::MatrixXd N = WithPivots(d, 3);
  const Eigen::MatrixXd B = Random(20, 1, 4);
  for (Factorisation f : kBoth) {
    const NormalSolution s = SolveNormalMatrix(N, B, f, false);
    EXPECT_FALSE(s.check.full_rank) << s.check.Describe();
    EXPECT_LT(s.check.pivot_ratio, 1e-14);
  }
  EXPECT_FALSE(CheckNormalMatrix(N).full_rank);
}

TEST(NormalMatrix, WellAndModeratelyIllConditionedMatricesAreSolved) {
  // cond ~ 20 and ~ 1e12: both above the threshold (pivot ratios ~ 5e-2 and
  // ~ 5e-13, computed to ~1e-16), so both are factored and solved.
  for (double small : {0.1, 1e-12}) {
    Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(20, 1.0, 2.0);
    d[19] = small;
    const Eigen::MatrixXd N = WithPivots(d, 5);
    const Eigen::MatrixXd x_true = Random(20, 2, 6);
    const Eigen::MatrixXd B = N * x_true;
    for (Factorisation f : kBoth) {
      const NormalSolution s = SolveNormalMatrix(N, B, f, true, true);
      EXPECT_TRUE(s.check.full_rank) << small << ": " << s.check.Describe();
      EXPECT_FALSE(s.fallback);
      EXPECT_EQ(s.rank, 20);
      // A backward-stable solve: relative residual ~ P eps, whatever cond(N).
      EXPECT_LT((N * s.x - B).norm() / B.norm(), 1e-13) << small;
      // inverse: N N^-1 = I to ~ cond(N) P eps (cond <= 1e13: below 1e-1).
      EXPECT_LT((N * s.inverse - Eigen::MatrixXd::Identity(20, 20)).norm(), small > 1e-6 ? 1e-12 : 1e-1) << small;
    }
    EXPECT_TRUE(CheckNormalMatrix(N).full_rank) << small;
  }
}

TEST(NormalMatrix, FallbackIsTheMinimumNormSolution) {
  Eigen::MatrixXd A = Random(300, 12, 7);
  A.col(7) = A.col(3);
  const Eigen::MatrixXd Y = Random(300, 2, 8);
  const Eigen::MatrixXd N = A.transpose() * A, B = A.transpose() * Y;
  const NormalSolution s = SolveNormalMatrix(N, B, Factorisation::kLdlt, true, true);
  EXPECT_TRUE(s.fallback);
  EXPECT_EQ(s.rank, 11);
  // The minimum-norm least-squares solution, from the SVD of A itself; A has
  // cond ~ 2 on its range, so the two agree to ~1e-14 (1e-10 leaves margin).
  const Eigen::MatrixXd ref = A.bdcSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(Y);
  EXPECT_LT((s.x - ref).norm() / ref.norm(), 1e-10);
  // The pseudo-inverse leaves the null direction e_3 - e_7 alone.
  EXPECT_LT(std::abs((s.inverse.col(3) - s.inverse.col(7)).norm()), 1e-10 * s.inverse.norm());
}

}  // namespace
}  // namespace hshfit::internal
