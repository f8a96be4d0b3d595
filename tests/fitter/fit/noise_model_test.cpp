// FitChannelNoise (fitter/src/fit/noise_model.cpp): the noise model of one
// channel, var = a + b f_hat^2, from squared residuals (constant vs affine by
// the BIC test on their log-likelihoods) or from given variances; and
// FitChannelNoiseHeldOut: the same from held-out residuals with the factor
// phi on the coefficient variance (model error).
#include "internal/noise_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

// Held-out residuals r ~ N(0, a + d h): h the fold leverages, spread over
// [0, 0.2] with a few large ones (extrapolated samples), sigma2 = a (the fit's
// residual variance of constant noise).
void DrawHeldOut(double a, double d, std::uint64_t seed, Eigen::VectorXd* z, Eigen::VectorXd* g,
                 Eigen::VectorXd* h) {
  Draw(0, 0, seed, z, g);  // g only
  std::mt19937_64 rng(seed + 7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  h->resize(kS);
  for (Eigen::Index s = 0; s < kS; ++s) {
    const double v = u(rng);
    (*h)[s] = 0.2 * v * v * v * v;  // mostly small, some near 0.2
    const double r = std::sqrt(a + d * (*h)[s]) * n(rng);
    (*z)[s] = r * r;
  }
}

// The coefficient variance as stated (d = sigma2): phi stays 1 and the noise
// is the constant a.
TEST(NoiseModel, HeldOutResidualsAsStatedKeepTheCoefficientVariance) {
  Eigen::VectorXd z, g, h;
  DrawHeldOut(1e-4, 1e-4, 2, &z, &g, &h);
  const ChannelNoise n = FitChannelNoiseHeldOut(z, g, h, 1e-4, nullptr);
  EXPECT_EQ(n.inflation, 1.0);
  EXPECT_EQ(n.kind, "constant");
  EXPECT_NEAR(n.a, 1e-4, kRel * 1e-4);
}

// Prediction errors ten times the stated coefficient variance where the
// leverage is large (model error): phi recovered. The d h term carries
// a large share of the variance only over the samples with large h (h > 0.04
// for ~15 % of them, where d h > 0.4 a): d is estimated to roughly 10 %
// (printed); 25 % leaves 2-3 sd.
TEST(NoiseModel, HeldOutModelErrorInflatesTheCoefficientVariance) {
  Eigen::VectorXd z, g, h;
  DrawHeldOut(1e-4, 1e-3, 3, &z, &g, &h);
  const ChannelNoise n = FitChannelNoiseHeldOut(z, g, h, 1e-4, nullptr);
  std::printf("held-out model error: phi %.3g (true 10)\n", n.inflation);
  EXPECT_NEAR(n.inflation, 10.0, 2.5);
  EXPECT_NEAR(n.a, 1e-4, kRel * 1e-4);
  EXPECT_GT(2 * (n.ll_inflated - n.ll_nominal), std::log(double(kS)));
}

// Held-out errors smaller than the stated coefficient variance (d = 0):
// The noise model given sigmas of constant variance a imply.
ChannelNoise ConstantSigmaModel(double a) {
  ChannelNoise sigma;
  sigma.a = a;
  sigma.kind = "constant";
  return sigma;
}

// phi is never below 1 (the stated uncertainty is kept).
TEST(NoiseModel, HeldOutFactorIsNeverBelowOne) {
  Eigen::VectorXd z, g, h;
  DrawHeldOut(1e-4, 0.0, 4, &z, &g, &h);
  EXPECT_EQ(FitChannelNoiseHeldOut(z, g, h, 1e-3, nullptr).inflation, 1.0);
}

// Given sigmas: their noise model (a, b) is kept; phi is fitted on top.
TEST(NoiseModel, HeldOutWithSigmaKeepsTheSigmaModel) {
  Eigen::VectorXd z, g, h;
  DrawHeldOut(1e-4, 1e-3, 5, &z, &g, &h);
  const ChannelNoise sigma = ConstantSigmaModel(1e-4);
  const ChannelNoise n = FitChannelNoiseHeldOut(z, g, h, 1e-4, &sigma);
  EXPECT_EQ(n.a, 1e-4);
  EXPECT_EQ(n.b, 0.0);
  std::printf("held-out model error, sigma given: phi %.3g (true 10)\n", n.inflation);
  EXPECT_NEAR(n.inflation, 10.0, 2.5);  // as above
}

// Given sigmas that understate the noise (1e-4 of a true 3e-4): the excess
// 2e-4 is added to their model (estimated to ~1 %, as a variance from 2e4
// squares; 5 % is 5 sd), phi stays 1.
TEST(NoiseModel, HeldOutNoiseBeyondTheSigmasIsAdded) {
  Eigen::VectorXd z, g, h;
  DrawHeldOut(3e-4, 1e-4, 6, &z, &g, &h);
  const ChannelNoise sigma = ConstantSigmaModel(1e-4);
  const ChannelNoise n = FitChannelNoiseHeldOut(z, g, h, 1e-4, &sigma);
  EXPECT_EQ(n.kind, "constant + excess");
  EXPECT_NEAR(n.a, 3e-4, kRel * 3e-4);
  EXPECT_LT(n.b * g.maxCoeff(), 0.1 * n.a);  // no relative term found
  EXPECT_EQ(n.inflation, 1.0);
}

}  // namespace
}  // namespace hshfit::internal
