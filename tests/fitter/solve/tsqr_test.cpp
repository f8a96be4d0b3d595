// TSQR (tsqr.h): equals Householder QR on a well-conditioned problem; keeps
// QR's accuracy where the normal equations (LLT) lose it; streamed from the
// basis it equals TSQR of the held design; the recovered normal equations
// and the streamed Gram agree with A^T A; Fit() with tsqr equals Fit() with qr.
#include "hshfit/tsqr.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "fit_test_util.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit.h"

namespace hshfit {
namespace {

// Relative error of the coefficients, max over channels.
double RelErr(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
  return (got - want).norm() / want.norm();
}

Eigen::MatrixXd RandomMatrix(Eigen::Index r, Eigen::Index c, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = n(rng);
  return m;
}

// Tolerance for two backward-stable QR solves on a condition-~10 problem.
constexpr double kQrAgreement = 1e-12;

TEST(Tsqr, EqualsHouseholderQrOnAWellConditionedProblem) {
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 4);  // 35 functions
  const auto x = testing::UniformPairs(5000, 11);
  const Eigen::MatrixXd A = basis->Evaluate(x);
  const Eigen::MatrixXd Y = A * RandomMatrix(basis->size(), 2, 5) + 1e-3 * RandomMatrix(x.size(), 2, 6);
  const Eigen::MatrixXd qr = Eigen::HouseholderQR<Eigen::MatrixXd>(A).solve(Y);
  const Solution held = TsqrSolve(TsqrFactorise(A, Y), A.cols(), Eigen::VectorXd());
  EXPECT_LT(RelErr(held.coefficients, qr), kQrAgreement);
  // Streamed from the basis (several row blocks and both worker threads).
  const TsqrFactor f = TsqrFactorise({basis.get()}, x, Y);
  EXPECT_EQ(f.n_rows, x.size());
  EXPECT_LT(RelErr(TsqrSolve(f, basis->size(), Eigen::VectorXd()).coefficients, qr), kQrAgreement);
  // Normal equations recovered from R.
  Eigen::MatrixXd G, B;
  Eigen::VectorXd yy;
  TsqrNormalEquations(f, basis->size(), &G, &B, &yy);
  const Eigen::MatrixXd AtA = A.transpose() * A;
  EXPECT_LT((G - AtA).norm() / AtA.norm(), 1e-13);
  EXPECT_LT((B - A.transpose() * Y).norm() / (A.transpose() * Y).norm(), 1e-13);
  EXPECT_LT((yy - Y.colwise().squaredNorm().transpose()).norm() / yy.norm(), 1e-13);
  // The streamed Gram (BLAS dsyrk over row blocks) and the held one agree.
  EXPECT_LT((Gram(A) - AtA).norm() / AtA.norm(), 1e-14);
  const NormalEquations ne = AccumulateNormalEquations(*basis, x, Y);
  EXPECT_LT((ne.G - AtA).norm() / AtA.norm(), 1e-14);
}

TEST(Tsqr, PenaltyRowsMatchTheAugmentedQr) {
  const Eigen::MatrixXd A = RandomMatrix(3000, 40, 1), Y = RandomMatrix(3000, 1, 2);
  Eigen::VectorXd pen = Eigen::VectorXd::LinSpaced(40, 0.0, 50.0);
  Eigen::MatrixXd Aa(3000 + 40, 40), Ya = Eigen::MatrixXd::Zero(3040, 1);
  Aa << A, Eigen::MatrixXd(pen.cwiseSqrt().asDiagonal());
  Ya.topRows(3000) = Y;
  const Eigen::MatrixXd want = Eigen::HouseholderQR<Eigen::MatrixXd>(Aa).solve(Ya);
  EXPECT_LT(RelErr(TsqrSolve(TsqrFactorise(A, Y), 40, pen).coefficients, want), kQrAgreement);
}

// An ill-conditioned design (condition ~1e7 by column scaling of a random
// orthogonal factor): LLT squares the condition (~1e14) and loses about
// cond^2 eps ~ 1e-2 relative; QR and TSQR lose about cond eps ~ 1e-9.
TEST(Tsqr, KeepsAccuracyWhereNormalEquationsLoseIt) {
  const Eigen::Index S = 4000, P = 30;
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(RandomMatrix(S, P, 9)).householderQ() *
                            Eigen::MatrixXd::Identity(S, P);
  const Eigen::MatrixXd V = Eigen::HouseholderQR<Eigen::MatrixXd>(RandomMatrix(P, P, 10)).householderQ();
  const Eigen::VectorXd sv = Eigen::VectorXd::LinSpaced(P, 0.0, -7.0).unaryExpr([](double e) { return std::pow(10.0, e); });
  const Eigen::MatrixXd A = Q * sv.asDiagonal() * V.transpose();
  const Eigen::MatrixXd c = RandomMatrix(P, 1, 11);
  const Eigen::MatrixXd Y = A * c;  // consistent: the exact solution is c
  const Eigen::MatrixXd tsqr = TsqrSolve(TsqrFactorise(A, Y), P, Eigen::VectorXd()).coefficients;
  const Eigen::MatrixXd AtA = A.transpose() * A;
  const Eigen::MatrixXd llt = Eigen::LLT<Eigen::MatrixXd>(AtA).solve(A.transpose() * Y);
  const double e_tsqr = RelErr(tsqr, c), e_llt = RelErr(llt, c);
  EXPECT_LT(e_tsqr, 1e-7) << "llt " << e_llt;
  EXPECT_GT(e_llt, 1e3 * e_tsqr) << "tsqr " << e_tsqr;
}

TEST(Tsqr, FitWithTsqrEqualsFitWithQr) {
  Measurements data;
  data.x = testing::UniformPairs(3000, 4);
  data.channels = {"a", "b"};
  data.value.resize(3000, 2);
  for (Eigen::Index s = 0; s < 3000; ++s) {
    data.value(s, 0) = 0.2 + 0.1 * std::cos(data.x.theta_i[s]) * std::cos(data.x.theta_o[s]);
    data.value(s, 1) = 0.5 + 0.05 * std::sin(data.x.theta_o[s] + data.x.theta_i[s]);
  }
  FitOptions o;
  o.family = hsh::Family::kIsotropicHsh;
  o.order = 4;
  o.physical_checks = false;
  o.solver.solver = Solver::kQr;
  const FitReport qr = Fit(data, o);
  o.solver.solver = Solver::kTsqr;
  const FitReport ts = Fit(data, o);
  EXPECT_LT(RelErr(ts.model.coefficients, qr.model.coefficients), kQrAgreement);
  EXPECT_EQ(ts.model.solver, "tsqr");
  EXPECT_NEAR(ts.dof, qr.dof, 1e-9);
  EXPECT_NEAR(ts.nonreciprocal_energy_fraction, qr.nonreciprocal_energy_fraction, 1e-10);
  EXPECT_LT((ts.model.covariance - qr.model.covariance).norm() / qr.model.covariance.norm(), 1e-10);
  // The llt (streamed) path reports the same statistics.
  o.solver.solver = Solver::kLlt;
  const FitReport ll = Fit(data, o);
  EXPECT_NEAR(ll.dof, qr.dof, 1e-9);
  EXPECT_NEAR(ll.residual_energy_fraction, qr.residual_energy_fraction, 1e-12);
}

}  // namespace
}  // namespace hshfit
