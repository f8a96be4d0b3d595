// The spectral regularisation path equals direct solves; GCV and CV from
// normal equations equal brute-force computations.
#include "hshfit/regularisation.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "fit_test_util.h"
#include "hshfit/cross_validation.h"
#include "hshfit/design_matrix.h"

namespace hshfit {
namespace {

struct Problem {
  std::unique_ptr<hsh::Basis> basis;
  hsh::DirectionPairs x;
  Eigen::MatrixXd A, Y;
};

Problem Make(int order, Eigen::Index n) {
  Problem s;
  s.basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, order);
  s.x = testing::UniformPairs(n, 21);
  s.A = s.basis->Evaluate(s.x);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0, 1);
  s.Y.resize(n, 2);
  for (Eigen::Index k = 0; k < s.Y.size(); ++k) s.Y.data()[k] = g(rng);
  return s;
}

TEST(Penalty, SmoothnessWeightsGrowWithOrder) {
  const auto b = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 3);
  const Eigen::VectorXd r = PenaltyWeights(b->index(), Regulariser::kSmoothness);
  EXPECT_EQ(r[0], 0.0);  // the constant is free
  for (int j = 0; j < b->size(); ++j) {
    const auto& i = b->index()[j];
    EXPECT_EQ(r[j], i.n * (i.n + 1.0) + i.p * (i.p + 1.0));
  }
  EXPECT_TRUE((PenaltyWeights(b->index(), Regulariser::kRidge).array() == 1.0).all());
}

TEST(RegularisationPath, MatchesDirectSolveRssAndDof) {
  const Problem s = Make(4, 800);
  const Eigen::MatrixXd G = s.A.transpose() * s.A, B = s.A.transpose() * s.Y;
  const Eigen::VectorXd yy = s.Y.colwise().squaredNorm().transpose();
  for (Regulariser reg : {Regulariser::kRidge, Regulariser::kSmoothness}) {
    const Eigen::VectorXd R = PenaltyWeights(s.basis->index(), reg);
    const RegularisationPath path(G, B, yy, R, s.A.rows());
    for (double lambda : {1e-6, 1e-2, 1.0, 30.0}) {
      Eigen::MatrixXd N = G;
      N.diagonal() += lambda * R;
      const Eigen::MatrixXd c = N.ldlt().solve(B);
      // Both are backward-stable solves of the same SPD system (condition
      // < 1e4 here): 1e-9 relative.
      EXPECT_LT((path.Solve(lambda) - c).norm() / c.norm(), 1e-9) << lambda;
      const Eigen::VectorXd rss = (s.Y - s.A * c).colwise().squaredNorm().transpose();
      EXPECT_LT((path.Rss(lambda) - rss).cwiseAbs().maxCoeff() / rss.maxCoeff(), 1e-9);
      const double dof = N.ldlt().solve(G).trace();
      EXPECT_NEAR(path.EffectiveDof(lambda), dof, 1e-8 * s.A.cols());
    }
  }
}

TEST(CrossValidation, NormalEquationFoldsEqualBruteForce) {
  const Problem s = Make(3, 600);
  int n_folds = 0;
  const auto fold = MakeFolds(s.x, FoldKind::kRandom, 4, true, 9, &n_folds);
  ASSERT_EQ(n_folds, 4);
  const Eigen::VectorXd R = PenaltyWeights(s.basis->index(), Regulariser::kRidge);
  const std::vector<double> lambdas = {1e-3, 1.0};
  const CvCurve cv = CrossValidate(*s.basis, s.x, s.Y, Eigen::VectorXd(), fold, n_folds, R, lambdas);
  for (size_t l = 0; l < lambdas.size(); ++l) {
    double mean = 0;
    for (int f = 0; f < n_folds; ++f) {
      std::vector<Eigen::Index> tr, te;
      for (Eigen::Index k = 0; k < s.x.size(); ++k) (fold[k] == f ? te : tr).push_back(k);
      Eigen::MatrixXd At(tr.size(), s.A.cols()), Yt(tr.size(), 2), Ae(te.size(), s.A.cols()), Ye(te.size(), 2);
      for (size_t k = 0; k < tr.size(); ++k) { At.row(k) = s.A.row(tr[k]); Yt.row(k) = s.Y.row(tr[k]); }
      for (size_t k = 0; k < te.size(); ++k) { Ae.row(k) = s.A.row(te[k]); Ye.row(k) = s.Y.row(te[k]); }
      Eigen::MatrixXd N = At.transpose() * At;
      N.diagonal() += lambdas[l] * R;
      const Eigen::MatrixXd c = N.ldlt().solve(At.transpose() * Yt);
      mean += (Ye - Ae * c).squaredNorm() / te.size() / n_folds;
    }
    EXPECT_NEAR(cv.mse[l], mean, 1e-9 * mean);  // same algebra, different order of sums
  }
}

TEST(CrossValidation, IncidenceFoldsLeaveOneIncidenceOut) {
  hsh::DirectionPairs x(60);
  for (int s = 0; s < 60; ++s) x.set(s, {0.2 * (s % 3), 0.1 * s}, {0.01 * s, 0.3 * s});
  int n_folds = 0;
  const auto fold = MakeFolds(x, FoldKind::kIncidence, 5, true, 1, &n_folds);
  EXPECT_EQ(n_folds, 3);  // three incidences <= 5 folds: one fold each
  for (int s = 0; s < 60; ++s) EXPECT_EQ(fold[s], fold[s % 3]);
}

TEST(DesignMatrix, StreamingNormalEquationsEqualDense) {
  const Problem s = Make(5, 3000);
  const Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(3000, 0.5, 2.0);
  const NormalEquations ne = AccumulateNormalEquations(*s.basis, s.x, s.Y, w);
  const Eigen::MatrixXd Aw = BuildDesignMatrix(*s.basis, s.x, w);
  const Eigen::MatrixXd G = Aw.transpose() * Aw;
  // Sums of 3000 products in different orders: 1e-12 relative.
  EXPECT_LT((ne.G - G).cwiseAbs().maxCoeff() / G.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((ne.B - Aw.transpose() * (w.asDiagonal() * s.Y)).norm() / ne.B.norm(), 1e-12);
  EXPECT_LT((Aw - w.asDiagonal() * s.A).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace hshfit
