// The anisotropy test (halfdiff-hsh with and without phi_h harmonics, anisotropy.h).
#include "hshfit/anisotropy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/corruption.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

Measurements Synth(const std::string& model, Sampling sampling, int n, std::uint64_t seed, double noise) {
  const auto brdf = MakeAnalyticBrdf(model, {});
  SamplingOptions so;
  so.count = n;
  so.seed = seed;
  Measurements m;
  m.x = Sample(sampling, so);
  m.value = brdf->Evaluate(m.x);
  m.channels = {"value"};
  if (noise > 0) AddRelativeNoise(&m, noise, seed + 100);
  return m;
}

TEST(AnisotropyTest, AnisotropicCookTorranceIsAnisotropic) {
  const AnisotropyTest t = TestAnisotropy(Synth("cook-torrance-aniso", Sampling::kUniform, 4000, 1, 0.01));
  EXPECT_TRUE(t.determined) << t.reason;
  EXPECT_TRUE(t.anisotropic) << t.reason;
  // m_x 0.2 vs m_y 0.4 is a strong anisotropy: the phi_h harmonics predict
  // held-out samples much better (a gain far above the 5 % effect size).
  EXPECT_LT(t.cv_p_value, 1e-3) << t.reason;
  EXPECT_GT(t.cv_gain, 0.2) << t.reason;
  // The in-sample F test of the same block is reported too (descriptive
  // only); for an effect this strong it must reject at any usual level.
  EXPECT_LT(t.p_value, 1e-6) << t.reason;
  EXPECT_GT(t.f_statistic, 1.0) << t.reason;
  // The default largest order, 5: halfdiff-hsh has 72 functions, 12 of them
  // with p <= 1, times 2 harmonics x (cos, sin): 72 + 48 = 120 <= 4000 / 10.
  EXPECT_EQ(t.order, 5);
  EXPECT_EQ(t.n_isotropic, 72);
  EXPECT_EQ(t.n_anisotropic, 120);
}

TEST(AnisotropyTest, IsotropicCookTorranceIsIsotropic) {
  const AnisotropyTest t = TestAnisotropy(Synth("cook-torrance", Sampling::kUniform, 3000, 2, 0.01));
  EXPECT_TRUE(t.determined) << t.reason;
  EXPECT_FALSE(t.anisotropic) << t.reason;
  // Held out, the phi_h harmonics only add variance: no gain, and a
  // paired p-value far from the 0.01 level.
  EXPECT_LT(t.cv_gain, 0.0) << t.reason;
  EXPECT_GT(t.cv_p_value, 0.1) << t.reason;
}

TEST(AnisotropyTest, SingleIncidenceAzimuthIsUndetermined) {
  // The gonio grid measures every incidence at phi_i = 0: isotropy cannot
  // be tested, whatever the BRDF.
  const AnisotropyTest t = TestAnisotropy(Synth("cook-torrance-aniso", Sampling::kGonio, 0, 3, 0.01));
  EXPECT_FALSE(t.determined);
  EXPECT_FALSE(t.anisotropic);
  EXPECT_EQ(t.azimuth_spread, 0.0);  // phi_i = 0 exactly
  EXPECT_TRUE(std::isnan(t.p_value));
  EXPECT_NE(t.reason.find("undetermined"), std::string::npos) << t.reason;
}

TEST(AnisotropyTest, TooFewSamplesThrow) {
  // Order 1 has 4 + 4 x 4 = 20 functions: 50 samples are below 10 per function.
  EXPECT_THROW(TestAnisotropy(Synth("cook-torrance", Sampling::kUniform, 50, 4, 0.0)), hsh::Error);
}

}  // namespace
}  // namespace hshfit
