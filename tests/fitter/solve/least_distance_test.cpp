// NNLS and least-distance programming (internal/least_distance.h): known
// answers, and the KKT conditions of random and degenerate problems.
#include "internal/least_distance.h"

#include <gtest/gtest.h>

#include <random>

namespace hshfit::internal {
namespace {

TEST(Nnls, KnownAnswers) {
  // Identity: u = max(e, 0).
  const Eigen::VectorXd e = (Eigen::VectorXd(3) << 1.0, -2.0, 0.5).finished();
  const NnlsResult r = Nnls(Eigen::MatrixXd::Identity(3, 3), e);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.u[0], 1.0, 1e-15);  // exact arithmetic on the identity: rounding only
  EXPECT_EQ(r.u[1], 0.0);
  EXPECT_NEAR(r.u[2], 0.5, 1e-15);
  // Two columns pulling against each other: the unconstrained minimiser
  // (1, -1) is infeasible, the constrained one keeps column 0 alone.
  Eigen::MatrixXd M(3, 2);
  M << 1, 1, 0, 1, 1, 0;
  const Eigen::VectorXd y = (Eigen::VectorXd(3) << 1.0, -1.0, 2.0).finished();
  const NnlsResult s = Nnls(M, y);
  // min over u0 of (u0 - 1)^2 + 1 + (u0 - 2)^2: u0 = 1.5, u1 = 0.
  EXPECT_NEAR(s.u[0], 1.5, 1e-14);
  EXPECT_EQ(s.u[1], 0.0);
}

// KKT of min ||z|| s.t. E z >= f: feasibility, z = E^T lambda with lambda
// >= 0, and lambda_j (E_j z - f_j) = 0. Tolerances: the problems are of
// unit scale and well conditioned, so a backward-stable solve meets each
// condition to ~1e-13; 1e-10 leaves room for the accumulated active-set
// steps without hiding a wrong active set (which violates one by O(1)).
void ExpectKkt(const Eigen::MatrixXd& E, const Eigen::VectorXd& f, const LeastDistanceResult& r) {
  ASSERT_TRUE(r.feasible);
  ASSERT_TRUE(r.converged);
  const Eigen::VectorXd slack = E * r.z - f;
  EXPECT_GT(slack.minCoeff(), -1e-10);
  EXPECT_GE(r.multipliers.minCoeff(), 0.0);
  EXPECT_LT((r.z - E.transpose() * r.multipliers).norm(), 1e-10);
  EXPECT_LT(r.multipliers.cwiseProduct(slack).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(LeastDistance, RandomProblemsMeetTheKktConditions) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 20; ++trial) {
    const int m = 5 + trial * 3, n = 2 + trial % 7;
    Eigen::MatrixXd E(m, n);
    Eigen::VectorXd f(m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) E(i, j) = g(rng);
      f[i] = g(rng) - 1.0;  // z = large multiples of a feasible direction exist for most
    }
    // A known feasible point: shift f below E z* for some z*.
    Eigen::VectorXd zs(n);
    for (int j = 0; j < n; ++j) zs[j] = g(rng);
    f = f.cwiseMin(E * zs);
    ASSERT_NO_FATAL_FAILURE(ExpectKkt(E, f, LeastDistance(E, f))) << "trial " << trial;
  }
}

// A warm start from the solution's own passive set ends after the one
// subproblem that confirms it; from any other set (all variables, a wrong
// guess) it reaches the same optimum, as the cold start does.
TEST(Nnls, WarmStartsReachTheColdOptimum) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 10; ++trial) {
    const int rows = 30, n = 12 + trial;
    Eigen::MatrixXd M(rows, n);
    Eigen::VectorXd e(rows);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < n; ++j) M(i, j) = g(rng);
      e[i] = g(rng);
    }
    const NnlsResult cold = Nnls(M, e);
    ASSERT_TRUE(cold.converged);
    std::vector<Eigen::Index> passive, everything, wrong;
    for (Eigen::Index j = 0; j < n; ++j) {
      (cold.u[j] > 0 ? passive : wrong).push_back(j);
      everything.push_back(j);
    }
    ASSERT_FALSE(passive.empty());
    ASSERT_FALSE(wrong.empty());
    // Unit-scale, well-conditioned problems: the optimum is unique and each
    // path reaches it to ~1e-14; 1e-11 leaves room for the different
    // sequences of updates, far below a wrong active set's O(0.1).
    const NnlsResult own = Nnls(M, e, -1, passive);
    EXPECT_EQ(own.iterations, 1) << "trial " << trial;
    EXPECT_LT((own.u - cold.u).norm(), 1e-11) << "trial " << trial;
    for (const auto& start : {everything, wrong}) {
      const NnlsResult w = Nnls(M, e, -1, start);
      ASSERT_TRUE(w.converged);
      EXPECT_LT((w.u - cold.u).norm(), 1e-11) << "trial " << trial;
      EXPECT_GE(w.u.minCoeff(), 0.0);
    }
  }
}

TEST(LeastDistance, RepeatedAndNearlyParallelConstraintsAreHandled) {
  // The plausible fit adds neighbouring grid points: nearly parallel rows.
  const int n = 4;
  Eigen::MatrixXd E(9, n);
  Eigen::VectorXd f(9);
  const Eigen::RowVectorXd a = (Eigen::RowVectorXd(n) << 1, 2, -1, 0.5).finished();
  for (int i = 0; i < 9; ++i) {
    E.row(i) = a;
    E(i, 3) += 1e-9 * i;  // near duplicates
    f[i] = 1.0;
  }
  E.row(8) << 0, 0, 1, 0;  // and one independent
  f[8] = 0.3;
  const LeastDistanceResult r = LeastDistance(E, f);
  ASSERT_NO_FATAL_FAILURE(ExpectKkt(E, f, r));
  // The solution of the two distinct constraints alone, by hand: z in
  // span(a, e3) with a z = 1, z_3 >= 0.3.
  Eigen::MatrixXd E2(2, n);
  E2 << a, Eigen::RowVectorXd::Unit(n, 2);
  const Eigen::VectorXd f2 = (Eigen::VectorXd(2) << 1.0, 0.3).finished();
  const LeastDistanceResult r2 = LeastDistance(E2, f2);
  ASSERT_NO_FATAL_FAILURE(ExpectKkt(E2, f2, r2));
  // Near duplicates move the solution by ~1e-9 (their spread).
  EXPECT_LT((r.z - r2.z).norm(), 1e-7);
}

TEST(LeastDistance, FeasibleOriginAndIncompatibleConstraints) {
  Eigen::MatrixXd E(2, 1);
  E << 1, -1;
  // f <= 0: z = 0 is feasible and the least.
  const LeastDistanceResult zero = LeastDistance(E, Eigen::VectorXd::Constant(2, -1.0));
  EXPECT_TRUE(zero.feasible);
  EXPECT_EQ(zero.z.norm(), 0.0);
  // z >= 1 and -z >= 0: no solution.
  const LeastDistanceResult none = LeastDistance(E, (Eigen::VectorXd(2) << 1.0, 0.0).finished());
  EXPECT_FALSE(none.feasible);
  // z >= 1 and -z >= -3: z = 1.
  const LeastDistanceResult one = LeastDistance(E, (Eigen::VectorXd(2) << 1.0, -3.0).finished());
  ASSERT_TRUE(one.feasible);
  EXPECT_NEAR(one.z[0], 1.0, 1e-14);
}

}  // namespace
}  // namespace hshfit::internal
