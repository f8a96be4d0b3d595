// Tests of fitter/src/synth/sampling.cpp: the portable random numbers,
// reproducibility by seed, moments of the random samplers, grid counts and
// holes, and option validation.
#include "hshfit/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "hsh/error.h"

namespace hshfit {
namespace {

using hsh::kPi;
constexpr double kDeg = kPi / 180;

// Every direction of a sample set is a valid CONVENTIONS 1 direction.
void ExpectValidDirections(const hsh::DirectionPairs& x, const std::string& what) {
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    for (double t : {x.theta_i[s], x.theta_o[s]}) {
      ASSERT_GE(t, 0.0) << what << " row " << s;
      ASSERT_LE(t, kPi / 2) << what << " row " << s;
    }
    for (double p : {x.phi_i[s], x.phi_o[s]}) {
      ASSERT_GE(p, 0.0) << what << " row " << s;
      ASSERT_LT(p, 2 * kPi) << what << " row " << s;
    }
  }
}

bool SameBits(const hsh::DirectionPairs& a, const hsh::DirectionPairs& b) {
  return a.size() == b.size() && a.theta_i == b.theta_i && a.phi_i == b.phi_i &&
         a.theta_o == b.theta_o && a.phi_o == b.phi_o;
}

TEST(Sampling, NamesRoundTrip) {
  for (Sampling s : AllSamplings()) EXPECT_EQ(SamplingFromString(ToString(s)), s);
  EXPECT_EQ(AllSamplings().size(), 7u);
  EXPECT_EQ(ToString(Sampling::kFewIncidence), "few-incidence");
  EXPECT_THROW(SamplingFromString("grid"), hsh::Error);
}

TEST(Rng, PortableEngineAndTransforms) {
  // The C++ standard fixes the 10000th output of a default-seeded
  // (5489) mt19937_64: the engine under Rng is the standard one.
  Rng rng(5489);
  std::uint64_t x = 0;
  for (int k = 0; k < 10000; ++k) x = rng.Bits();
  EXPECT_EQ(x, 9981545732273789042ull);
  // Uniform = top 53 bits of the first output (14514284786278117030) * 2^-53.
  EXPECT_EQ(Rng(5489).Uniform(), static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53);
  // Same seed, same stream; another seed, another stream.
  Rng a(3), b(3), c(4);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const double u = a.Normal();
    ASSERT_EQ(u, b.Normal());
    differs |= u != c.Normal();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, Moments) {
  const int n = 200000;
  Rng rng(11);
  double su = 0, su2 = 0, sz = 0, sz2 = 0, umin = 1, umax = 0;
  for (int k = 0; k < n; ++k) {
    const double u = rng.Uniform(), z = rng.Normal();
    su += u, su2 += u * u, sz += z, sz2 += z * z;
    umin = std::min(umin, u), umax = std::max(umax, u);
  }
  EXPECT_GE(umin, 0.0);
  EXPECT_LT(umax, 1.0);
  // 5 standard errors: mean of U(0,1) has sd sqrt(1/12/n) = 6.5e-4; of
  // N(0,1) sqrt(1/n) = 2.2e-3; the sample variance of N(0,1) sqrt(2/n) = 3.2e-3.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(su2 / n - (su / n) * (su / n), 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
  EXPECT_NEAR(sz / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sz2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  // Index stays in range and hits every value.
  std::set<std::uint64_t> seen;
  for (int k = 0; k < 1000; ++k) {
    const auto i = rng.Index(7);
    ASSERT_LT(i, 7u);
    seen.insert(i);
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(Sampling, RandomSamplersAreReproducibleBySeed) {
  for (Sampling s : AllSamplings()) {
    if (!UsesCount(s)) continue;
    SamplingOptions o;
    o.count = 500;
    o.seed = 99;
    const auto a = Sample(s, o), b = Sample(s, o);
    EXPECT_TRUE(SameBits(a, b)) << ToString(s);
    EXPECT_EQ(a.size(), 500) << ToString(s);
    ExpectValidDirections(a, ToString(s));
    o.seed = 100;
    EXPECT_FALSE(SameBits(a, Sample(s, o))) << ToString(s);
  }
}

// Means of cos theta, cos^2 theta and cos phi over both directions of n
// pairs (2n directions).
struct Moments {
  double cos_t = 0, cos2_t = 0, cos_p = 0;
};
Moments DirectionMoments(const hsh::DirectionPairs& x) {
  Moments m;
  for (Eigen::Index s = 0; s < x.size(); ++s)
    for (const auto& d : {x.in(s), x.out(s)}) {
      const double c = std::cos(d.theta);
      m.cos_t += c, m.cos2_t += c * c, m.cos_p += std::cos(d.phi);
    }
  const double n = 2.0 * x.size();
  m.cos_t /= n, m.cos2_t /= n, m.cos_p /= n;
  return m;
}

TEST(Sampling, UniformAndCosineMoments) {
  SamplingOptions o;
  o.count = 100000;
  const double n = 2.0 * o.count;  // directions
  // Uniform in solid angle: cos t ~ U(0, 1): mean 1/2 (sd 1/sqrt(12)), mean
  // of cos^2 = 1/3 (sd sqrt(1/5 - 1/9)); cos phi: mean 0, sd 1/sqrt(2).
  // Tolerances: 5 standard errors of the mean over n directions.
  const Moments u = DirectionMoments(Sample(Sampling::kUniform, o));
  EXPECT_NEAR(u.cos_t, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(u.cos2_t, 1.0 / 3, 5 * std::sqrt((1.0 / 5 - 1.0 / 9) / n));
  EXPECT_NEAR(u.cos_p, 0.0, 5 * std::sqrt(0.5 / n));
  // Cosine-weighted: density 2 c on c = cos t in [0, 1]: mean 2/3, E[c^2]
  // = 1/2, var(c) = 1/18, var(c^2) = 1/3 - 1/4.
  const Moments c = DirectionMoments(Sample(Sampling::kCosine, o));
  EXPECT_NEAR(c.cos_t, 2.0 / 3, 5 * std::sqrt(1.0 / 18 / n));
  EXPECT_NEAR(c.cos2_t, 0.5, 5 * std::sqrt((1.0 / 3 - 1.0 / 4) / n));
  EXPECT_NEAR(c.cos_p, 0.0, 5 * std::sqrt(0.5 / n));
}

TEST(Sampling, GonioAndInPlaneGrids) {
  SamplingOptions o;  // 6 incidences, 18 x 36 outgoing
  const auto g = Sample(Sampling::kGonio, o);
  EXPECT_EQ(g.size(), 6 * 18 * 36);
  ExpectValidDirections(g, "gonio");
  EXPECT_TRUE((g.phi_i.array() == 0).all());
  std::set<double> ti(g.theta_i.data(), g.theta_i.data() + g.size());
  std::set<double> to(g.theta_o.data(), g.theta_o.data() + g.size());
  std::set<double> po(g.phi_o.data(), g.phi_o.data() + g.size());
  EXPECT_EQ(ti, std::set<double>(o.theta_i.begin(), o.theta_i.end()));
  EXPECT_EQ(to.size(), 18u);
  EXPECT_EQ(po.size(), 36u);
  // theta_o midpoints: 2.5, 7.5, ..., 87.5 degrees (exact up to rounding of pi).
  EXPECT_NEAR(*to.begin(), 2.5 * kDeg, 1e-15);
  EXPECT_NEAR(*to.rbegin(), 87.5 * kDeg, 1e-15);
  o.theta_i = {0.1, 0.2};
  o.n_theta_o = 5;
  o.n_phi_o = 7;
  EXPECT_EQ(Sample(Sampling::kGonio, o).size(), 2 * 5 * 7);
  // Deterministic: the seed does not matter.
  SamplingOptions o2 = o;
  o2.seed = 12345;
  EXPECT_TRUE(SameBits(Sample(Sampling::kGonio, o), Sample(Sampling::kGonio, o2)));

  const auto p = Sample(Sampling::kInPlane, o);
  EXPECT_EQ(p.size(), 2 * 5 * 2);
  ExpectValidDirections(p, "inplane");
  for (Eigen::Index s = 0; s < p.size(); ++s)
    ASSERT_TRUE(p.phi_o[s] == 0.0 || p.phi_o[s] == kPi) << "row " << s;
}

TEST(Sampling, HolesAreRespected) {
  SamplingOptions o;
  o.max_theta = 50 * kDeg;
  o.hole_radius = 8 * kDeg;
  const auto full = Sample(Sampling::kGonio, o);
  const auto h = Sample(Sampling::kHoled, o);
  ExpectValidDirections(h, "holed");
  ASSERT_GT(h.size(), 0);
  int in_hole_full = 0;
  auto angle = [](const hsh::Direction& a, const hsh::Direction& b) {
    return std::acos(std::clamp(hsh::ToCartesian(a).dot(hsh::ToCartesian(b)), -1.0, 1.0));
  };
  for (Eigen::Index s = 0; s < full.size(); ++s)
    in_hole_full += angle(full.in(s), full.out(s)) < o.hole_radius && full.theta_i[s] <= o.max_theta &&
                    full.theta_o[s] <= o.max_theta;
  EXPECT_GT(in_hole_full, 0);  // the hole removes something on this grid
  int kept_expected = 0;
  for (Eigen::Index s = 0; s < full.size(); ++s)
    kept_expected += full.theta_i[s] <= o.max_theta && full.theta_o[s] <= o.max_theta;
  EXPECT_EQ(h.size(), kept_expected - in_hole_full);
  for (Eigen::Index s = 0; s < h.size(); ++s) {
    ASSERT_LE(h.theta_i[s], o.max_theta) << "row " << s;
    ASSERT_LE(h.theta_o[s], o.max_theta) << "row " << s;
    // acos near the hole radius is well conditioned; 1e-12 rad covers rounding.
    ASSERT_GE(angle(h.in(s), h.out(s)), o.hole_radius - 1e-12) << "row " << s;
  }
  // A hole swallowing everything is an error, not an empty set.
  o.theta_i = {0.0};
  o.hole_radius = kPi;
  EXPECT_THROW(Sample(Sampling::kHoled, o), hsh::Error);
}

TEST(Sampling, FewIncidence) {
  SamplingOptions o;
  o.count = 1000;
  const auto x = Sample(Sampling::kFewIncidence, o);
  ExpectValidDirections(x, "few-incidence");
  EXPECT_EQ(x.size(), 1000);
  int per[3] = {0, 0, 0};
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    ASSERT_EQ(x.phi_i[s], 0.0);
    const auto it = std::find(o.few_theta_i.begin(), o.few_theta_i.end(), x.theta_i[s]);
    ASSERT_NE(it, o.few_theta_i.end()) << "row " << s;
    ++per[it - o.few_theta_i.begin()];
  }
  // 1000 = 334 + 333 + 333 (the first gets the remainder).
  EXPECT_EQ(per[0], 334);
  EXPECT_EQ(per[1], 333);
  EXPECT_EQ(per[2], 333);
  EXPECT_NEAR(o.few_theta_i[2], 60 * kDeg, 1e-15);
}

TEST(Sampling, ScatteredIsClustered) {
  SamplingOptions o;
  o.count = 20000;
  const auto x = Sample(Sampling::kScattered, o);
  ExpectValidDirections(x, "scattered");
  // Histogram of cos t_i in 10 bins: uniform sampling gives ~Poisson counts
  // (chi^2 with 9 dof, 99.9 % quantile 27.9); 12 clusters of 10 degrees
  // concentrate the mass, so chi^2 is far larger (measured 1727 for seed 1,
  // asserted > 10 times the quantile).
  int bins[10] = {};
  for (Eigen::Index s = 0; s < x.size(); ++s) ++bins[std::min(9, static_cast<int>(10 * std::cos(x.theta_i[s])))];
  const double expected = o.count / 10.0;
  double chi2 = 0;
  for (int b : bins) chi2 += (b - expected) * (b - expected) / expected;
  EXPECT_GT(chi2, 10 * 27.9);
  // The same test passes for uniform sampling (sanity of the statistic).
  const auto u = Sample(Sampling::kUniform, o);
  int ub[10] = {};
  for (Eigen::Index s = 0; s < u.size(); ++s) ++ub[std::min(9, static_cast<int>(10 * std::cos(u.theta_i[s])))];
  double uchi2 = 0;
  for (int b : ub) uchi2 += (b - expected) * (b - expected) / expected;
  EXPECT_LT(uchi2, 27.9);
}

TEST(Sampling, InvalidOptionsThrow) {
  SamplingOptions o;
  o.count = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(Sampling::kUniform, &why));
  EXPECT_NE(why.find(">= 1"), std::string::npos) << why;
  EXPECT_THROW(Sample(Sampling::kUniform, o), hsh::Error);
  EXPECT_TRUE(o.IsValid(Sampling::kGonio, &why));  // grids ignore count
  o = SamplingOptions();
  o.theta_i = {0.1, 2.0};
  EXPECT_THROW(Sample(Sampling::kGonio, o), hsh::Error);
  o = SamplingOptions();
  o.n_theta_o = 0;
  EXPECT_THROW(Sample(Sampling::kInPlane, o), hsh::Error);
  o = SamplingOptions();
  o.few_theta_i = {};
  EXPECT_THROW(Sample(Sampling::kFewIncidence, o), hsh::Error);
  o = SamplingOptions();
  o.cluster_radius = 0;
  EXPECT_THROW(Sample(Sampling::kScattered, o), hsh::Error);
  o = SamplingOptions();
  o.max_theta = 0;
  EXPECT_THROW(Sample(Sampling::kHoled, o), hsh::Error);
}

}  // namespace
}  // namespace hshfit
