// Cross-validation of log-linked candidates (fitter/src/select/log_link_cv.cpp):
// data that are exactly exp(B c) are fitted exactly in every fold and on all
// samples, and with relative noise the score is the noise level, as the
// identity candidates' score is for data their basis represents.
#include "internal/log_link_cv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fit_test_util.h"
#include "hsh/basis.h"
#include "hshfit/cross_validation.h"
#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"

namespace hshfit {
namespace {

constexpr hsh::Family kHalfDiff = hsh::Family::kHalfDiffHsh;
constexpr double kWarp = 0.5;

// A positive lobe-like log-model: level -1, smaller decaying terms.
Eigen::VectorXd TrueCoefficients(const hsh::Basis& b) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd c(b.size());
  for (int j = 0; j < b.size(); ++j) c[j] = j == 0 ? -1.0 : 0.3 * u(rng) / (1 + b.index()[j].order());
  return c;
}

// y = exp(B c) at n uniform pairs (f = y, or y / cos theta_i cos theta_o
// for brdf-coscos), f times (1 + noise N(0, 1)).
Measurements LogModelData(const hsh::Basis& b, const Eigen::VectorXd& c, Eigen::Index n, double noise, Target t) {
  Measurements m;
  m.x = testing::UniformPairs(n, 3);
  m.value = (b.Evaluate(m.x) * c).array().exp().matrix();
  if (t == Target::kBrdfCosCos) m.value.col(0).array() /= CosCos(m.x).array();
  std::mt19937_64 rng(103);
  std::normal_distribution<double> g(0.0, 1.0);
  for (Eigen::Index s = 0; s < n; ++s) m.value(s, 0) *= 1 + noise * g(rng);
  m.channels = {"value"};
  return m;
}

struct Problem {
  std::unique_ptr<hsh::Basis> basis;
  Eigen::VectorXd c;
  Measurements data;
  internal::ScoreSetup setup;
};

Problem MakeProblem(double noise, Target t) {
  Problem p;
  p.basis = hsh::MakeBasis(kHalfDiff, 3, hsh::Part::kReciprocal, kWarp);
  p.c = TrueCoefficients(*p.basis);
  p.data = LogModelData(*p.basis, p.c, 2000, noise, t);
  int k = 0;
  const std::vector<int> fold = MakeFolds(p.data.x, FoldKind::kRandom, 5, false, 1, &k);
  p.setup = internal::MakeScoreSetup(p.data, fold, k, 85 * hsh::kPi / 180);
  return p;
}

TEST(LogLinkCv, ExactLogModelIsFittedExactlyInEveryFold) {
  for (Target t : {Target::kBrdf, Target::kBrdfCosCos}) {
    SCOPED_TRACE(ToString(t));
    const Problem p = MakeProblem(0.0, t);
    const internal::LogLinkCv cv(p.data, *p.basis, t, p.setup, false);
    const Eigen::MatrixXd c = cv.FitAll(p.basis->size(), 0.0);
    // LM stops at a relative cost change of 1e-10 from a start that is exact
    // already (log y = B c): coefficients to ~1e-8 of their O(1) size.
    EXPECT_LT((c.col(0) - p.c).cwiseAbs().maxCoeff(), 1e-8);
    const std::vector<double> e = cv.PrefixFoldErrors(p.basis->size(), 0.0);
    ASSERT_EQ(static_cast<int>(e.size()), p.setup.n_folds);
    // Held-out relative errors at that accuracy: squared sums ~1e-16 per
    // sample, ~400 samples per fold.
    for (double ek : e) EXPECT_LT(ek, 1e-12);
    // The constant alone cannot represent the lobe terms (~0.1 of the level,
    // more through the cos cos factor): > 1 % rel_rms held out.
    const internal::CvScore s1 = internal::ScoreOf(p.setup, 1, cv.PrefixFoldErrors(1, 0.0));
    EXPECT_GT(s1.score, 0.01);
  }
}

TEST(LogLinkCv, NoisyLogModelScoresTheNoiseLevel) {
  for (Target t : {Target::kBrdf, Target::kBrdfCosCos}) {
    SCOPED_TRACE(ToString(t));
    const Problem p = MakeProblem(0.01, t);
    const internal::LogLinkCv cv(p.data, *p.basis, t, p.setup, false);
    const internal::CvScore s = internal::ScoreOf(p.setup, 1, cv.PrefixFoldErrors(p.basis->size(), 0.0));
    // The held-out error of the true model is the 1 % noise; the fit adds
    // ~sqrt(P / S) = 0.11 of it in quadrature (< 1 % more): 1e-3 covers that
    // and the sampling error of a 2000-sample rms (~1.6 %) several times.
    EXPECT_NEAR(s.score, 0.01, 1e-3);
    EXPECT_GT(s.se, 0.0);
  }
}

}  // namespace
}  // namespace hshfit
