// The log-linked fit (fitter/src/fit/log_link_fit.cpp, FitOptions::link = kLog):
// known coefficients recovered from y = exp(B c), predictions through the
// model (exp, the target factor) positive everywhere, standard errors that
// match the spread of refits over fresh noise, robust losses against
// outliers, held-out validation, and the options it refuses.
#include "internal/log_link_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fit_test_util.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/fit.h"
#include "hshfit/model_evaluation.h"

namespace hshfit {
namespace {

constexpr hsh::Family kHalfDiff = hsh::Family::kHalfDiffHsh;
constexpr double kWarp = 0.5;

// Coefficients of a positive, lobe-like log-model: c_0 sets the level, the
// others are smaller and decay with the order.
Eigen::VectorXd TrueCoefficients(const hsh::Basis& b, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd c(b.size());
  for (int j = 0; j < b.size(); ++j) c[j] = j == 0 ? -1.0 : 0.3 * u(rng) / (1 + b.index()[j].order());
  return c;
}

// y = exp(B c) at uniform pairs (target brdf), plus `noise` (absolute, normal).
Measurements LogModelData(const hsh::Basis& b, const Eigen::VectorXd& c, Eigen::Index n, std::uint64_t seed,
                          double noise = 0) {
  Measurements m;
  m.x = testing::UniformPairs(n, seed);
  m.value = (b.Evaluate(m.x) * c).array().exp().matrix();
  std::mt19937_64 rng(seed + 100);
  std::normal_distribution<double> g(0.0, 1.0);
  if (noise > 0)
    for (Eigen::Index s = 0; s < n; ++s) m.value(s, 0) += noise * g(rng);
  m.channels = {"value"};
  return m;
}

FitOptions LogOptions(int order) {
  FitOptions o;
  o.family = kHalfDiff;
  o.order = order;
  o.theta_h_warp = kWarp;
  o.link = Link::kLog;
  o.physical_checks = false;
  return o;
}

TEST(LogLinkFit, RecoversKnownCoefficients) {
  const auto b = hsh::MakeBasis(kHalfDiff, 3, hsh::Part::kReciprocal, kWarp);
  const Eigen::VectorXd c = TrueCoefficients(*b, 1);
  const Measurements m = LogModelData(*b, c, 3000, 2);
  FitOptions o = LogOptions(3);
  o.physical_checks = true;
  const FitReport r = Fit(m, o);
  ASSERT_EQ(r.model.n_coefficients(), b->size());
  EXPECT_EQ(r.model.link, Link::kLog);
  EXPECT_EQ(r.model.theta_h_warp, kWarp);
  // Noise-free data: LM stops at parameter_tolerance 1e-12 (relative) from a
  // start that is already exact up to the clamping (none here, y > 0);
  // the condition of J is ~1e2 at order 3. Measured ~1e-14.
  EXPECT_LE((r.model.coefficients.col(0) - c).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE(r.channels[0].train.rel_rms, 1e-9);
  EXPECT_NEAR(r.dof, b->size(), 1e-6);  // unpenalised, full rank: trace of the hat matrix = P
  // exp(...) is positive by construction: the physical check's grid minimum too.
  ASSERT_TRUE(r.physics_checked);
  EXPECT_GT(r.physics.min_value, 0.0);

  // Predictions through the model (as eval) at fresh pairs, both targets.
  const hsh::DirectionPairs fresh = testing::UniformPairs(500, 3);
  const Eigen::VectorXd truth = (b->Evaluate(fresh) * c).array().exp().matrix();
  EXPECT_LE(((PredictBrdf(r.model, fresh).col(0) - truth).array() / truth.array()).abs().maxCoeff(), 1e-9);
  FitOptions cc = LogOptions(3);
  cc.target = Target::kBrdfCosCos;
  Measurements mc = m;
  mc.value = CosCos(m.x).cwiseInverse().asDiagonal() * (b->Evaluate(m.x) * c).array().exp().matrix();  // f
  const FitReport rc = Fit(mc, cc);
  const Eigen::VectorXd truth_cc = (b->Evaluate(fresh) * c).array().exp().matrix();
  // The fitted quantity is f cos cos = exp(B c): eval divides by cos cos.
  const Eigen::VectorXd pred_cc = CosCos(fresh).asDiagonal() * PredictBrdf(rc.model, fresh).col(0);
  EXPECT_LE(((pred_cc - truth_cc).array() / truth_cc.array()).abs().maxCoeff(), 1e-9);
}

// The covariance from the Jacobian at the solution: the standard errors
// PredictionStandardError reports match the spread of the predictions over
// refits to independent noise draws.
TEST(LogLinkFit, StandardErrorsMatchTheSpreadOverNoise) {
  const auto b = hsh::MakeBasis(kHalfDiff, 2, hsh::Part::kReciprocal, kWarp);
  const Eigen::VectorXd c = TrueCoefficients(*b, 4);
  const hsh::DirectionPairs probe = testing::UniformPairs(20, 5);
  constexpr int kReplicates = 40;
  Eigen::MatrixXd pred(probe.size(), kReplicates), se(probe.size(), kReplicates);
  for (int k = 0; k < kReplicates; ++k) {
    const FitReport r = Fit(LogModelData(*b, c, 1500, 10 + k, 0.01), LogOptions(2));
    pred.col(k) = PredictBrdf(r.model, probe).col(0);
    se.col(k) = PredictionStandardError(r.model, probe).col(0);
  }
  const Eigen::VectorXd mean = pred.rowwise().mean();
  const Eigen::VectorXd spread =
      ((pred.colwise() - mean).array().square().rowwise().sum() / (kReplicates - 1)).sqrt().matrix();
  const double ratio = spread.mean() / se.mean();
  // 40 replicates estimate each spread to ~11 % (1 / sqrt(2 * 39)); averaged
  // over 20 probes (correlated), allow 3 such errors either way.
  EXPECT_GT(ratio, 0.67) << "standard errors too large";
  EXPECT_LT(ratio, 1.5) << "standard errors too small";
  std::printf("spread / reported se = %.3f\n", ratio);
}

TEST(LogLinkFit, HuberLossResistsOutliers) {
  const auto b = hsh::MakeBasis(kHalfDiff, 2, hsh::Part::kReciprocal, kWarp);
  const Eigen::VectorXd c = TrueCoefficients(*b, 6);
  Measurements m = LogModelData(*b, c, 2000, 7, 0.005);
  for (Eigen::Index s = 0; s < m.size(); s += 25) m.value(s, 0) *= 4;  // 4 % gross outliers
  FitOptions plain = LogOptions(2);
  FitOptions huber = plain;
  huber.solver.loss = Loss::kHuber;
  ASSERT_EQ(huber.Invalid(), "") << "a robust loss goes with the log link";
  const double e_plain = (Fit(m, plain).model.coefficients.col(0) - c).cwiseAbs().maxCoeff();
  const double e_huber = (Fit(m, huber).model.coefficients.col(0) - c).cwiseAbs().maxCoeff();
  std::printf("max coefficient error: plain %.3g, huber %.3g\n", e_plain, e_huber);
  EXPECT_LT(e_huber, 0.2 * e_plain);
}

TEST(LogLinkFit, ValidationRefitsEachFold) {
  const auto b = hsh::MakeBasis(kHalfDiff, 2, hsh::Part::kReciprocal, kWarp);
  const Eigen::VectorXd c = TrueCoefficients(*b, 8);
  FitOptions o = LogOptions(2);
  o.validate = true;
  const FitReport exact = Fit(LogModelData(*b, c, 1500, 9), o);
  ASSERT_EQ(exact.validation.size(), 1u);
  EXPECT_LE(exact.validation[0].rel_rms, 1e-8);  // noise-free: every fold recovers the model
  const FitReport noisy = Fit(LogModelData(*b, c, 1500, 9, 0.02), o);
  // Held out is worse than trained on, but of the noise's size (values ~0.2-1).
  EXPECT_GT(noisy.validation[0].rms, noisy.channels[0].train.rms);
  EXPECT_LT(noisy.validation[0].rms, 1.5 * 0.02);
}

TEST(LogLinkFit, RefusedOptions) {
  FitOptions o = LogOptions(2);
  o.lambda_rule = LambdaRule::kGcv;
  EXPECT_NE(o.Invalid().find("fixed --lambda"), std::string::npos) << o.Invalid();
  o = LogOptions(2);
  Measurements m = LogModelData(*hsh::MakeBasis(kHalfDiff, 2), Eigen::VectorXd::Zero(12), 100, 1);
  m.value.setConstant(-1.0);
  try {
    Fit(m, o);
    FAIL() << "a fit of nowhere-positive values must fail";
  } catch (const hsh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere positive"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hshfit
