// Tests of fitter/src/reciprocity/nonreciprocal_energy.cpp: the Schur-
// complement form of the non-reciprocal energy equals independent
// computations (the two least-squares fits by Householder QR of the held
// designs, and the eigen pseudo-inverse of the whole joint normal matrix the
// fit used before), and the rule that bounds the complement's order.
#include "internal/nonreciprocal_energy.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <random>

#include "fitter/fit_test_util.h"
#include "hsh/basis.h"
#include "hshfit/fit.h"
#include "hshfit/regularisation.h"

namespace hshfit {
namespace {

// Data from a reciprocal basis of `order` plus `eps` times a complement
// function pattern plus noise: the energy is then well above rounding.
struct JointProblem {
  Eigen::MatrixXd A, Ac, Y;
};

JointProblem MakeProblem(int order, int complement_order, Eigen::Index S, double eps, std::uint64_t seed) {
  const auto B = hsh::MakeBasis(hsh::Family::kIsotropicHsh, order);
  const auto C = hsh::MakeBasis(hsh::Family::kIsotropicHsh, complement_order, hsh::Part::kComplement);
  const hsh::DirectionPairs x = testing::UniformPairs(S, seed);
  JointProblem p{B->Evaluate(x), C->Evaluate(x), {}};
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::VectorXd c(B->size()), d(C->size());
  for (auto& v : c) v = n(rng);
  for (auto& v : d) v = eps * n(rng);
  p.Y.resize(S, 2);
  p.Y.col(0) = p.A * c + p.Ac * d;
  for (Eigen::Index s = 0; s < S; ++s) p.Y(s, 0) += 0.05 * n(rng);
  p.Y.col(1) = 0.5 * p.Y.col(0) + p.Ac * d;  // a second channel, differently non-reciprocal
  return p;
}

NormalEquations JointSums(const JointProblem& p) {
  Eigen::MatrixXd J(p.A.rows(), p.A.cols() + p.Ac.cols());
  J << p.A, p.Ac;
  NormalEquations ne;
  ne.G = J.transpose() * J;
  ne.B = J.transpose() * p.Y;
  ne.yy = p.Y.colwise().squaredNorm().transpose();
  ne.n_samples = p.A.rows();
  return ne;
}

// Residual sum of squares (all channels) of the least-squares fit of Y by
// the columns of M, by column-pivoted Householder QR of the held M.
double QrRss(const Eigen::MatrixXd& M, const Eigen::MatrixXd& Y) {
  const Eigen::MatrixXd c = M.colPivHouseholderQr().solve(Y);
  return (Y - M * c).squaredNorm();
}

// The fit's former computation: eigen pseudo-inverse of the whole penalised
// joint normal matrix, eigenvalues below 1e-12 of the largest dropped.
double JointEigenEnergy(const NormalEquations& joint, const Eigen::VectorXd& penalty_all, double rss) {
  Eigen::MatrixXd Nf = joint.G;
  Nf.diagonal() += penalty_all;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Nf);
  const Eigen::VectorXd& ev = eig.eigenvalues();
  const Eigen::MatrixXd z = eig.eigenvectors().transpose() * joint.B;
  double explained = 0;
  for (Eigen::Index k = 0; k < ev.size(); ++k)
    if (ev[k] > 1e-12 * ev.maxCoeff()) explained += z.row(k).squaredNorm() / ev[k];
  return std::max(0.0, rss - std::max(0.0, joint.yy.sum() - explained)) / joint.yy.sum();
}

double JointCondition(const NormalEquations& joint) {
  const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(joint.G).eigenvalues();
  return std::sqrt(ev.maxCoeff() / ev.minCoeff());
}

TEST(NonreciprocalEnergy, EqualsTheTwoQrFitsItCompares) {
  const JointProblem p = MakeProblem(6, 6, 3000, 0.05, 11);
  const NormalEquations joint = JointSums(p);
  const int P = static_cast<int>(p.A.cols()), Pc = static_cast<int>(p.Ac.cols());
  Eigen::MatrixXd J(p.A.rows(), P + Pc);
  J << p.A, p.Ac;
  const double rss = QrRss(p.A, p.Y), rss_full = QrRss(J, p.Y);
  const double want = (rss - rss_full) / p.Y.squaredNorm();
  const double got = internal::NonreciprocalEnergyFraction(joint, P, Eigen::VectorXd::Zero(P),
                                                           Eigen::VectorXd::Zero(Pc), rss);
  // The normal-equation route is accurate to ~eps cond^2 of ||y||^2; with
  // the joint condition checked below 1e3 that is < 1e-10, so 1e-9 of the
  // energy (which is ~1e-3 here) is a bound rounding cannot reach and any
  // error in the elimination (a wrong block, a missing term) far exceeds.
  const double cond = JointCondition(joint);
  ASSERT_LT(cond, 1e3);
  ASSERT_GT(want, 1e-4);
  EXPECT_NEAR(got, want, 1e-9 * want) << "condition " << cond;
}

TEST(NonreciprocalEnergy, EqualsTheJointEigenFormWithPenalties) {
  const JointProblem p = MakeProblem(6, 4, 2000, 0.02, 12);
  const NormalEquations joint = JointSums(p);
  const int P = static_cast<int>(p.A.cols()), Pc = static_cast<int>(p.Ac.cols());
  const auto B = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 6);
  const auto C = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 4, hsh::Part::kComplement);
  const double scale = 1e-8 * double(p.A.rows());  // a light penalty: the energy stays well above 0
  const Eigen::VectorXd pen = scale * PenaltyWeights(B->index(), Regulariser::kSmoothness);
  const Eigen::VectorXd pen_c = scale * PenaltyWeights(C->index(), Regulariser::kSmoothness);
  // The rss of the penalised reciprocal fit, as the fit passes it.
  Eigen::MatrixXd N = joint.G.topLeftCorner(P, P);
  N.diagonal() += pen;
  const Eigen::MatrixXd c = N.llt().solve(joint.B.topRows(P));
  const double rss = (p.Y - p.A * c).squaredNorm();
  Eigen::VectorXd pen_all(P + Pc);
  pen_all << pen, pen_c;
  const double want = JointEigenEnergy(joint, pen_all, rss);
  const double got = internal::NonreciprocalEnergyFraction(joint, P, pen, pen_c, rss);
  // Both are the same exact quantity; with nothing truncated (condition
  // < 1e3) they differ by rounding, ~eps cond^2 ||y||^2 < 1e-10.
  ASSERT_LT(JointCondition(joint), 1e3);
  ASSERT_GT(want, 1e-5);
  // The penalties matter at this size (else the test would not see them
  // dropped or misplaced): the unpenalised N_f gives another energy.
  ASSERT_GT(std::abs(JointEigenEnergy(joint, Eigen::VectorXd::Zero(P + Pc), rss) - want), 1e-6 * want);
  EXPECT_NEAR(got, want, 1e-9 * want) << want;
}

TEST(NonreciprocalEnergy, AJointInterpolantLeavesTheWholeResidual) {
  // S between P and P + Pc: the joint fit interpolates (rss_full = 0), so
  // the energy is the reciprocal fit's whole residual; the Schur complement
  // M is singular (rank S - P) and its null directions must be dropped.
  const JointProblem p = MakeProblem(4, 4, 50, 0.1, 13);  // P = 35, Pc = 20
  const int P = static_cast<int>(p.A.cols()), Pc = static_cast<int>(p.Ac.cols());
  ASSERT_GT(p.A.rows(), P);
  ASSERT_LT(p.A.rows(), P + Pc);
  const NormalEquations joint = JointSums(p);
  const double rss = QrRss(p.A, p.Y);
  const double got = internal::NonreciprocalEnergyFraction(joint, P, Eigen::VectorXd::Zero(P),
                                                           Eigen::VectorXd::Zero(Pc), rss);
  // The kept eigenvalues of M are well above the 1e-12 drop threshold and
  // the dropped ones are rounding (~eps scale): 1e-6 relative leaves room
  // for the eps cond^2 of the kept part (cond of the 50-row design ~1e2-1e3).
  EXPECT_NEAR(got, rss / p.Y.squaredNorm(), 1e-6 * rss / p.Y.squaredNorm());
}

TEST(NonreciprocalEnergy, ComplementOrderIsTheFullOneWhenSmallElseBounded) {
  using hsh::Family;
  // isotropic-hsh order 6: 84 + 56 = 140 <= 256 columns, the full complement.
  EXPECT_EQ(internal::ComplementCheckOrder(Family::kIsotropicHsh, 6, 84), 6);
  // order 8: 165 + 120 > 256; Pc(4) = 20 <= 165 / 8 < Pc(5) = 35.
  EXPECT_EQ(internal::ComplementCheckOrder(Family::kIsotropicHsh, 8, 165), 4);
  // order 12 (the case): Pc(6) = 56 <= 455 / 8 < Pc(7) = 84.
  EXPECT_EQ(internal::ComplementCheckOrder(Family::kIsotropicHsh, 12, 455), 6);
  // A pruned basis of the same order counts its own P.
  EXPECT_EQ(internal::ComplementCheckOrder(Family::kIsotropicHsh, 12, 200), 4);
  // helmholtz-hsh order 6: 1225 + 1176 used to exceed 2000 (no check);
  // now Pc(3) = 120 <= 1225 / 8 < Pc(4) = 300.
  EXPECT_EQ(internal::ComplementCheckOrder(Family::kHelmholtzHsh, 6, 1225), 3);
  // Order 0 has no complement.
  EXPECT_EQ(internal::ComplementCheckOrder(Family::kIsotropicHsh, 0, 1), -1);
}

TEST(NonreciprocalEnergy, BoundedComplementFunctionsAreAmongTheFullOnes) {
  // The bounded energy is a lower bound of the full-order one because the
  // lower-order complement's functions are the full complement's (same
  // indices, functions independent of the order).
  const auto lo = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 6, hsh::Part::kComplement);
  const auto hi = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 12, hsh::Part::kComplement);
  const hsh::DirectionPairs x = testing::UniformPairs(200, 14);
  const Eigen::MatrixXd a = lo->Evaluate(x), b = hi->Evaluate(x);
  for (int j = 0; j < lo->size(); ++j) {
    const auto it = std::find(hi->index().begin(), hi->index().end(), lo->index()[j]);
    ASSERT_NE(it, hi->index().end()) << "function " << j;
    // Same function values: exact, both evaluate the same recurrences.
    EXPECT_LT((a.col(j) - b.col(it - hi->index().begin())).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(NonreciprocalEnergy, FitReportsTheBoundedComplementsEnergy) {
  // isotropic-hsh order 8: the fit's check uses the order-4 complement
  // (rule above); its energy equals the two QR fits with that complement.
  const JointProblem p = MakeProblem(8, 4, 3000, 0.05, 15);
  const auto B = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 8);
  Measurements data;
  data.x = testing::UniformPairs(3000, 15);
  data.value = p.Y;
  data.channels = {"a", "b"};
  FitOptions o;
  o.family = hsh::Family::kIsotropicHsh;
  o.order = 8;
  o.solver.solver = Solver::kLlt;
  o.physical_checks = false;
  const FitReport r = Fit(data, o);
  EXPECT_EQ(r.model.numbers.at("nonreciprocal_complement_order"), 4);
  Eigen::MatrixXd J(p.A.rows(), p.A.cols() + p.Ac.cols());
  J << p.A, p.Ac;
  const double want = (QrRss(p.A, p.Y) - QrRss(J, p.Y)) / p.Y.squaredNorm();
  ASSERT_GT(want, 1e-4);
  // As in the first test: the normal-equation route is within ~eps cond^2
  // (cond < 1e3 for 3000 uniform samples of this basis) of the QR fits.
  EXPECT_NEAR(r.nonreciprocal_energy_fraction, want, 1e-9 * want);
}

}  // namespace
}  // namespace hshfit
