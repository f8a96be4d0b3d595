// The rank-revealing fit of the nested-model tests: the COD of the TSQR R
// factor is the COD of the tall design (same rank, same minimum-norm
// solution).
#include "internal/nested_models.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

namespace hshfit::internal {
namespace {

TEST(NestedModels, CodOfTheTsqrFactorIsTheCodOfATallRankDeficientDesign) {
  const Eigen::Index S = 3000, P = 40;
  std::srand(5);
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(S, P);
  // Three exact dependencies: the rank is 37.
  A.col(7) = A.col(3) - 2 * A.col(5);
  A.col(20) = 0.5 * A.col(1);
  A.col(39) = A.col(0) + A.col(2) + A.col(38);
  Eigen::MatrixXd Y(S, 2);
  Y.col(0) = A * Eigen::VectorXd::LinSpaced(P, -1, 1) + 0.01 * Eigen::VectorXd::Random(S);
  Y.col(1) = Eigen::VectorXd::Random(S);
  const double tol = 1e-10;
  const RankRevealingFit direct = SolveCod(A, Y, tol);
  const RankRevealingFit tall = SolveCodOfTall(A, Y, tol);
  EXPECT_EQ(direct.rank, 37);
  EXPECT_EQ(tall.rank, direct.rank);
  // Both are backward stable QR-based solutions of a problem with
  // condition ~1e2 on the kept subspace: they agree to ~1e-13 relative
  // (1e-10 leaves room for any BLAS kernel; a wrong R block is O(1) off).
  const double scale = direct.coefficients.cwiseAbs().maxCoeff();
  EXPECT_LE((tall.coefficients - direct.coefficients).cwiseAbs().maxCoeff(), 1e-10 * scale);
  // Fewer rows than columns plus values: the direct COD.
  const RankRevealingFit small = SolveCodOfTall(A.topRows(30), Y.topRows(30), tol);
  EXPECT_EQ(small.rank, SolveCod(A.topRows(30), Y.topRows(30), tol).rank);
}

TEST(NestedModels, NestedCodsFromOneFactorAreEachModelsOwn) {
  // The small model is the first 25 of the 40 columns, rank deficient in
  // both (one dependency inside the small model, one only in the large).
  const Eigen::Index S = 3000, P = 40, Ps = 25;
  std::srand(9);
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(S, P);
  A.col(10) = A.col(3) - 2 * A.col(5);
  A.col(30) = 0.5 * A.col(1) + A.col(29);
  Eigen::MatrixXd Y(S, 2);
  Y.col(0) = A * Eigen::VectorXd::LinSpaced(P, -1, 1) + 0.01 * Eigen::VectorXd::Random(S);
  Y.col(1) = Eigen::VectorXd::Random(S);
  const double tol = 1e-10;
  const auto [small, large] = SolveNestedCodsOfTall(A, Ps, Y, tol);
  const RankRevealingFit own_small = SolveCod(A.leftCols(Ps), Y, tol), own_large = SolveCod(A, Y, tol);
  EXPECT_EQ(own_small.rank, 24);
  EXPECT_EQ(own_large.rank, 38);
  EXPECT_EQ(small.rank, own_small.rank);
  EXPECT_EQ(large.rank, own_large.rank);
  // As above: backward stable QR-based solutions at condition ~1e2 agree to
  // ~1e-13 relative; the wrong block of R (or of z) is O(1) off.
  ASSERT_EQ(small.coefficients.rows(), Ps);
  EXPECT_LE((small.coefficients - own_small.coefficients).cwiseAbs().maxCoeff(),
            1e-10 * own_small.coefficients.cwiseAbs().maxCoeff());
  EXPECT_LE((large.coefficients - own_large.coefficients).cwiseAbs().maxCoeff(),
            1e-10 * own_large.coefficients.cwiseAbs().maxCoeff());
  // Fewer rows than columns plus values: the direct CODs.
  const auto [s30, l30] = SolveNestedCodsOfTall(A.topRows(30), Ps, Y.topRows(30), tol);
  EXPECT_EQ(s30.rank, SolveCod(A.topRows(30).leftCols(Ps), Y.topRows(30), tol).rank);
  EXPECT_EQ(l30.rank, SolveCod(A.topRows(30), Y.topRows(30), tol).rank);
}

}  // namespace
}  // namespace hshfit::internal
