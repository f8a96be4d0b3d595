// Every solver recovers known coefficients; solvers agree; Cholesky refuses
// a singular or nearly singular normal matrix and LDL^T falls back to the
// minimum-norm solution, saying so; a robust loss resists gross outliers.
#include "hshfit/solver.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>

#include "fit_test_util.h"
#include "hsh/error.h"

namespace hshfit {
namespace {

struct Problem {
  Eigen::MatrixXd A, Y, c;
};

// A well-conditioned problem: isotropic HSH order 3 (20 functions) at 2000
// uniform samples (condition ~ 5), two channels of random coefficients.
Problem WellConditioned() {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  const auto x = testing::UniformPairs(2000, 7);
  Problem p;
  p.A = basis->Evaluate(x);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  p.c.resize(basis->size(), 2);
  for (Eigen::Index k = 0; k < p.c.size(); ++k) p.c.data()[k] = n(rng);
  p.Y = p.A * p.c;
  return p;
}

class EverySolver : public ::testing::TestWithParam<Solver> {};

TEST_P(EverySolver, RecoversKnownCoefficients) {
  const Problem p = WellConditioned();
  SolverOptions o;
  o.solver = GetParam();
  const Solution s = SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o);
  // Exact data, condition ~ 5: backward-stable solvers reach ~1e-14; the
  // normal equations square the condition (~1e-13); iterative solvers stop at
  // their 1e-14 relative tolerance. 1e-10 is the bar.
  EXPECT_LT((s.coefficients - p.c).cwiseAbs().maxCoeff(), 1e-10) << ToString(GetParam());
  if (IsRankRevealing(GetParam())) {
    EXPECT_EQ(s.rank, p.A.cols());
  }
}

TEST_P(EverySolver, AgreesWithQrUnderRidgePenalty) {
  Problem p = WellConditioned();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  for (Eigen::Index k = 0; k < p.Y.size(); ++k) p.Y.data()[k] += 0.1 * n(rng);
  const Eigen::VectorXd pen = Eigen::VectorXd::LinSpaced(p.A.cols(), 0.0, 50.0);
  SolverOptions qr;
  const Eigen::MatrixXd ref = SolveLeastSquares(p.A, p.Y, pen, qr).coefficients;
  SolverOptions o;
  o.solver = GetParam();
  const Eigen::MatrixXd c = SolveLeastSquares(p.A, p.Y, pen, o).coefficients;
  // Same regularised problem, condition < 10: agreement to 1e-9 relative.
  EXPECT_LT((c - ref).norm() / ref.norm(), 1e-9) << ToString(GetParam());
}

INSTANTIATE_TEST_SUITE_P(All, EverySolver, ::testing::ValuesIn(AllSolvers()),
                         [](const auto& info) {
                           std::string n = ToString(info.param);
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(Solver, NamesRoundTrip) {
  for (Solver s : AllSolvers()) EXPECT_EQ(SolverFromString(ToString(s)), s);
  EXPECT_THROW(SolverFromString("gauss"), hsh::Error);
}

TEST(Solver, CholeskyRefusesSingularNormalMatrix) {
  Problem p = WellConditioned();
  p.A.col(3) = p.A.col(2);  // exactly rank deficient
  p.Y = p.A * p.c;
  SolverOptions o;
  o.solver = Solver::kLlt;
  EXPECT_THROW(SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o), hsh::Error);
  o.solver = Solver::kCod;
  const Solution s = SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o);
  EXPECT_EQ(s.rank, p.A.cols() - 1);
  // Residual still minimal: the data lie in the span.
  EXPECT_LT((p.A * s.coefficients - p.Y).norm() / p.Y.norm(), 1e-10);
}

TEST(Solver, LdltFallsBackToMinimumNormOnSingularNormalMatrixAndSaysSo) {
  Problem p = WellConditioned();
  p.A.col(3) = p.A.col(2);  // exactly rank deficient
  p.Y = p.A * p.c;
  SolverOptions o;
  o.solver = Solver::kLdlt;
  const Solution s = SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o);
  EXPECT_EQ(s.rank, p.A.cols() - 1);
  EXPECT_NE(s.warning.find("rank deficient"), std::string::npos) << s.warning;
  EXPECT_NE(s.warning.find("minimum-norm"), std::string::npos) << s.warning;
  // The minimum-norm solution, as cod's: the problem has condition ~ 5 on
  // the range of A, so both agree to ~1e-14 (1e-9 leaves room for kernels).
  o.solver = Solver::kCod;
  const Solution c = SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o);
  EXPECT_LT((s.coefficients - c.coefficients).norm() / c.coefficients.norm(), 1e-9);
}

TEST(Solver, CholeskyRefusesNearlySingularNormalMatrix) {
  // Column 3 = column 2 + 3e-8 rms(column 2) x noise: cond(A) ~ 3e7, cond(A^T A)
  // ~ 1e15, the Cholesky pivot of column 3 ~ 1e-15 of the largest diagonal,
  // an order below the rank threshold 1e-14 (normal_matrix.h).
  Problem p = WellConditioned();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  const double rms = p.A.col(2).norm() / std::sqrt(double(p.A.rows()));
  for (Eigen::Index s = 0; s < p.A.rows(); ++s) p.A(s, 3) = p.A(s, 2) + 3e-8 * rms * n(rng);
  p.Y = p.A * p.c;
  SolverOptions o;
  o.solver = Solver::kLlt;
  try {
    SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o);
    ADD_FAILURE() << "llt accepted a normal matrix of condition ~1e15";
  } catch (const hsh::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rank deficient"), std::string::npos) << what;
    EXPECT_NE(what.find("lambda"), std::string::npos) << what;  // names the remedy (an API setting)
    EXPECT_EQ(what.find("--"), std::string::npos) << what;      // not a CLI flag
  }
  o.solver = Solver::kLdlt;
  EXPECT_FALSE(SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o).warning.empty());
}

TEST(Solver, WellConditionedNormalMatrixIsNotRefused) {
  const Problem p = WellConditioned();
  SolverOptions o;
  o.solver = Solver::kQr;
  const Eigen::MatrixXd ref = SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o).coefficients;
  for (Solver s : {Solver::kLlt, Solver::kLdlt}) {
    o.solver = s;
    const Solution sol = SolveLeastSquares(p.A, p.Y, Eigen::VectorXd(), o);
    EXPECT_EQ(sol.rank, p.A.cols()) << ToString(s);
    EXPECT_TRUE(sol.warning.empty()) << sol.warning;
    // condition ~ 5: the normal equations lose ~ cond^2 eps ~ 1e-14.
    EXPECT_LT((sol.coefficients - ref).norm() / ref.norm(), 1e-12) << ToString(s);
  }
}

TEST(Solver, HuberRecoversCleanFitUnderGrossOutliers) {
  const Problem p = WellConditioned();
  Eigen::MatrixXd Y = p.Y.col(0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  const double scale = Y.cwiseAbs().mean();
  for (Eigen::Index s = 0; s < Y.rows(); ++s) {
    Y(s, 0) += 0.01 * scale * n(rng);                    // 1 % noise
    if (u(rng) < 0.05) Y(s, 0) += 20 * scale;            // 5 % gross outliers
  }
  SolverOptions plain;
  plain.solver = Solver::kCeresDenseQr;
  const Eigen::VectorXd c_ls = SolveLeastSquares(p.A, Y, Eigen::VectorXd(), plain).coefficients;
  SolverOptions huber = plain;
  huber.loss = Loss::kHuber;
  const Eigen::VectorXd c_h = SolveLeastSquares(p.A, Y, Eigen::VectorXd(), huber).coefficients;
  const Eigen::VectorXd truth = p.c.col(0);
  const double e_ls = (c_ls - truth).norm() / truth.norm(), e_h = (c_h - truth).norm() / truth.norm();
  // Plain LS absorbs the outliers' mean (~1 x scale): error O(1). Huber's
  // error is set by the 1 % noise: ~0.01 * sqrt(P / S) * condition ~ 1e-3.
  EXPECT_GT(e_ls, 0.1);
  EXPECT_LT(e_h, 0.01);
  EXPECT_LT(e_h, 0.05 * e_ls);
}

TEST(Solver, NormalEquationsPathEqualsDensePath) {
  const Problem p = WellConditioned();
  const Eigen::MatrixXd G = p.A.transpose() * p.A, B = p.A.transpose() * p.Y;
  const Eigen::VectorXd pen = Eigen::VectorXd::Constant(p.A.cols(), 3.0);
  const Eigen::MatrixXd a = SolveNormalEquations(G, B, pen, Solver::kLdlt).coefficients;
  SolverOptions o;
  o.solver = Solver::kSvd;
  const Eigen::MatrixXd b = SolveLeastSquares(p.A, p.Y, pen, o).coefficients;
  EXPECT_LT((a - b).norm() / b.norm(), 1e-12);  // same problem, condition < 10
}

}  // namespace
}  // namespace hshfit
