// Tests of fitter/src/synth/corruption.cpp: relative noise statistics, outliers,
// the exact size of the injected non-reciprocity, the cosine mix-up.
#include "hshfit/corruption.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "hsh/error.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/sampling.h"

namespace hshfit {
namespace {

hsh::DirectionPairs Pairs(Sampling s, int count = 5000) {
  SamplingOptions o;
  o.count = count;
  o.seed = 5;
  return Sample(s, o);
}

TEST(Corruption, RelativeNoiseHasTheRequestedStd) {
  const int n = 100000;
  const double sigma = 0.03;
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(n, 0.1, 50.0);
  Eigen::VectorXd v = f;
  AddRelativeNoise(&v, sigma, 17);
  const Eigen::ArrayXd z = (v.array() / f.array() - 1) / sigma;  // should be N(0, 1)
  const double mean = z.mean(), var = (z - mean).square().sum() / (n - 1);
  // 5 standard errors: mean sd 1/sqrt(n) = 3.2e-3, sample std sd
  // 1/sqrt(2n) = 2.2e-3.
  EXPECT_NEAR(mean, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var), 1.0, 5 / std::sqrt(2.0 * n));
  // Reproducible by seed, different for another seed, identity for sigma 0.
  Eigen::VectorXd w = f;
  AddRelativeNoise(&w, sigma, 17);
  EXPECT_EQ(v, w);
  w = f;
  AddRelativeNoise(&w, sigma, 18);
  EXPECT_NE(v, w);
  w = f;
  AddRelativeNoise(&w, 0.0, 17);
  EXPECT_EQ(w, f);
}

TEST(Corruption, RelativeNoiseOnMeasurements) {
  Measurements m;
  m.x = Pairs(Sampling::kUniform, 100);
  m.value = Eigen::MatrixXd::Ones(100, 2);
  m.channels = {"R", "G"};
  Measurements n = m;
  AddRelativeNoise(&n, 0.1, 3);
  // Channel 0 takes the same draws as the vector form with the same seed.
  Eigen::VectorXd v = Eigen::VectorXd::Ones(100);
  AddRelativeNoise(&v, 0.1, 3);
  EXPECT_EQ(Eigen::VectorXd(n.value.col(0)), v);
  EXPECT_NE(n.value.col(0), n.value.col(1));  // independent draws per channel
}

TEST(Corruption, Outliers) {
  const int n = 1000;
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  Eigen::VectorXd v = f;
  const auto rows = AddOutliers(&v, 0.05, 10.0, 9);
  EXPECT_EQ(rows.size(), 50u);  // exactly round(0.05 * 1000)
  EXPECT_TRUE(std::is_sorted(rows.begin(), rows.end()));
  EXPECT_EQ(std::set<Eigen::Index>(rows.begin(), rows.end()).size(), rows.size());
  std::set<Eigen::Index> chosen(rows.begin(), rows.end());
  for (Eigen::Index s = 0; s < n; ++s) {
    // factor 10 times the value (exact: one multiplication).
    ASSERT_EQ(v[s], chosen.count(s) ? 10.0 * f[s] : f[s]) << "row " << s;
  }
  Eigen::VectorXd w = f;
  EXPECT_EQ(AddOutliers(&w, 0.05, 10.0, 9), rows);  // reproducible
  w = f;
  EXPECT_NE(AddOutliers(&w, 0.05, 10.0, 10), rows);
  w = f;
  EXPECT_TRUE(AddOutliers(&w, 0.0, 10.0, 9).empty());
  EXPECT_EQ(AddOutliers(&w, 1.0, 1.0, 9).size(), static_cast<size_t>(n));
  // The Measurements form scales whole rows.
  Measurements m;
  m.x = Pairs(Sampling::kUniform, n);
  m.value = Eigen::MatrixXd::Ones(n, 2);
  m.channels = {"a", "b"};
  const auto mr = AddOutliers(&m, 0.05, 0.0, 9);
  EXPECT_EQ(mr, rows);
  EXPECT_DOUBLE_EQ(m.value.sum(), 2.0 * (n - 50));
}

// ||f'_anti|| / ||f'|| over the samples, with f' at the swapped geometry
// computed independently: f'(b, a) = f(b, a) + c g(b, a), f and g
// evaluated analytically at the swapped pairs.
double Violation(const AnalyticBrdf& brdf, const hsh::DirectionPairs& x, double eps, double* c) {
  const Eigen::VectorXd f = brdf.Evaluate(x);
  const Eigen::VectorXd fp = AddNonReciprocity(f, x, eps, c);
  const hsh::DirectionPairs sw = x.Swapped();
  const Eigen::VectorXd f_sw = brdf.Evaluate(sw);
  const Eigen::VectorXd fp_sw = f_sw + *c * AntisymmetricDirection(f_sw, sw);
  return (0.5 * (fp - fp_sw)).norm() / fp.norm();
}

TEST(Corruption, NonReciprocityHasTheRequestedViolation) {
  const auto ct = MakeAnalyticBrdf(BrdfModel::kCookTorrance);
  const auto on = MakeAnalyticBrdf(BrdfModel::kOrenNayar);
  // The uniform set (where <f, g> ~ 0 by symmetry) and the gonio grid (where
  // it is not: the set is not closed under the swap).
  for (Sampling s : {Sampling::kUniform, Sampling::kGonio}) {
    const hsh::DirectionPairs x = Pairs(s);
    for (const AnalyticBrdf* brdf : {ct.get(), on.get()}) {
      // g is exactly antisymmetric for a reciprocal f (which is bit-exact).
      const Eigen::VectorXd f = brdf->Evaluate(x), f_sw = brdf->Evaluate(x.Swapped());
      EXPECT_EQ(AntisymmetricDirection(f, x), -AntisymmetricDirection(f_sw, x.Swapped()));
      for (double eps : {0.0, 1e-3, 0.01, 0.1, 0.5}) {
        double c = -1;
        const double v = Violation(*brdf, x, eps, &c);
        // Exact up to the rounding of sums over 5000 samples and of the
        // quadratic's root: ~1e-15 relative; 1e-12 relative (+1e-15
        // absolute for eps = 0) with margin.
        EXPECT_NEAR(v, eps, 1e-12 * eps + 1e-15) << brdf->name() << " " << ToString(s);
        EXPECT_GE(c, 0.0);
        if (eps == 0) {
          EXPECT_EQ(c, 0.0);
        }
      }
    }
  }
  // No antisymmetric part exists on a set with t_i = t_o everywhere.
  hsh::DirectionPairs retro(3);
  for (int k = 0; k < 3; ++k) retro.set(k, {0.3 * k, 0}, {0.3 * k, 1});
  EXPECT_THROW(AddNonReciprocity(ct->Evaluate(retro), retro, 0.1), hsh::Error);
  EXPECT_NO_THROW(AddNonReciprocity(ct->Evaluate(retro), retro, 0.0));
}

TEST(Corruption, CosineMixup) {
  const hsh::DirectionPairs x = Pairs(Sampling::kUniform, 1000);
  const auto brdf = MakeAnalyticBrdf(BrdfModel::kCookTorrance);
  Eigen::VectorXd v = brdf->Evaluate(x);
  ApplyCosineMixup(&v, x);
  for (Eigen::Index s = 0; s < x.size(); ++s)
    ASSERT_EQ(v[s], brdf->Evaluate(x.in(s), x.out(s)) * std::cos(x.theta_o[s])) << "row " << s;
  Measurements m;
  m.x = x;
  m.value = brdf->Evaluate(x);
  m.channels = {"value"};
  ApplyCosineMixup(&m);
  EXPECT_EQ(Eigen::VectorXd(m.value.col(0)), v);
  EXPECT_EQ(m.quantity, Quantity::kBrdf);  // still labelled brdf: the mix-up
}

}  // namespace
}  // namespace hshfit
