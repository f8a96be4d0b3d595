// Zernike radial polynomials and the normalised polar parts Z_n^l on the
// hemisphere (zernike.h): closed forms, the factorial reference, the table
// layout and orthonormality of Kintner's recurrence to order 60.
#include "hsh/zernike.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hsh/direction.h"
#include "hsh/error.h"
#include "test_util.h"

namespace hsh {
namespace {

using test::SingleFunction;

std::vector<double> RhoGrid(int count) {
  std::vector<double> r(count);
  for (int k = 0; k < count; ++k) r[k] = double(k) / (count - 1);
  return r;
}

TEST(Zernike, EqualAreaMap) {
  for (double theta : {0.0, 0.4, 1.0, kPi / 2}) {
    const double rho = ZernikeRho(theta);
    // rho^2 = 1 - cos theta; a few eps from sin, cos and the products.
    EXPECT_NEAR(rho * rho, 1 - std::cos(theta), 4e-16) << "theta=" << theta;
  }
  EXPECT_NEAR(ZernikeRho(kPi / 2), 1.0, 2.3e-16);  // the horizon maps to the rim (1 ulp)
}

TEST(Zernike, ClosedFormsAtLowDegree) {
  for (double r : RhoGrid(11)) {
    SCOPED_TRACE("rho=" + std::to_string(r));
    const double r2 = r * r, tol = 8 * 2.2e-16;  // a few roundings of O(10) terms
    EXPECT_NEAR(ZernikeRadial(0, 0, r), 1.0, tol);
    EXPECT_NEAR(ZernikeRadial(1, 1, r), r, tol);
    EXPECT_NEAR(ZernikeRadial(2, 0, r), 2 * r2 - 1, tol);
    EXPECT_NEAR(ZernikeRadial(2, 2, r), r2, tol);
    EXPECT_NEAR(ZernikeRadial(3, 1, r), 3 * r2 * r - 2 * r, tol);
    EXPECT_NEAR(ZernikeRadial(4, 0, r), 6 * r2 * r2 - 6 * r2 + 1, tol);
    EXPECT_NEAR(ZernikeRadial(5, 1, r), (10 * r2 * r2 - 12 * r2 + 3) * r, tol);
  }
}

TEST(Zernike, UnitAtTheRimToOrder60) {
  for (int n = 0; n <= 60; ++n) {
    for (int l = n % 2; l <= n; l += 2) {
      // The recurrence accumulates ~n roundings of terms of size ~n^2.
      ASSERT_NEAR(ZernikeRadial(n, l, 1.0), 1.0, 1e-11) << "n=" << n << " l=" << l;
    }
  }
}

TEST(Zernike, RecurrenceMatchesReferenceToOrder12) {
  for (int n = 0; n <= 12; ++n) {
    for (int l = n % 2; l <= n; l += 2) {
      for (double r : RhoGrid(21)) {
        const double fast = ZernikeRadial(n, l, r), ref = ZernikeRadialReference(n, l, r);
        ASSERT_LE(std::abs(fast - ref) / std::max(1.0, std::abs(ref)), test::kReferenceTol)
            << "n=" << n << " l=" << l << " rho=" << r << " fast=" << fast << " ref=" << ref;
      }
    }
  }
}

TEST(Zernike, ReferenceLosesDigitsAtHighDegree) {
  // R_40^0 at rho = 0.9: the factorial sum cancels terms of size ~1e11 (in
  // long double), the recurrence agrees with R(1) = 1 and the norm tests.
  double worst = 0;
  for (double r : RhoGrid(41)) {
    worst = std::max(worst, std::abs(ZernikeRadialReference(40, 0, r) - ZernikeRadial(40, 0, r)));
  }
  EXPECT_GT(worst, 1e-10) << "n=40 l=0";
  test::RecordValue("reference_err_n40", worst);
}

TEST(Zernike, TableLayout) {
  int expected = 0;
  for (int n = 0; n <= 20; ++n) {
    for (int l = n % 2; l <= n; l += 2) {
      ASSERT_EQ(ZernikeRadialIndex(n, l), expected) << "n=" << n << " l=" << l;
      ++expected;
    }
    ASSERT_EQ(ZernikeRadialCount(n), expected) << "order " << n;
  }
}

TEST(Zernike, PolarBatchIsNormalisedRadial) {
  const int order = 9;
  const auto d = test::RandomDirections(17, 3);
  std::vector<double> theta;
  for (const auto& x : d) theta.push_back(x.theta);
  const int count = static_cast<int>(theta.size());
  std::vector<double> table(ZernikeRadialCount(order) * count);
  ZernikePolarBatch(order, theta.data(), count, table.data(), count);
  for (int n = 0; n <= order; ++n) {
    for (int l = n % 2; l <= n; l += 2) {
      for (int s = 0; s < count; ++s) {
        const double expected =
            std::sqrt((n + 1) / (2 * kPi)) * ZernikeRadial(n, l, ZernikeRho(theta[s]));
        // Same recurrence, scaled at a different step: a few eps.
        ASSERT_NEAR(table[ZernikeRadialIndex(n, l) * count + s], expected, 1e-14)
            << "n=" << n << " l=" << l << " theta=" << theta[s];
      }
    }
  }
}

TEST(Zernike, OrthonormalToOrder60) {
  for (int order : {30, 60}) {
    std::vector<SingleFunction> f;
    const auto d = test::PolarGramDeviation(true, order, order + 1, &f);
    EXPECT_LE(d.value, order <= 30 ? test::kSingleGramTol : test::kHighOrderNormTol)
        << "order " << order << " worst at (n,l)=(" << f[d.row].n << "," << f[d.row].m
        << ") x (" << f[d.col].n << "," << f[d.col].m << ")";
    test::RecordValue("max_abs_G_minus_I_order" + std::to_string(order), d.value);
  }
}

TEST(Zernike, RejectsInvalidDegrees) {
  EXPECT_THROW(ZernikeRadial(3, 0, 0.5), PreconditionError);  // n - l odd
  EXPECT_THROW(ZernikeRadial(2, 4, 0.5), PreconditionError);  // l > n
  EXPECT_THROW(ZernikeRadialReference(1, 0, 0.5), PreconditionError);
}

}  // namespace
}  // namespace hsh
