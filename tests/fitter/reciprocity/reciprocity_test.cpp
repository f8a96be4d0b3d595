// Tests of fitter/src/reciprocity*.cpp: the model-based test recovers an
// injected violation and is calibrated, the pair test finds exactly the
// constructed pairs, the diagnosis recognises the classic mix-ups.
//
// Why two kinds of synthetic data. Cook-Torrance is the validation
// case (accuracy of violation_l2, power), but an order-6 reciprocal basis
// does not represent it exactly: the residual is then model misfit, which is
// not independent noise and is correlated with the complement on a random
// (not swap-symmetric) design, so the F test's p-value is biased towards
// small values (docs/RECIPROCITY.md measures this). The calibration test
// (false-positive rate at alpha = 0.05) therefore uses data generated from
// reciprocal coefficients of a lower order than the test's, which the model
// represents exactly: its residual is pure noise and F follows the F
// distribution exactly.
#include "hshfit/reciprocity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>

#include "fitter/fit_test_util.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/importers.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

constexpr double kDeg = hsh::kPi / 180;

// Cook-Torrance (skin means) at uniform pairs with a violation of size eps
// injected in the tested quantity q = f cos t_i cos t_o (AddNonReciprocity
// applied to q, then divided back), so that "violation_l2 within 20 % of the
// injected size" compares like with like. Injected on f itself (the
// corruption.h default, `hshfit synth --nonreciprocal`), the size is
// measured in the BRDF norm, which for Cook-Torrance on uniform pairs is
// dominated by the few samples nearest theta_i = theta_o = 90 degrees (f is
// not square-integrable): the same eps then means 0.05 to 0.28 in q
// depending on the seed (docs/RECIPROCITY.md).
Measurements CookTorrance(int samples, double eps, double noise, std::uint64_t seed) {
  SamplingOptions so;
  so.count = samples;
  so.seed = seed;
  Measurements m;
  m.x = Sample(Sampling::kUniform, so);
  const auto brdf = MakeAnalyticBrdf(BrdfModel::kCookTorrance);
  Eigen::VectorXd v = brdf->Evaluate(m.x);
  if (eps > 0) {
    const Eigen::VectorXd cc = CosCos(m.x);
    v = AddNonReciprocity(v.cwiseProduct(cc), m.x, eps).cwiseQuotient(cc);
  }
  if (noise > 0) AddRelativeNoise(&v, noise, seed + 1);
  m.value = v;
  m.channels = {"value"};
  return m;
}

// The model-based part of the report (no diagnosis), default target
// brdf-coscos unless given.
// The injected violation measured in the default tested quantity
// f cos t_i cos t_o: ||(f1 - f) cc|| / ||f1 cc|| (f1 - f is antisymmetric).
double InjectedInTarget(const Eigen::VectorXd& f, const Eigen::VectorXd& f1, const hsh::DirectionPairs& x) {
  const Eigen::VectorXd cc = CosCos(x);
  return (f1 - f).cwiseProduct(cc).norm() / f1.cwiseProduct(cc).norm();
}

ModelTest RunTest(const Measurements& m, int order, Target target = Target::kBrdfCosCos) {
  ReciprocityOptions o;
  o.order = order;
  o.target = target;
  o.diagnose = false;
  return MeasureReciprocity(m, o).model;
}

// Reciprocal data of order `order` from positive-leaning random coefficients
// (coefficient 0, the constant, dominates so that values stay > 0).
Measurements FromReciprocalCoefficients(hsh::Family family, int order, int samples, std::uint64_t seed) {
  const auto basis = hsh::MakeBasis(family, order);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  Eigen::VectorXd c(basis->size());
  for (Eigen::Index k = 0; k < c.size(); ++k) c[k] = 0.3 * z(rng);
  c[0] = 6.0;
  return testing::FromCoefficients(*basis, testing::UniformPairs(samples, seed), c);
}

TEST(Reciprocity, ViolationL2TracksTheInjectedSize) {
  // The grid: injected 0, 1, 5, 20 % with 1 % relative noise.
  for (double eps : {0.0, 0.01, 0.05, 0.2}) {
    const Measurements m = CookTorrance(4000, eps, 0.01, 11);
    const ModelTest t = RunTest(m, 6);
    const std::string what = "injected " + std::to_string(eps) + ", measured " + std::to_string(t.violation_l2) +
                             ", p " + std::to_string(t.p_value);
    std::printf("%s\n", what.c_str());
    SCOPED_TRACE(what);
    ASSERT_EQ(t.channels.size(), 1u);
    EXPECT_EQ(t.rank_full, t.n_reciprocal + t.n_complement);  // uniform pairs determine every function
    if (eps >= 0.05) {
      // The accuracy requirement: within 20 % of the injected size
      // (measured 0.0503 and 0.199), also for two more seeds.
      EXPECT_NEAR(t.violation_l2, eps, 0.2 * eps);
      EXPECT_LT(t.p_value, 1e-6);  // far beyond the noise
      for (std::uint64_t seed : {12, 13}) {
        const ModelTest u = RunTest(CookTorrance(4000, eps, 0.01, seed), 6);
        EXPECT_NEAR(u.violation_l2, eps, 0.2 * eps) << "seed " << seed;
      }
    } else if (eps > 0) {
      // 1 %: at the noise level per sample, still detected by the test
      // over 4000 samples, and of the right size within a factor 2 (model
      // misfit adds its own share of about 0.4 %, see below; measured 1.08 %).
      EXPECT_LT(t.p_value, 1e-3);
      EXPECT_GT(t.violation_l2, 0.5 * eps);
      EXPECT_LT(t.violation_l2, 2 * eps);
    } else {
      // No injection: what remains is noise and model misfit leaking into the
      // complement (measured 0.43 %); below the smallest injection, 1 %.
      EXPECT_LT(t.violation_l2, 0.01);
    }
  }
}

TEST(Reciprocity, FalsePositiveRateIsCalibrated) {
  // Data the reciprocal model represents exactly (order 2 in an order-3
  // test), reciprocal, with Gaussian noise: the p-value is uniform, so at
  // alpha = 0.05 the number of rejections over n = 200 independent seeds is
  // Binomial(200, 0.05): mean 10, sd 3.1. The band [2, 24] rejections
  // (1 % to 12 %) has probability 0.9996 under calibration, while a test
  // miscalibrated by a factor 2 either way (rate 2.5 % or 10 %) would land
  // near its edges; the seeds are fixed, so the outcome is deterministic.
  const int n = 200;
  for (bool weighted : {false, true}) {
    int rejections = 0;
    for (int seed = 1; seed <= n; ++seed) {
      Measurements m = FromReciprocalCoefficients(hsh::Family::kIsotropicHsh, 2, 300, 1000 + seed);
      if (weighted) {
        // 1 % relative noise with its sigmas given: weighted fits.
        m.sigma = 0.01 * m.value.cwiseAbs();
        Eigen::VectorXd v = m.value.col(0);
        AddRelativeNoise(&v, 0.01, 5000 + seed);
        m.value = v;
      } else {
        // Additive homoscedastic noise: unweighted fits.
        std::mt19937_64 rng(5000 + seed);
        std::normal_distribution<double> z(0.0, 0.01);
        for (Eigen::Index s = 0; s < m.size(); ++s) m.value(s, 0) += z(rng);
      }
      const ModelTest t = RunTest(m, 3);
      ASSERT_EQ(t.weighted, weighted);
      ASSERT_TRUE(std::isfinite(t.p_value));
      rejections += t.p_value < 0.05;
    }
    const std::string what = std::string(weighted ? "weighted" : "unweighted") + ": " +
                             std::to_string(rejections) + " rejections of " + std::to_string(n);
    std::printf("%s\n", what.c_str());
    SCOPED_TRACE(what);
    EXPECT_GE(rejections, 2);
    EXPECT_LE(rejections, 24);
  }
}

TEST(Reciprocity, PowerAtFivePercentInjection) {
  // 5 % injected, 1 % noise, 20 seeds: every one rejected at alpha = 0.05
  // (power near 1; the smallest F of these is far in the tail).
  int rejections = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    const ModelTest t = RunTest(CookTorrance(1500, 0.05, 0.01, 100 + seed), 4);
    rejections += t.p_value < 0.05;
  }
  EXPECT_EQ(rejections, 20);
}

TEST(Reciprocity, PValueIsSmallOnlyWhenViolated) {
  // Exactly representable reciprocal data with noise vs the same with 5 %
  // injected: p-value not small vs tiny.
  Measurements m = FromReciprocalCoefficients(hsh::Family::kIsotropicHsh, 2, 800, 7);
  const Eigen::VectorXd f = m.value.col(0);
  AddRelativeNoise(&m, 0.01, 8);
  // Target brdf: the data are exactly of order 2 in f (f cos cos would be
  // of order 3, and the injection of order 4 below).
  const ModelTest clean = RunTest(m, 3, Target::kBrdf);
  EXPECT_GT(clean.p_value, 0.01);  // seed-dependent; this seed gives a typical value
  m.value = AddNonReciprocity(f, m.x, 0.05);
  AddRelativeNoise(&m, 0.01, 8);
  const ModelTest bad = RunTest(m, 3, Target::kBrdf);
  EXPECT_LT(bad.p_value, 1e-12);
  // The injection is f (cos t_i - cos t_o): degree one higher than the
  // data, so order 3 holds it exactly and the recovery is at noise level.
  EXPECT_NEAR(bad.violation_l2, 0.05, 0.002);
}

TEST(Reciprocity, WeightsAndChannels) {
  // Two channels, the second a scaled and violated copy: per-channel numbers
  // and the pooled / Bonferroni overall values.
  Measurements m = CookTorrance(4000, 0.0, 0.0, 21);
  const Eigen::VectorXd f = m.value.col(0), f1 = CookTorrance(4000, 0.2, 0.0, 21).value.col(0);
  m.value.conservativeResize(Eigen::NoChange, 2);
  m.value.col(1) = 3 * f1;
  m.channels = {"a", "b"};
  AddRelativeNoise(&m, 0.01, 22);
  const ModelTest t = RunTest(m, 6);
  ASSERT_EQ(t.channels.size(), 2u);
  EXPECT_EQ(t.channels[1].channel, "b");
  // Noise (sqrt(P_A / S) 1 % = 0.1 %) and model misfit leaking into the
  // complement (0.4 to 1.4 % at 3000 to 4000 uniform samples): well below b.
  EXPECT_LT(t.channels[0].violation_l2, 0.02);
  EXPECT_NEAR(InjectedInTarget(f, f1, m.x), 0.2, 1e-12);  // by construction
  EXPECT_NEAR(t.channels[1].violation_l2, 0.2, 0.2 * 0.2);  // the 20 % accuracy
  EXPECT_EQ(t.p_value, std::min(1.0, 2 * t.channels[1].p_value));  // Bonferroni, channel b smallest
  // Pooled over channels: between the two, dominated by the larger channel b.
  EXPECT_GT(t.violation_l2, t.channels[0].violation_l2);
  EXPECT_LT(t.violation_l2, t.channels[1].violation_l2);
  // Per-channel weights (S x C sigma) give the same numbers as one-channel
  // runs with their own sigma (same data, same weights, one factorisation
  // per channel either way: equal to rounding).
  m.sigma = 0.01 * m.value.cwiseAbs();
  const ModelTest w = RunTest(m, 6);
  EXPECT_TRUE(w.weighted);
  const ModelTest w1 = RunTest(m.Channel(1), 6);
  EXPECT_NEAR(w.channels[1].violation_l2, w1.channels[0].violation_l2, 1e-9);
  EXPECT_NEAR(w.channels[1].f_statistic, w1.channels[0].f_statistic, 1e-6 * w1.channels[0].f_statistic);
  // Weighted by 1 % sigmas the fit weighs relative errors, so d and its
  // unweighted norm differ from the unweighted fit's; still far beyond noise.
  EXPECT_LT(w.channels[1].p_value, 1e-6);
}

TEST(Reciprocity, SwapSymmetricDesignSplitsExactly) {
  // Samples and their swaps (a design invariant under the swap): B and A
  // are orthogonal in the sample inner product, so the excess d equals the
  // complement part A a (header comment), to rounding.
  const hsh::DirectionPairs half = testing::UniformPairs(1500, 61);
  Measurements m;
  m.x.resize(3000);
  for (Eigen::Index s = 0; s < 1500; ++s) {
    m.x.set(s, half.in(s), half.out(s));
    m.x.set(1500 + s, half.out(s), half.in(s));
  }
  m.value = AddNonReciprocity(MakeAnalyticBrdf(BrdfModel::kCookTorrance)->Evaluate(m.x), m.x, 0.1);
  m.channels = {"value"};
  AddRelativeNoise(&m, 0.01, 62);
  const ModelTest t = RunTest(m, 6);
  EXPECT_NEAR(t.channels[0].violation_l2, t.channels[0].violation_l2_complement, 1e-9);
  // Each sample is matched with its swap (unless its own swap: theta_i and
  // theta_o within 1 degree, about 2 % of the pairs).
  const auto pairs = FindSwappedPairs(m.x, kDeg, true);
  EXPECT_GT(pairs.size(), 1400u);
  EXPECT_LE(pairs.size(), 1500u);
}

TEST(Reciprocity, TooFewSamplesIsAnError) {
  const Measurements m = CookTorrance(100, 0.0, 0.0, 3);
  try {
    RunTest(m, 6);  // 84 + 56 functions > 100 samples
    FAIL() << "no error";
  } catch (const hsh::Error& e) {
    EXPECT_NE(std::string(e.what()).find("too few"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RunTest(m, 0), hsh::Error);  // order 0 has no complement
}

TEST(Reciprocity, EntryPointsValidateTheirInputsAsDataErrors) {
  const Measurements m = CookTorrance(400, 0.0, 0.0, 3);
  auto expect = [](auto&& f, const std::string& part, const std::string& label) {
    try {
      f();
      ADD_FAILURE() << label << ": no error";
    } catch (const hsh::Error& e) {  // a data error, not a PreconditionError
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << label << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << label << ": names a CLI flag: " << e.what();
    }
  };
  const Eigen::MatrixXd short_values = m.value.topRows(300);
  expect([&] { TestReciprocalModel(m.x, short_values, {}, m.channels, hsh::Family::kIsotropicHsh, 2); },
         "300 rows but there are 400", "rows");
  expect([&] { TestReciprocalModel(m.x, m.value, {}, {"a", "b"}, hsh::Family::kIsotropicHsh, 2); },
         "2 channel names for 1", "channels");
  hsh::DirectionPairs bad = m.x;
  bad.theta_i[11] = -0.5;
  expect([&] { TestReciprocalModel(bad, m.value, {}, m.channels, hsh::Family::kIsotropicHsh, 2); }, "row 11",
         "theta");
  expect([&] { FindSwappedPairs(m.x, 0.0, true); }, "tolerance", "tolerance");
  expect([&] { FindSwappedPairs(bad, 0.01, true); }, "row 11", "pairs theta");
  Measurements nan = m;
  nan.value(4, 0) = std::numeric_limits<double>::quiet_NaN();
  expect([&] { MeasureReciprocity(nan); }, "row 4", "nan");
  expect([&] { TestReciprocalModel(m.x, m.value, {}, m.channels, hsh::Family::kIsotropicHsh, 0); },
         "ReciprocityOptions::order", "no complement: names the API setting");
}

TEST(Reciprocity, RankDeficiencyIsReportedThroughTheRanks) {
  // Three measured incidences cannot determine a polynomial of degree 6 in
  // cos theta_i: the ranks (and df1) drop below the nominal sizes, the test
  // still runs, and the report warns.
  SamplingOptions so;
  so.theta_i = {15 * kDeg, 30 * kDeg, 60 * kDeg};
  Measurements m;
  m.x = Sample(Sampling::kGonio, so);
  m.value = MakeAnalyticBrdf(BrdfModel::kCookTorrance)->Evaluate(m.x);
  m.channels = {"value"};
  const ModelTest t = RunTest(m, 6);
  EXPECT_LT(t.rank_full, t.n_reciprocal + t.n_complement);
  EXPECT_LT(t.df1, t.n_complement);
  EXPECT_EQ(t.df2, m.size() - t.rank_full);
  // Reciprocal data: the excess stays at misfit level (the minimum-norm
  // split A a need not; it is reported, not used).
  EXPECT_LT(t.violation_l2, 0.05);
  const ReciprocityReport r = MeasureReciprocity(m, {});
  bool warned = false;
  for (const auto& w : r.warnings) warned |= w.find("determine only") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Reciprocity, GonioWithoutSwappedPairsStillGetsTheModelTest) {
  // The default gonio grid: theta_i at multiples of 15 degrees, theta_o at
  // the midpoints 2.5, 7.5, ... degrees, so no configuration has its swap
  // measured.
  SamplingOptions so;
  Measurements m;
  m.x = Sample(Sampling::kGonio, so);
  const Eigen::VectorXd f = MakeAnalyticBrdf(BrdfModel::kCookTorrance)->Evaluate(m.x);
  const Eigen::VectorXd f1 = AddNonReciprocity(f, m.x, 0.1);
  m.value = f1;
  m.channels = {"value"};
  ReciprocityOptions o;
  o.order = 5;  // six incidences determine degree 5 in cos theta_i
  const ReciprocityReport r = MeasureReciprocity(m, o);
  EXPECT_EQ(r.pairs.n_pairs, 0);
  EXPECT_TRUE(std::isnan(r.pairs.median));
  EXPECT_TRUE(std::isnan(r.pairs.p95));
  EXPECT_LT(r.model.p_value, 1e-6);
  // The grid reaches theta_o = 87.5 degrees but theta_i only 75, so the
  // cosine weighting of the tested quantity shrinks the injected 10 % to
  // InjectedInTarget (about 7 %); the estimate is within 20 % of that.
  const double truth = InjectedInTarget(f, f1, m.x);
  EXPECT_NEAR(r.model.violation_l2, truth, 0.2 * truth);
  // The where-table lists the six measured incidences.
  EXPECT_TRUE(r.incidence_groups);
  ASSERT_EQ(r.by_incidence.size(), 6u);
  EXPECT_NEAR(r.by_incidence[2].lo, 30 * kDeg, 1e-12);
  EXPECT_EQ(r.by_incidence[2].n, 18 * 36);
}

TEST(Reciprocity, PairTestFindsTheConstructedPairs) {
  // K random configurations, each with its swap measured 0.3 degree off (in
  // polar angles; azimuths shifted too), plus configurations without a swap
  // and self-reciprocal ones. Anisotropic and isotropic matching.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int K = 50;
  const double off = 0.3 * kDeg;
  for (bool isotropic : {false, true}) {
    hsh::DirectionPairs x(3 * K);
    Eigen::VectorXd v(3 * K);
    for (int k = 0; k < K; ++k) {
      const hsh::Direction a{0.1 + 1.2 * u(rng), 2 * hsh::kPi * u(rng)};
      hsh::Direction b{0.1 + 1.2 * u(rng), 2 * hsh::kPi * u(rng)};
      // Keep theta_i and theta_o apart: (t, t, dphi) is its own isotropic swap.
      while (std::abs(b.theta - a.theta) < 3 * kDeg) b.theta = 0.1 + 1.2 * u(rng);
      x.set(k, a, b);
      v[k] = 1.0;
      hsh::Direction sa{b.theta + off, b.phi}, sb{a.theta - off, a.phi};
      if (isotropic) {  // the swap measured in a rotated frame and with dphi mirrored
        const double rot = 2 * hsh::kPi * u(rng);
        sa.phi = std::fmod(4 * hsh::kPi - b.phi + rot, 2 * hsh::kPi);
        sb.phi = std::fmod(4 * hsh::kPi - a.phi + rot, 2 * hsh::kPi);
      }
      x.set(K + k, sa, sb);
      v[K + k] = 1.1;
      // Self-reciprocal (theta_i = theta_o, the same azimuth) or swap-less:
      // polar angles far from any other sample's.
      if (k % 2)
        x.set(2 * K + k, {1.45, 0.3 * k}, {1.45, 0.3 * k});
      else
        x.set(2 * K + k, {0.02 * k / K, 0.1}, {1.5, 0.2});
      v[2 * K + k] = 5.0;
    }
    const auto pairs = FindSwappedPairs(x, 1 * kDeg, isotropic);
    SCOPED_TRACE(isotropic ? "isotropic" : "anisotropic");
    ASSERT_EQ(static_cast<int>(pairs.size()), K);
    for (int k = 0; k < K; ++k) {
      EXPECT_EQ(pairs[k].a, k);
      EXPECT_EQ(pairs[k].b, K + k);
    }
    const PairTest t = SummarisePairs(pairs, x, v);
    EXPECT_EQ(t.n_pairs, K);
    // |1 - 1.1| / 1.05 for every pair.
    EXPECT_NEAR(t.median, 0.1 / 1.05, 1e-12);
    EXPECT_NEAR(t.p95, 0.1 / 1.05, 1e-12);
    // Tighter than the offset: no pairs.
    EXPECT_TRUE(FindSwappedPairs(x, 0.2 * kDeg, isotropic).empty());
  }
}

TEST(Reciprocity, PairTestOnAnisotropicSwapIgnoresIsotropicOnlyMatches) {
  // (a, b) and (b', a') with b', a' rotated by 90 degrees in azimuth match
  // isotropically but not anisotropically.
  hsh::DirectionPairs x(2);
  x.set(0, {0.4, 0.0}, {0.9, 1.0});
  x.set(1, {0.9, 1.0 + hsh::kPi / 2}, {0.4, hsh::kPi / 2});
  EXPECT_EQ(FindSwappedPairs(x, kDeg, true).size(), 1u);
  EXPECT_TRUE(FindSwappedPairs(x, kDeg, false).empty());
}

TEST(Reciprocity, QuantileInterpolates) {
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2}, 0.5), 2);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4, 5}, 0.95), 4.8);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(Reciprocity, CosineMixupIsDiagnosed) {
  Measurements m = CookTorrance(3000, 0.0, 0.01, 31);
  ApplyCosineMixup(&m);  // f cos theta_o labelled as the BRDF
  const ReciprocityReport r = MeasureReciprocity(m, {});
  EXPECT_LT(r.model.p_value, 1e-6);
  ASSERT_TRUE(r.diagnosis.run);
  EXPECT_TRUE(r.diagnosis.mixup_found) << r.diagnosis.verdict;
  EXPECT_TRUE(r.diagnosis.best == "divide-cos-theta-o" || r.diagnosis.best == "multiply-cos-theta-i")
      << r.diagnosis.best;
  EXPECT_NE(r.diagnosis.verdict.find("cosine-weighted"), std::string::npos) << r.diagnosis.verdict;
  // The other class (f cos theta_i) is not confused with it.
  m.value = CookTorrance(3000, 0.0, 0.01, 31).value;
  for (Eigen::Index s = 0; s < m.size(); ++s) m.value(s, 0) *= std::cos(m.x.theta_i[s]);
  const ReciprocityReport ri = MeasureReciprocity(m, {});
  EXPECT_TRUE(ri.diagnosis.mixup_found) << ri.diagnosis.verdict;
  EXPECT_TRUE(ri.diagnosis.best == "divide-cos-theta-i" || ri.diagnosis.best == "multiply-cos-theta-o")
      << ri.diagnosis.best;
}

TEST(Reciprocity, ReciprocalDataHaveNoMixup) {
  // A violation that no cosine factor explains: not blamed on a mix-up.
  const Measurements m = CookTorrance(3000, 0.1, 0.01, 41);
  const ReciprocityReport r = MeasureReciprocity(m, {});
  ASSERT_TRUE(r.diagnosis.run);
  EXPECT_FALSE(r.diagnosis.mixup_found) << r.diagnosis.verdict;
  EXPECT_EQ(r.diagnosis.variants.size(), 5u);  // as-is and four cosine variants (isotropic)
}

TEST(Reciprocity, OneSidedAzimuthConventionsAreDiagnosed) {
  // Anisotropic reciprocal data of order 2 (odd azimuthal terms: no symmetry
  // under the joint rotation by pi or the mirror), recorded with the outgoing
  // azimuth rotated by pi, or mirrored: the diagnosis names the convention,
  // and undoing it leaves exactly reciprocal data (violation at rounding).
  const auto basis = hsh::MakeBasis(hsh::Family::kHelmholtzHsh, 2);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> z(0.0, 1.0);
  Eigen::VectorXd c(basis->size());
  for (Eigen::Index k = 0; k < c.size(); ++k) c[k] = z(rng);
  c[0] = 10;
  const hsh::DirectionPairs truth = testing::UniformPairs(700, 10);
  const Eigen::VectorXd f = basis->Evaluate(truth) * c;
  for (const std::string convention : {"phi-o-plus-pi", "phi-o-mirrored"}) {
    Measurements m;
    m.x = truth;  // the instrument reports phi_o' while the light left at phi_o
    for (Eigen::Index s = 0; s < m.size(); ++s)
      m.x.phi_o[s] = convention == "phi-o-plus-pi" ? std::fmod(truth.phi_o[s] + hsh::kPi, 2 * hsh::kPi)
                                                    : std::fmod(2 * hsh::kPi - truth.phi_o[s], 2 * hsh::kPi);
    m.value = f;
    m.channels = {"value"};
    ReciprocityOptions o;
    o.family = hsh::Family::kHelmholtzHsh;
    o.order = 2;
    o.target = Target::kBrdf;  // f is exactly of order 2 (f cos cos is not)
    const ReciprocityReport r = MeasureReciprocity(m, o);
    SCOPED_TRACE(convention + ": " + r.diagnosis.verdict);
    EXPECT_GT(r.model.violation_l2, 0.05);
    ASSERT_TRUE(r.diagnosis.run);
    EXPECT_EQ(r.diagnosis.variants.size(), 7u);
    EXPECT_TRUE(r.diagnosis.mixup_found);
    EXPECT_EQ(r.diagnosis.best, convention);
    for (const auto& v : r.diagnosis.variants)
      if (v.name == convention) {
        EXPECT_LT(v.violation_l2, 1e-10);  // exact data, rounding only
      }
  }
}

TEST(Reciprocity, WhereTableLocatesTheViolation) {
  // A violation confined to pairs of one polar angle near 10 degrees and the
  // other near 70 (smooth bumps b_10, b_70 of 12 degrees width, so the
  // order-6 complement can follow them): g = 0.3 f (b_70(t_i) b_10(t_o) -
  // b_10(t_i) b_70(t_o)), antisymmetric. The where-tables show it in the
  // 0-20 and 60-80 degree bins and not at 30-50; the bins hold every sample
  // once and pool to the overall value.
  Measurements m = CookTorrance(4000, 0.0, 0.0, 51);
  auto bump = [](double t, double centre_deg) { return std::exp(-std::pow((t - centre_deg * kDeg) / (12 * kDeg), 2)); };
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    const double ti = m.x.theta_i[s], to = m.x.theta_o[s];
    m.value(s, 0) *= 1 + 0.3 * (bump(ti, 70) * bump(to, 10) - bump(ti, 10) * bump(to, 70));
  }
  AddRelativeNoise(&m, 0.01, 52);
  const ReciprocityReport r = MeasureReciprocity(m, {});
  EXPECT_FALSE(r.incidence_groups);  // uniform incidences: 10-degree bins
  ASSERT_EQ(r.by_incidence.size(), 9u);
  ASSERT_EQ(r.by_outgoing.size(), 9u);
  Eigen::Index n = 0;
  for (const auto& b : r.by_incidence) n += b.n;
  EXPECT_EQ(n, m.size());
  const Eigen::VectorXd q = m.value.col(0).cwiseProduct(CosCos(m.x));  // the tested quantity
  EXPECT_NEAR(r.model.excess.col(0).norm() / q.norm(), r.model.violation_l2, 1e-12);
  for (const auto* table : {&r.by_incidence, &r.by_outgoing}) {
    double in_bumps = 1, between = 0;  // smallest share in 0-20, 60-80; largest in 30-50
    for (const auto& b : *table) {
      const int lo = static_cast<int>(std::lround(b.lo / kDeg));
      if (lo == 0 || lo == 10 || lo == 60 || lo == 70) in_bumps = std::min(in_bumps, b.violation_l2);
      if (lo == 30 || lo == 40) between = std::max(between, b.violation_l2);
    }
    // Noise and misfit leave about 0.5 % everywhere (see
    // ViolationL2TracksTheInjectedSize); a factor 3 separates the regions.
    EXPECT_GT(in_bumps, 3 * between) << "in the bumps: " << in_bumps << ", between: " << between;
  }
}

// --- Issue 21: where the model cannot fit, the pairs speak. ---

const std::string kRetroTape = std::string(HSH_SHARED_DATA) + "/alta-retro/retro-3M-jaune.dat";

// A sharp retro-reflective lobe (peak where u_o = u_i) over a diffuse base,
// f = kd / pi + ks exp(-(alpha / width)^2), alpha the angle between u_i and
// u_o: reciprocal exactly (alpha is symmetric). Measured like the 3M tape:
// three incidences (15, 30, 60 degrees, phi_i = 0), theta_o on a 5-degree
// grid to 80 degrees, phi_o on a 10-degree grid over [0, 180] (an isotropic
// BRDF needs no more), so the swaps between incidences are measured exactly.
Measurements RetroLobe(double width, double noise, std::uint64_t seed) {
  std::vector<std::pair<hsh::Direction, hsh::Direction>> dirs;
  for (double ti : {15.0, 30.0, 60.0})
    for (int to = 0; to <= 80; to += 5)
      for (int po = 0; po <= 180; po += 10) dirs.push_back({{ti * kDeg, 0.0}, {to * kDeg, po * kDeg}});
  Measurements m;
  m.x.resize(static_cast<Eigen::Index>(dirs.size()));
  m.value.resize(m.x.size(), 1);
  for (Eigen::Index s = 0; s < m.x.size(); ++s) {
    m.x.set(s, dirs[s].first, dirs[s].second);
    const double c = std::clamp(hsh::ToCartesian(dirs[s].first).dot(hsh::ToCartesian(dirs[s].second)), -1.0, 1.0);
    m.value(s, 0) = 0.3 / hsh::kPi + 20 * std::exp(-std::pow(std::acos(c) / width, 2));
  }
  m.channels = {"value"};
  if (noise > 0) AddRelativeNoise(&m, noise, seed);
  return m;
}

bool InCosThetaOClass(const std::string& v) { return v == "divide-cos-theta-o" || v == "multiply-cos-theta-i"; }

// Prints what the issue-21 tests judge (the numbers docs/RECIPROCITY.md quotes).
void PrintReport(const char* label, const ReciprocityReport& r) {
  std::printf("%s: nrmse_full %.3f, violation %.4f, p %.3g; %ld pairs, median %.4f, mean oriented %.4f, p %.3g; %s\n",
              label, r.model.channels[0].nrmse_full, r.model.violation_l2, r.model.p_value, long(r.pairs.n_pairs),
              r.pairs.median, r.pairs.mean_oriented, r.pairs.p_value, r.diagnosis.verdict.c_str());
  for (const auto& v : r.diagnosis.variants)
    std::printf("  %-22s violation %.4f pairs median %.4f\n", v.name.c_str(), v.violation_l2, v.pairs.median);
}

TEST(Reciprocity, ModelTestValidityRule) {
  // The rule of reciprocity.h section 5 on hand-made test results: (a) misfit
  // and (b) less removed than left over make a channel unjudgeable.
  ModelTest t;
  t.df1 = 10;
  t.channels.resize(1);
  ModelTestChannel& ch = t.channels[0];
  // Unweighted: nrmse_full 20 % (> 10 %), violation_l2 7 %: RSS in units of ||y||^2.
  ch.nrmse_full = 0.2, ch.rss_full = 0.04, ch.rss_reciprocal = 0.04 + 0.0049, ch.violation_l2 = 0.07;
  ModelTestValidity v = JudgeModelTest(t);
  EXPECT_FALSE(v.valid) << v.reason;
  EXPECT_NE(v.reason.find("does not fit"), std::string::npos) << v.reason;
  EXPECT_NE(v.reason.find("20 %"), std::string::npos) << v.reason;  // names the number
  // The same misfit under a violation that dwarfs it (30 %): judged.
  ch.rss_reciprocal = 0.04 + 0.09, ch.violation_l2 = 0.3;
  EXPECT_TRUE(JudgeModelTest(t).valid);
  // A fit within 10 %: judged whatever the violation.
  ch.nrmse_full = 0.05, ch.rss_full = 0.0025, ch.rss_reciprocal = 0.0025 + 1e-6, ch.violation_l2 = 0.001;
  v = JudgeModelTest(t);
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_NE(v.reason.find("fits"), std::string::npos) << v.reason;
  // Weighted: the reduced chi-square decides, not the nrmse.
  t.weighted = true;
  ch.nrmse_full = 0.5, ch.reduced_chi2 = 1.2;
  EXPECT_TRUE(JudgeModelTest(t).valid);
  ch.nrmse_full = 0.01, ch.reduced_chi2 = 3.0;
  EXPECT_FALSE(JudgeModelTest(t).valid);
  // No complement function determined: no test.
  t.df1 = 0;
  EXPECT_FALSE(JudgeModelTest(t).valid);
}

TEST(Reciprocity, PairSignificanceSeesAOneSidedDifference) {
  // K pairs (a_k, b_k), a_k with theta_i < theta_o. Values 1 +- noise with a
  // one-sided offset: y_lo = 1.05 y_hi gives mean oriented difference +4.9 %
  // and a tiny p-value; offsets of alternating sign average out (the test's
  // stated blind spot) while the median |difference| still shows them.
  const int K = 40;
  hsh::DirectionPairs x(2 * K);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z(0.0, 0.005);
  Eigen::VectorXd one_sided(2 * K), alternating(2 * K), sigma = Eigen::VectorXd::Constant(2 * K, 0.005);
  std::vector<SwappedPair> pairs;
  for (int k = 0; k < K; ++k) {
    const hsh::Direction a{(10 + k) * kDeg, 0.0}, b{(60 + 0.5 * k) * kDeg, 0.1 * k};
    // Put the "hi" member (theta_i > theta_o) first for odd k: the orientation comes from the angles.
    const Eigen::Index lo = k % 2 ? 2 * k + 1 : 2 * k, hi = k % 2 ? 2 * k : 2 * k + 1;
    x.set(lo, a, b);
    x.set(hi, b, a);
    pairs.push_back({2 * k, 2 * k + 1});
    const double base = 1 + z(rng);
    one_sided[lo] = 1.05 * base + z(rng), one_sided[hi] = base;
    alternating[lo] = (k % 4 < 2 ? 1.05 : 1 / 1.05) * base + z(rng), alternating[hi] = base;
  }
  const PairTest s = SummarisePairs(pairs, x, one_sided);
  EXPECT_EQ(s.n_pairs, K);
  EXPECT_FALSE(s.weighted);
  EXPECT_NEAR(s.mean_oriented, 0.05 / 1.025, 0.005);  // noise 0.5 % per value, 40 pairs
  EXPECT_GT(s.t_statistic, 10);  // expected about 0.049 / (0.0087 / sqrt 40) = 36
  EXPECT_LT(s.p_value, 1e-10);
  const PairTest w = SummarisePairs(pairs, x, one_sided, sigma);  // in sigmas: 0.05 / (0.005 sqrt 2) = 7
  EXPECT_TRUE(w.weighted);
  // Per-pair noise of about 1.2 sigma, so the mean of 40 is within 0.2
  // (1 sd); 1.5 is far outside chance.
  EXPECT_NEAR(w.mean_oriented, 0.05 / (0.005 * std::sqrt(2.0)), 1.5);
  EXPECT_LT(w.p_value, 1e-10);
  // Alternating: the mean is noise (p well above 0.05 for this fixed seed,
  // where a one-sided 5 % gives 1e-10), the median still about 4.9 %.
  const PairTest alt = SummarisePairs(pairs, x, alternating);
  EXPECT_GT(alt.p_value, 0.05);
  EXPECT_NEAR(alt.median, 0.05 / 1.025, 0.01);
  // Fewer than kMinSignificancePairs pairs: no test.
  const PairTest few = SummarisePairs({pairs[0], pairs[1]}, x, one_sided);
  EXPECT_TRUE(std::isnan(few.p_value));
}

TEST(Reciprocity, SharpRetroLobeCosineMixupIsFoundFromPairs) {
  // The synthetic case: a sharp retro lobe (4 degrees) that no
  // order-6 basis follows, measured at three incidences, 1 % noise.
  const Measurements clean = RetroLobe(4 * kDeg, 0.01, 71);
  const ReciprocityReport r = MeasureReciprocity(clean, {});
  PrintReport("retro lobe as given", r);
  EXPECT_FALSE(r.validity.valid) << r.validity.reason;
  EXPECT_EQ(r.verdict_from, "pairs") << r.verdict;
  EXPECT_FALSE(r.non_reciprocal) << r.verdict;  // exact swaps, noise only (p-value seed-dependent; typical here)
  EXPECT_EQ(r.pairs.n_pairs, 3 * 19);           // 15-30, 15-60, 30-60 degrees at 19 azimuths
  ASSERT_TRUE(r.diagnosis.run);
  EXPECT_EQ(r.diagnosis.evidence, "pairs");
  EXPECT_FALSE(r.diagnosis.mixup_found) << r.diagnosis.verdict;
  // The injected mix-up: f cos theta_o stored as the BRDF.
  Measurements mixed = clean;
  ApplyCosineMixup(&mixed);
  const ReciprocityReport q = MeasureReciprocity(mixed, {});
  PrintReport("retro lobe mixed", q);
  EXPECT_FALSE(q.validity.valid) << q.validity.reason;
  EXPECT_EQ(q.verdict_from, "pairs");
  EXPECT_TRUE(q.non_reciprocal) << q.verdict;
  EXPECT_EQ(q.diagnosis.evidence, "pairs");
  EXPECT_TRUE(q.diagnosis.mixup_found) << q.diagnosis.verdict;
  EXPECT_TRUE(InCosThetaOClass(q.diagnosis.best)) << q.diagnosis.best;
  EXPECT_NE(q.diagnosis.verdict.find("cosine-weighted"), std::string::npos) << q.diagnosis.verdict;
  // Undoing it brings the pairs back to the noise of the clean data
  // (f cos theta_o / cos theta_o: equal to rounding).
  EXPECT_NEAR(q.diagnosis.variants[1].pairs.median, r.diagnosis.variants[0].pairs.median, 1e-9);
}

TEST(Reciprocity, HalfDiffModelTestMeasuresItsComplement) {
  // halfdiff-hsh as the model test's family: reciprocal data of its own
  // order 3 show no violation (rounding), and an added odd-q (complement)
  // function of known size is measured as that size exactly (uniform pairs
  // determine every function; no noise).
  const hsh::DirectionPairs x = testing::UniformPairs(3000, 81);
  const auto B = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 3);
  const auto A = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 3, hsh::Part::kComplement);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(B->size()), a = Eigen::VectorXd::Zero(A->size());
  b[0] = 1, b[1] = 0.2, b[B->size() - 1] = 0.1;
  a[0] = 0.05;
  const Eigen::VectorXd fb = B->Evaluate(x) * b, fa = A->Evaluate(x) * a;
  ReciprocityOptions o;
  o.family = hsh::Family::kHalfDiffHsh;
  o.order = 3;
  o.target = Target::kBrdf;  // the data are of order 3 in f itself
  o.diagnose = false;
  Measurements m;
  m.x = x;
  m.value = fb;
  m.channels = {"value"};
  const ReciprocityReport r0 = MeasureReciprocity(m, o);
  EXPECT_LT(r0.model.violation_l2, 1e-10);  // exact data: rounding only
  EXPECT_EQ(r0.model.rank_full, r0.model.n_reciprocal + r0.model.n_complement);
  m.value = fb + fa;
  const ReciprocityReport r1 = MeasureReciprocity(m, o);
  const double truth = fa.norm() / (fb + fa).norm();
  // Exact data: the full fit recovers the complement part A a to rounding.
  EXPECT_NEAR(r1.model.channels[0].violation_l2_complement, truth, 1e-9);
  // The random design is not swap-symmetric, so the reciprocal fit absorbs
  // the part of A a it can mimic on the samples and ||d|| <= ||A a||
  // (header comment); on 3000 uniform pairs that part is small (measured
  // 0.4 % of it), within 2 % here.
  EXPECT_LE(r1.model.violation_l2, truth + 1e-12);
  EXPECT_GT(r1.model.violation_l2, 0.98 * truth);
  EXPECT_GT(r1.model.violation_l2, 0.03);  // far beyond rounding: the odd-q complement is seen
  EXPECT_TRUE(r1.validity.valid) << r1.validity.reason;
  EXPECT_EQ(r1.verdict_from, "model");
}

TEST(Reciprocity, WarpedHalfDiffModelTestUsesTheWarpedBasisAndComplement) {
  // Data in the span of the theta_h-warped (gamma 0.5) halfdiff-hsh order 3
  // basis: the warped model test sees no violation (rounding), while the
  // unwarped one, whose span differs, cannot represent the data; an added
  // warped odd-q function is measured as its size (exact data, as above).
  const hsh::DirectionPairs x = testing::UniformPairs(3000, 82);
  const double gamma = 0.5;
  const auto B = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 3, hsh::Part::kReciprocal, gamma);
  const auto A = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 3, hsh::Part::kComplement, gamma);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(B->size()), a = Eigen::VectorXd::Zero(A->size());
  b[0] = 1, b[1] = 0.3, b[B->size() - 1] = 0.2;
  a[0] = 0.05;
  const Eigen::VectorXd fb = B->Evaluate(x) * b, fa = A->Evaluate(x) * a;
  ReciprocityOptions o;
  o.family = hsh::Family::kHalfDiffHsh;
  o.order = 3;
  o.theta_h_warp = gamma;
  o.target = Target::kBrdf;
  o.diagnose = false;
  Measurements m;
  m.x = x;
  m.value = fb;
  m.channels = {"value"};
  const ReciprocityReport warped = MeasureReciprocity(m, o);
  EXPECT_LT(warped.model.violation_l2, 1e-10);  // exact data: rounding only
  EXPECT_LT(warped.model.channels[0].nrmse_reciprocal, 1e-10);
  ReciprocityOptions plain = o;
  plain.theta_h_warp = 1.0;
  // The unwarped order-3 span misses the warped functions' theta_h shape:
  // a misfit far above the 1e-10 of rounding (asserted > 1e-4; printed).
  const double plain_misfit = MeasureReciprocity(m, plain).model.channels[0].nrmse_full;
  std::printf("unwarped model test on warped data: nrmse_full %.3g\n", plain_misfit);
  EXPECT_GT(plain_misfit, 1e-4);
  m.value = fb + fa;
  const ReciprocityReport r1 = MeasureReciprocity(m, o);
  EXPECT_NEAR(r1.model.channels[0].violation_l2_complement, fa.norm() / (fb + fa).norm(), 1e-9);
  // The warp is the family's: other families refuse it.
  ReciprocityOptions bad = o;
  bad.family = hsh::Family::kIsotropicHsh;
  EXPECT_FALSE(bad.Invalid().empty());
}

TEST(Reciprocity, RetroTapeAsGivenHasNoMixup) {
  if (!std::filesystem::exists(kRetroTape)) GTEST_SKIP() << "shared data absent: " << kRetroTape;
  const Measurements m = Import(kRetroTape);
  const ReciprocityReport r = MeasureReciprocity(m, {});
  PrintReport("3M tape", r);
  // The model leaves 70 % of the norm (docs/RECIPROCITY.md): it cannot judge.
  EXPECT_FALSE(r.validity.valid) << r.validity.reason;
  EXPECT_EQ(r.verdict_from, "pairs");
  EXPECT_EQ(r.diagnosis.evidence, "pairs");
  EXPECT_FALSE(r.diagnosis.mixup_found) << r.diagnosis.verdict;
  EXPECT_EQ(r.diagnosis.best, "as-is") << r.diagnosis.verdict;
  // The pairs agree to the measurement accuracy: median 2.2 % measured; 4 %
  // is twice that and far below the 46-51 % of every cosine variant.
  EXPECT_LT(r.pairs.median, 0.04);
}

TEST(Reciprocity, RetroTapeRelabelledMixupIsFound) {
  // The tape's stored values are f cos theta_o (ALTA INV_STERADIAN_COSINE_FACTOR);
  // relabelled as if that were f (the cosine not removed): the pairs jump to
  // tens of per cent and name the fix, while the model-based diagnosis,
  // swamped by misfit, cannot.
  if (!std::filesystem::exists(kRetroTape)) GTEST_SKIP() << "shared data absent: " << kRetroTape;
  Measurements m = Import(kRetroTape);
  ApplyCosineMixup(&m);
  const ReciprocityReport r = MeasureReciprocity(m, {});
  PrintReport("3M tape relabelled", r);
  EXPECT_FALSE(r.validity.valid) << r.validity.reason;
  EXPECT_GT(r.pairs.median, 0.1);  // tens of per cent (46 % measured; 2.2 % as given)
  EXPECT_TRUE(r.non_reciprocal) << r.verdict;
  EXPECT_EQ(r.diagnosis.evidence, "pairs");
  EXPECT_TRUE(r.diagnosis.mixup_found) << r.diagnosis.verdict;
  EXPECT_TRUE(InCosThetaOClass(r.diagnosis.best)) << r.diagnosis.best;
}

}  // namespace
}  // namespace hshfit
