#include "hsh/legendre.h"

#include <cmath>
#include <cstddef>
#include <vector>

#include "hsh/direction.h"
#include "hsh/error.h"

namespace hsh {
namespace {

constexpr double kInvSqrt2Pi = 0.39894228040143267794;  // 1 / sqrt(2 pi)

// Recurrence coefficients for one order, cached by the caller's loop.
struct LegendreCoefficients {
  explicit LegendreCoefficients(int order) : order(order) {
    const int n_pairs = LegendreCount(order);
    a.assign(n_pairs, 0.0);
    b.assign(n_pairs, 0.0);
    for (int m = 0; m <= order; ++m) {
      for (int n = m + 2; n <= order; ++n) {
        const double nn = n, mm = m;
        a[LegendreIndex(n, m)] = std::sqrt((4 * nn * nn - 1) / (nn * nn - mm * mm));
        b[LegendreIndex(n, m)] =
            std::sqrt(((nn - 1) * (nn - 1) - mm * mm) / (4 * (nn - 1) * (nn - 1) - 1));
      }
    }
  }
  int order;
  std::vector<double> a, b;
};

// s = sqrt(1 - x^2) for x = 2 cos(theta) - 1, through the exact identity
// 1 - x^2 = (1 + x)(1 - x) = 8 cos(theta) sin^2(theta / 2). Computed from x,
// 1 -+ x cancel next to the pole and the horizon (x -> +-1): at theta = pi/2
// s lost 5% of its value, at theta = 1e-9 it became 0.
template <typename Real>
Real HemisphereSine(Real cos_theta, Real theta) {
  using std::abs;
  using std::sin;
  using std::sqrt;
  const Real c = cos_theta > 0 ? cos_theta : Real(0);  // theta <= pi/2 + tolerance
  return 2 * sqrt(2 * c) * abs(sin(theta / 2));
}

}  // namespace

void HemisphericalLegendreBatch(int order, const double* theta, int count, double* out, int ld) {
  HSH_CHECK(order >= 0, "order must be >= 0");
  HSH_CHECK(ld >= count, "leading dimension must be >= count");
  thread_local LegendreCoefficients coef(0);
  if (coef.order != order) coef = LegendreCoefficients(order);
  // x and s per sample, kept in the output's (0,0) and a scratch row.
  thread_local std::vector<double> xs, ss;
  xs.resize(count);
  ss.resize(count);
  for (int s = 0; s < count; ++s) {
    const double c = std::cos(theta[s]);
    xs[s] = 2.0 * c - 1.0;
    ss[s] = HemisphereSine(c, theta[s]);
  }
  const double* x = xs.data();
  const double* sn = ss.data();
  // Row k of the output; in ptrdiff_t, since k * ld exceeds INT_MAX for
  // order 100 (5151 rows) beyond ~417000 samples.
  const auto row = [out, ld](int k) { return out + static_cast<std::ptrdiff_t>(k) * ld; };
  double* p00 = row(LegendreIndex(0, 0));
  for (int s = 0; s < count; ++s) p00[s] = 1.0;
  for (int m = 0; m <= order; ++m) {
    double* pmm = row(LegendreIndex(m, m));
    if (m > 0) {
      const double* prev = row(LegendreIndex(m - 1, m - 1));
      const double f = std::sqrt((2.0 * m + 1.0) / (2.0 * m));
      for (int s = 0; s < count; ++s) pmm[s] = f * sn[s] * prev[s];
    }
    if (m + 1 <= order) {
      double* p1 = row(LegendreIndex(m + 1, m));
      const double f = std::sqrt(2.0 * m + 3.0);
      for (int s = 0; s < count; ++s) p1[s] = f * x[s] * pmm[s];
    }
    for (int n = m + 2; n <= order; ++n) {
      const double a = coef.a[LegendreIndex(n, m)], b = coef.b[LegendreIndex(n, m)];
      const double* q1 = row(LegendreIndex(n - 1, m));
      const double* q2 = row(LegendreIndex(n - 2, m));
      double* qn = row(LegendreIndex(n, m));
      for (int s = 0; s < count; ++s) qn[s] = a * (x[s] * q1[s] - b * q2[s]);
    }
  }
  // Q -> T = Q / sqrt(2 pi).
  const int total = LegendreCount(order);
  for (int k = 0; k < total; ++k) {
    double* r = row(k);
    for (int s = 0; s < count; ++s) r[s] *= kInvSqrt2Pi;
  }
}

double HemisphericalLegendre(int n, int m, double theta) {
  HSH_CHECK(0 <= m && m <= n, "need 0 <= m <= n");
  std::vector<double> table(LegendreCount(n));
  HemisphericalLegendreBatch(n, &theta, 1, table.data(), 1);
  return table[LegendreIndex(n, m)];
}

double HemisphericalLegendreReference(int n, int m, double theta) {
  HSH_CHECK(0 <= m && m <= n, "need 0 <= m <= n");
  // P_n^m(x) = (1 - x^2)^{m/2} d^m/dx^m P_n(x),
  // P_n(x) = 2^-n sum_k (-1)^k C(n,k) C(2n-2k, n) x^{n-2k}  (explicit form).
  using LD = long double;
  auto factorial = [](int k) {
    LD f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  const LD t = theta, x = 2.0L * std::cos(t) - 1.0L;
  LD dm = 0;  // d^m/dx^m P_n(x)
  for (int k = 0; 2 * k <= n; ++k) {
    const int power = n - 2 * k;
    if (power < m) continue;
    const LD c = ((k % 2) ? -1.0L : 1.0L) * factorial(2 * n - 2 * k) /
                 (factorial(k) * factorial(n - k) * factorial(n - 2 * k));
    // d^m/dx^m x^power = power!/(power-m)! x^(power-m)
    dm += c * factorial(power) / factorial(power - m) * std::pow(x, static_cast<LD>(power - m));
  }
  dm /= std::pow(2.0L, static_cast<LD>(n));
  const LD plm = std::pow(HemisphereSine(std::cos(t), t), static_cast<LD>(m)) * dm;
  const LD norm = std::sqrt((2.0L * n + 1) * factorial(n - m) / (2.0L * kPi * factorial(n + m)));
  return static_cast<double>(norm * plm);
}

}  // namespace hsh
