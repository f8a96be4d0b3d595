// The polar part T_n^m of the hemispherical harmonics (legendre.h): closed
// forms, Boost.Math as an independent oracle, the slow factorial reference,
// and orthonormality of the recurrence up to kMaxOrder.
#include "hsh/legendre.h"

#include <gtest/gtest.h>

#include <boost/math/special_functions/factorials.hpp>
#include <boost/math/special_functions/legendre.hpp>
#include <cmath>
#include <vector>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "test_util.h"

namespace hsh {
namespace {

using test::SingleFunction;

// Polar angles covering the hemisphere, both edges included.
std::vector<double> ThetaGrid(int count) {
  std::vector<double> t(count);
  for (int k = 0; k < count; ++k) t[k] = 0.5 * kPi * k / (count - 1);
  return t;
}

// Points given by an exact x = 2 cos(theta) - 1 on a dyadic grid in (-1, 1]
// and theta = acos((x + 1) / 2): oracles written in x (Boost, sqrt(1 - x^2))
// then see no rounding of x, which near x = +-1 changes sqrt(1 - x^2) by far
// more than the evaluators' own error. x = -1 is left out: no double theta
// has cos(theta) = 0 (the horizon is tested by AccurateAtThePoleAndTheHorizon).
struct XPoint {
  double x, theta;
};
std::vector<XPoint> XGrid(int intervals) {
  std::vector<XPoint> g;
  for (int k = 1; k <= intervals; ++k) {
    const double x = -1.0 + 2.0 * k / intervals;  // exact for power-of-two intervals
    g.push_back({x, std::acos(0.5 * (x + 1))});
  }
  return g;
}

// T_n^m from Boost: boost's legendre_p(n, m, x) carries the Condon-Shortley
// phase (-1)^m, which our convention drops; N_n^m by factorials (n <= 20, so
// (n + m)! <= 40! is exact enough in double).
double BoostT(int n, int m, double x) {
  const double p = boost::math::legendre_p(n, m, x) * (m % 2 ? -1.0 : 1.0);
  const double norm = std::sqrt((2 * n + 1) * boost::math::factorial<double>(n - m) /
                                (2 * kPi * boost::math::factorial<double>(n + m)));
  return norm * p;
}

TEST(HemisphericalLegendre, ClosedFormsAtLowDegree) {
  for (const XPoint& p : XGrid(16)) {
    const double x = p.x, theta = p.theta, s = std::sqrt(1 - x * x);
    SCOPED_TRACE("x=" + std::to_string(x) + " theta=" + std::to_string(theta));
    // 4 eps: one cos, one sqrt and two products separate the two sides.
    const double tol = 4 * 2.2e-16;
    EXPECT_NEAR(HemisphericalLegendre(0, 0, theta), 1 / std::sqrt(2 * kPi), tol);
    EXPECT_NEAR(HemisphericalLegendre(1, 0, theta), std::sqrt(3 / (2 * kPi)) * x, tol);
    // No Condon-Shortley phase: P_1^1(x) = +sqrt(1 - x^2).
    EXPECT_NEAR(HemisphericalLegendre(1, 1, theta), std::sqrt(3 / (4 * kPi)) * s, tol);
    EXPECT_GE(HemisphericalLegendre(1, 1, theta), 0.0);
    EXPECT_NEAR(HemisphericalLegendre(2, 2, theta), std::sqrt(15 / (16 * kPi)) * s * s, tol);
  }
}

// s = sqrt(1 - x^2) with x = 2 cos(theta) - 1 cancels catastrophically next
// to the horizon (x -> -1) and the pole (x -> 1) if computed from x; the odd-m
// functions carry it as a factor. Exact identity: 1 - x^2 = 8 cos(theta)
// sin^2(theta / 2), evaluated here in long double.
TEST(HemisphericalLegendre, AccurateAtThePoleAndTheHorizon) {
  for (double theta : {kPi / 2, kPi / 2 - 1e-12, kPi / 2 - 1e-8, kPi / 2 - 1e-4, 1e-4, 1e-6, 1e-9}) {
    const long double t = theta;
    const long double s = 2 * std::sqrt(2 * std::cos(t)) * std::sin(t / 2);
    const long double x = 2 * std::cos(t) - 1;
    const double t11 = static_cast<double>(std::sqrt(3 / (4 * static_cast<long double>(kPi))) * s);
    const double t21 = static_cast<double>(std::sqrt(15 / (4 * static_cast<long double>(kPi))) * x * s);
    // Relative: a few eps of cos, sin and sqrt.
    EXPECT_NEAR(HemisphericalLegendre(1, 1, theta) / t11, 1.0, 1e-14) << "theta=" << theta;
    EXPECT_NEAR(HemisphericalLegendre(2, 1, theta) / t21, 1.0, 1e-14) << "theta=" << theta;
    EXPECT_NEAR(HemisphericalLegendreReference(1, 1, theta) / t11, 1.0, 1e-14) << "theta=" << theta;
  }
}

TEST(HemisphericalLegendre, AgreesWithBoostToDegree20) {
  const auto grid = XGrid(64);
  double worst = 0;
  for (int n = 0; n <= 20; ++n) {
    for (int m = 0; m <= n; ++m) {
      for (const XPoint& p : grid) {
        const double ours = HemisphericalLegendre(n, m, p.theta), ref = BoostT(n, m, p.x);
        const double err = std::abs(ours - ref) / std::max(1.0, std::abs(ref));
        worst = std::max(worst, err);
        ASSERT_LE(err, test::kBoostTol) << "n=" << n << " m=" << m << " theta=" << p.theta
                                        << " ours=" << ours << " boost=" << ref;
      }
    }
  }
  test::RecordValue("max_rel_err_vs_boost", worst);
}

TEST(HemisphericalLegendre, BatchMatchesSingleAndReference) {
  const int order = 10;
  const auto grid = ThetaGrid(29);
  std::vector<double> table(LegendreCount(order) * grid.size());
  HemisphericalLegendreBatch(order, grid.data(), grid.size(), table.data(), grid.size());
  for (int n = 0; n <= order; ++n) {
    for (int m = 0; m <= n; ++m) {
      for (size_t s = 0; s < grid.size(); ++s) {
        const double batch = table[LegendreIndex(n, m) * grid.size() + s];
        const double ref = HemisphericalLegendreReference(n, m, grid[s]);
        EXPECT_EQ(batch, HemisphericalLegendre(n, m, grid[s])) << "n=" << n << " m=" << m;
        ASSERT_LE(std::abs(batch - ref) / std::max(1.0, std::abs(ref)), test::kReferenceTol)
            << "n=" << n << " m=" << m << " theta=" << grid[s] << " fast=" << batch
            << " reference=" << ref;
      }
    }
  }
}

// The recurrence is orthonormal (per m) to kMaxOrder by an exact rule.
TEST(HemisphericalLegendre, OrthonormalToMaxOrder) {
  for (int order : {30, 60, kMaxOrder}) {
    std::vector<SingleFunction> f;
    const auto d = test::PolarGramDeviation(false, order, order + 1, &f);
    EXPECT_LE(d.value, order <= 30 ? test::kSingleGramTol : test::kHighOrderNormTol)
        << "order " << order << " worst at (n,m)=(" << f[d.row].n << "," << f[d.row].m
        << ") x (" << f[d.col].n << "," << f[d.col].m << ")";
  }
}

// The factorial formula loses digits at n = 40 (its norm is far from 1), while
// the recurrence at the same nodes keeps it to ~1e-14.
TEST(HemisphericalLegendre, ReferenceLosesDigitsAtHighDegreeRecurrenceDoesNot) {
  const int n = 40;
  std::vector<double> mu, w;
  GaussLegendre(n + 1, 0.0, 1.0, &mu, &w);
  double worst_ref = 0, worst_fast = 0;
  for (int m : {0, 10, 20, 30}) {
    double norm_ref = 0, norm_fast = 0;
    for (size_t t = 0; t < mu.size(); ++t) {
      const double theta = std::acos(mu[t]);
      norm_ref += 2 * kPi * w[t] * std::pow(HemisphericalLegendreReference(n, m, theta), 2);
      norm_fast += 2 * kPi * w[t] * std::pow(HemisphericalLegendre(n, m, theta), 2);
    }
    worst_ref = std::max(worst_ref, std::abs(norm_ref - 1));
    worst_fast = std::max(worst_fast, std::abs(norm_fast - 1));
  }
  // Measured 5.5e-8 (the long double sums cancel terms ~1e11 times larger
  // than the result), against ~1e-14 for the recurrence: the factorial
  // formula is a low-order oracle only.
  EXPECT_GT(worst_ref, 1e-8) << "n=" << n;
  EXPECT_GT(worst_ref, 1e4 * worst_fast) << "n=" << n;
  EXPECT_LE(worst_fast, test::kSingleGramTol) << "n=" << n;
  test::RecordValue("reference_norm_err_n40", worst_ref);
}

TEST(HemisphericalLegendre, RejectsInvalidDegrees) {
  EXPECT_THROW(HemisphericalLegendre(1, 2, 0.3), PreconditionError);
  EXPECT_THROW(HemisphericalLegendre(2, -1, 0.3), PreconditionError);
  EXPECT_THROW(HemisphericalLegendreReference(1, 2, 0.3), PreconditionError);
  double out[3];
  const double theta[1] = {0.1};
  EXPECT_THROW(HemisphericalLegendreBatch(1, theta, 2, out, 1), PreconditionError);  // ld < count
}

}  // namespace
}  // namespace hsh
