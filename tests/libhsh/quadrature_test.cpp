// Quadrature rules (quadrature.h): Gauss-Legendre exactness, hemisphere and
// Omega x Omega weights, and exactness of ExactHemisphereQuadrature.
#include "hsh/quadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hsh/error.h"
#include "test_util.h"

namespace hsh {
namespace {

// Rounding of sums of O(n) terms of size O(1): a few hundred eps.
constexpr double kRuleTol = 1e-13;

TEST(GaussLegendre, ExactForPolynomialsOfDegree2nMinus1) {
  for (int n : {1, 2, 3, 5, 8, 17, 64, 201}) {
    std::vector<double> x, w;
    GaussLegendre(n, 0.0, 2.0, &x, &w);
    ASSERT_EQ(x.size(), size_t(n));
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(x[i] > 0 && x[i] < 2 && w[i] > 0) << "n=" << n << " node " << i;
      if (i) {
        ASSERT_LT(x[i - 1], x[i]) << "n=" << n << " nodes unsorted at " << i;
      }
    }
    // int_0^2 (x - 1)^k dx = 2/(k+1) for k even, 0 for k odd.
    for (int k = 0; k <= std::min(2 * n - 1, 40); ++k) {
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += w[i] * std::pow(x[i] - 1, k);
      const double exact = k % 2 ? 0.0 : 2.0 / (k + 1);
      ASSERT_NEAR(sum, exact, kRuleTol) << "n=" << n << " degree " << k;
    }
  }
  std::vector<double> x, w;
  EXPECT_THROW(GaussLegendre(0, 0.0, 1.0, &x, &w), PreconditionError);
}

TEST(HemisphereQuadrature, WeightsAndMoments) {
  for (int order : {0, 1, 4, 8, 30}) {
    const auto q = ExactHemisphereQuadrature(order);
    ASSERT_EQ(q.directions.size(), size_t(q.weights.size()));
    EXPECT_NEAR(q.weights.sum(), 2 * kPi, kRuleTol) << "order " << order;
    for (const auto& d : q.directions) {
      ASSERT_TRUE(d.theta >= 0 && d.theta <= kPi / 2 && d.phi >= 0 && d.phi < 2 * kPi)
          << "order " << order << " node " << test::Str(d);
    }
    // int cos^k(theta) cos^2(j phi) d omega = 2 pi/(k+1) * (pi or 2 pi), for
    // the polynomial degrees k <= 2 order and azimuths j <= order it claims.
    for (int k = 0; k <= 2 * order; ++k) {
      for (int j = 0; j <= order; ++j) {
        double sum = 0;
        for (size_t s = 0; s < q.directions.size(); ++s) {
          const auto& d = q.directions[s];
          sum += q.weights[s] * std::pow(std::cos(d.theta), k) * std::pow(std::cos(j * d.phi), 2);
        }
        const double exact = (j == 0 ? 2 * kPi : kPi) / (k + 1);
        ASSERT_NEAR(sum, exact, kRuleTol) << "order " << order << " cos^" << k << " j=" << j;
      }
    }
  }
}

TEST(PairQuadrature, TensorProductOfHemisphereRules) {
  const auto in = MakeHemisphereQuadrature(3, 4), out = MakeHemisphereQuadrature(2, 5);
  const auto q = MakePairQuadrature(in, out);
  ASSERT_EQ(q.pairs.size(), 12 * 10);
  EXPECT_NEAR(q.weights.sum(), 4 * kPi * kPi, kRuleTol);
  // Row k = i * |out| + o.
  const Eigen::Index k = 7 * 10 + 3;
  EXPECT_EQ(q.pairs.in(k).theta, in.directions[7].theta);
  EXPECT_EQ(q.pairs.out(k).phi, out.directions[3].phi);
  EXPECT_EQ(q.weights[k], in.weights[7] * out.weights[3]);
}

}  // namespace
}  // namespace hsh
