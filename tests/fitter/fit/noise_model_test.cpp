// FitChannelNoise (fitter/src/fit/noise_model.cpp): the noise model of one
// channel, var = a + b f_hat^2, from squared residuals (constant vs affine by
// the BIC test on their log-likelihoods) or from given variances.
#include "internal/noise_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hshfit::internal {
namespace {

constexpr Eigen::Index kS = 20000;

// f_hat in [0.1, 2] (a tenfold range: the two noise terms are separable);
// g = f_hat^2 and z = r^2 for r ~ N(0, a + b f_hat^2).
void Draw(double a, double b, std::uint64_t seed, Eigen::VectorXd* z, Eigen::VectorXd* g) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  std::normal_distribution<double> n(0.0, 1.0);
  z->resize(kS);
  g->resize(kS);
  for (Eigen::Index s = 0; s < kS; ++s) {
    const double f = u(rng);
    (*g)[s] = f * f;
    const double r = std::sqrt(a + b * f * f) * n(rng);
    (*z)[s] = r * r;
  }
}

// The estimate of a variance from n squared Gaussians has relative sd
// sqrt(2 / n) = 1 % at n = 2e4: 5 % is 5 sd. dof = 0: no leverage scaling.
constexpr double kRel = 0.05;

TEST(NoiseModel, ConstantNoiseIsKeptConstant) {
  Eigen::VectorXd z, g;
  Draw(1e-4, 0, 1, &z, &g);
  const ChannelNoise n = FitChannelNoise(z, g, false, 0);
  EXPECT_EQ(n.kind, "constant");
  EXPECT_EQ(n.b, 0);
  EXPECT_NEAR(n.a, 1e-4, kRel * 1e-4);
  EXPECT_LE(2 * (n.ll_affine - n.ll_constant), std::log(double(kS)));  // the test that decided
}

TEST(NoiseModel, RelativeNoiseIsFoundAndItsSizeRecovered) {
  Eigen::VectorXd z, g;
  Draw(0, 0.05 * 0.05, 2, &z, &g);
  const ChannelNoise n = FitChannelNoise(z, g, false, 0);
  EXPECT_NE(n.kind, "constant");
  EXPECT_GT(2 * (n.ll_affine - n.ll_constant), std::log(double(kS)));
  EXPECT_NEAR(n.b, 0.0025, kRel * 0.0025);
  // a's true value is 0: at most a few per cent of the noise at the smallest f_hat (0.1).
  EXPECT_LT(n.a, 0.1 * 0.0025 * 0.01);
}

TEST(NoiseModel, MixedNoiseRecoversBothTerms) {
  Eigen::VectorXd z, g;
  Draw(1e-4, 4e-4, 3, &z, &g);
  const ChannelNoise n = FitChannelNoise(z, g, false, 0);
  EXPECT_EQ(n.kind, "affine");
  // Two parameters from 2e4 residuals: each to ~3 % (2-3 sd of its estimate).
  EXPECT_NEAR(n.a, 1e-4, 0.15 * 1e-4);
  EXPECT_NEAR(n.b, 4e-4, 0.1 * 4e-4);
}

TEST(NoiseModel, TrainingResidualsAreScaledByTheLeverage) {
  Eigen::VectorXd z, g;
  Draw(1e-4, 0, 1, &z, &g);
  const ChannelNoise free = FitChannelNoise(z, g, false, 0), fitted = FitChannelNoise(z, g, false, 2000);
  EXPECT_NEAR(fitted.a / free.a, double(kS) / (kS - 2000), 1e-12);  // exactly S / (S - dof)
}

TEST(NoiseModel, GivenVariancesAreFittedExactlyWithoutTheTest) {
  Eigen::VectorXd z, g;
  Draw(0, 0, 4, &z, &g);  // g only
  z = (2e-4 + 3e-3 * g.array()).matrix();
  const ChannelNoise n = FitChannelNoise(z, g, true, 100);
  EXPECT_EQ(n.kind, "affine");
  // Exact data: least squares to rounding (~1e-12 relative of the sums).
  EXPECT_NEAR(n.a, 2e-4, 1e-10);
  EXPECT_NEAR(n.b, 3e-3, 1e-10);
}

TEST(NoiseModel, NoiseFreeResidualsGiveNoNoise) {
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(10), g = Eigen::VectorXd::Ones(10);
  const ChannelNoise n = FitChannelNoise(z, g, false, 2);
  EXPECT_EQ(n.a, 0);
  EXPECT_EQ(n.b, 0);
}

}  // namespace
}  // namespace hshfit::internal
