// The cross-validation problem of model selection: fold errors against a
// direct computation from the whole design, for weighted and unweighted
// data and both fitted quantities (the problems of one basis share their
// fold designs, CvProblem::ForTargets).
#include "internal/cv_problem.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "hsh/basis.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/cross_validation.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/regularisation.h"
#include "hshfit/sampling.h"

namespace hshfit::internal {
namespace {

Measurements CookTorrance(int n, bool with_sigma) {
  SamplingOptions so;
  so.count = n;
  so.seed = 7;
  Measurements m;
  m.x = Sample(Sampling::kUniform, so);
  m.value = MakeAnalyticBrdf("cook-torrance", {})->Evaluate(m.x);
  m.channels = {"value"};
  AddRelativeNoise(&m, 0.01, 8);
  if (with_sigma) m.sigma = 0.01 * m.value.cwiseAbs().cwiseMax(1e-3);
  return m;
}

// e_k of CvProblem's header, from scratch: the whole weighted design, the
// training rows' penalised normal equations solved by LDLT, the held-out
// predictions divided back to BRDF units.
std::vector<double> DirectFoldErrors(const Measurements& m, const hsh::Basis& basis, int n, Target target,
                                     const ScoreSetup& setup, double lambda) {
  const Eigen::Index S = m.size();
  const Eigen::MatrixXd A = BuildDesignMatrix(basis, m.x).leftCols(n);
  const Eigen::MatrixXd Y = TargetValues(m, target);
  Eigen::VectorXd w = TargetRowWeights(m, target, true);
  if (w.size() == 0) w = Eigen::VectorXd::Ones(S);
  const Eigen::VectorXd R = PenaltyWeights(basis.index(), Regulariser::kSmoothness).head(n);
  const Eigen::VectorXd cc = CosCos(m.x);
  std::vector<double> err(setup.n_folds, 0.0);
  for (int k = 0; k < setup.n_folds; ++k) {
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    Eigen::Index n_train = 0;
    for (Eigen::Index s = 0; s < S; ++s) {
      if (setup.fold[s] == k) continue;
      ++n_train;
      const Eigen::VectorXd a = w[s] * A.row(s).transpose();
      N += a * a.transpose();
      b += a * (w[s] * Y(s, 0));
    }
    N.diagonal() += (lambda * double(n_train)) * R;
    const Eigen::VectorXd c = N.ldlt().solve(b);
    for (Eigen::Index s : setup.rows[k]) {
      double f = A.row(s).dot(c);
      if (target == Target::kBrdfCosCos) f /= cc[s];
      const double d = (f - setup.f(s, 0)) * setup.inv_d(s, 0);
      err[k] += d * d;
    }
  }
  return err;
}

void ExpectFoldErrorsMatchTheDirectComputation(bool with_sigma) {
  const Measurements m = CookTorrance(1200, with_sigma);
  int n_folds = 0;
  const std::vector<int> fold = MakeFolds(m.x, FoldKind::kRandom, 4, false, 3, &n_folds);
  const ScoreSetup setup = MakeScoreSetup(m, fold, n_folds, 85 * hsh::kPi / 180);
  const auto basis = hsh::MakeBasis(hsh::Family::kIsotropicHsh, 6);  // 84 functions
  const std::vector<Target> targets = {Target::kBrdf, Target::kBrdfCosCos};
  const std::vector<CvProblem> problems = CvProblem::ForTargets(m, *basis, targets, setup, true);
  ASSERT_EQ(problems.size(), 2u);
  for (size_t t = 0; t < targets.size(); ++t) {
    EXPECT_EQ(problems[t].weighted(), with_sigma);
    for (int n : {basis->size_at_order(3), basis->size()}) {
      const double scale = problems[t].LambdaScale(n);
      const std::vector<double> lambdas = {0.0, 1e-6 * scale, 1e-3 * scale};
      const auto err = problems[t].PrefixFoldErrors(n, lambdas);
      ASSERT_EQ(err.size(), lambdas.size());
      for (size_t l = 0; l < lambdas.size(); ++l) {
        const std::vector<double> direct = DirectFoldErrors(m, *basis, n, targets[t], setup, lambdas[l]);
        for (int k = 0; k < n_folds; ++k) {
          // The two differ by rounding only: G's condition on uniform
          // samples is below (5e2)^2 (docs/STABILITY.md), so coefficients
          // agree to ~eps 2.5e5 ~ 6e-11 relative, and errors of fits that
          // leave 1-30 % residuals to well below 1e-9 relative; a wrong
          // weight or target unit changes them by O(1).
          EXPECT_NEAR(err[l][k], direct[k], 1e-9 * direct[k])
              << ToString(targets[t]) << " n " << n << " lambda " << lambdas[l] << " fold " << k;
        }
        // The one-lambda path of the pruning gives the same errors.
        const std::vector<double> one = problems[t].FoldErrors(FirstColumns(n), lambdas[l]);
        for (int k = 0; k < n_folds; ++k) EXPECT_NEAR(one[k], err[l][k], 1e-9 * direct[k]);
      }
    }
  }
  // A problem built alone is the same as the one built with the other target.
  const CvProblem alone(m, *basis, Target::kBrdfCosCos, setup, true);
  const int n = basis->size();
  const auto a = alone.PrefixFoldErrors(n, {0.0});
  const auto b = problems[1].PrefixFoldErrors(n, {0.0});
  for (int k = 0; k < n_folds; ++k) EXPECT_EQ(a[0][k], b[0][k]) << "fold " << k;
}

// The targets' sweeps on one factorisation per fold (the order scan's path)
// against each problem's own sweep: the same errors for problems that share
// their Grams (unweighted) and for those that do not (weighted: a path each).
void ExpectTheJointSweepMatchesTheSingleOnes(bool with_sigma) {
  const Measurements m = CookTorrance(1200, with_sigma);
  int n_folds = 0;
  const std::vector<int> fold = MakeFolds(m.x, FoldKind::kRandom, 4, false, 3, &n_folds);
  const ScoreSetup setup = MakeScoreSetup(m, fold, n_folds, 85 * hsh::kPi / 180);
  const auto basis = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 5);
  const std::vector<Target> targets = {Target::kBrdf, Target::kBrdfCosCos, Target::kBrdfCosCosSoft};
  const std::vector<CvProblem> problems = CvProblem::ForTargets(m, *basis, targets, setup, true);
  EXPECT_EQ(problems[0].SharesGramsWith(problems[2]), !with_sigma);
  for (int n : {basis->size_at_order(2), basis->size()}) {
    const double scale = problems[0].LambdaScale(n);
    const std::vector<double> lambdas = {0.0, 1e-6 * scale, 1e-2 * scale};
    const auto joint = CvProblem::PrefixFoldErrors({&problems[0], &problems[1], &problems[2]}, n, lambdas);
    ASSERT_EQ(joint.size(), targets.size());
    for (size_t t = 0; t < targets.size(); ++t) {
      const auto single = problems[t].PrefixFoldErrors(n, lambdas);
      for (size_t l = 0; l < lambdas.size(); ++l)
        for (int k = 0; k < n_folds; ++k) {
          // One factorisation, so the two differ only in the rounding of
          // the products with more right-hand sides (~1e-16 relative in the
          // coefficients, amplified at lambda = 0 by G's condition number,
          // below (5e2)^2 on uniform samples: ~1e-11); a wrong column
          // block (another target's or lambda's coefficients) changes
          // the errors by O(1).
          EXPECT_NEAR(joint[t][l][k], single[l][k], 1e-9 * single[l][k])
              << ToString(targets[t]) << " n " << n << " lambda " << lambdas[l] << " fold " << k;
        }
    }
  }
}

TEST(CvProblem, JointSweepOfUnweightedTargetsMatchesEachTargetsOwn) {
  EXPECT_NO_FATAL_FAILURE(ExpectTheJointSweepMatchesTheSingleOnes(false));
}

TEST(CvProblem, JointSweepOfWeightedTargetsMatchesEachTargetsOwn) {
  EXPECT_NO_FATAL_FAILURE(ExpectTheJointSweepMatchesTheSingleOnes(true));
}

TEST(CvProblem, FoldErrorsOfUnweightedDataMatchADirectComputation) {
  EXPECT_NO_FATAL_FAILURE(ExpectFoldErrorsMatchTheDirectComputation(false));
}

TEST(CvProblem, FoldErrorsOfWeightedDataMatchADirectComputation) {
  EXPECT_NO_FATAL_FAILURE(ExpectFoldErrorsMatchTheDirectComputation(true));
}

}  // namespace
}  // namespace hshfit::internal
