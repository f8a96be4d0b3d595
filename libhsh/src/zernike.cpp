#include "hsh/zernike.h"

#include <cmath>
#include <vector>

#include "hsh/direction.h"
#include "hsh/error.h"

namespace hsh {

double ZernikeRho(double theta) { return std::sqrt(2.0) * std::sin(0.5 * theta); }

int ZernikeRadialIndex(int n, int l) {
  // Order n holds floor(n/2) + 1 pairs (l = n mod 2, ..., n); count before n:
  // sum_{j<n} (floor(j/2) + 1).
  const int h = n / 2;
  const int before = (n % 2 == 0) ? h * (h + 1) : (h + 1) * (h + 1);  // closed form of the sum
  return before + l / 2;
}

int ZernikeRadialCount(int order) { return ZernikeRadialIndex(order + 1, order % 2 == 0 ? 1 : 0); }

namespace {

// Kintner's recurrence, vectorised over samples. rho2 = rho^2.
// Fills R_n^l for all valid n <= order at fixed l into rows via `row(n)`.
template <typename RowFn>
void KintnerColumn(int order, int l, const double* rho_l, const double* rho2, int count, RowFn row) {
  if (l > order) return;
  double* r0 = row(l);
  for (int s = 0; s < count; ++s) r0[s] = rho_l[s];
  if (l + 2 > order) return;
  double* r1 = row(l + 2);
  for (int s = 0; s < count; ++s) r1[s] = ((l + 2) * rho2[s] - (l + 1)) * rho_l[s];
  for (int n = l + 4; n <= order; n += 2) {
    const double k1 = 0.5 * (n + l) * (n - l) * (n - 2);
    const double k2 = 2.0 * n * (n - 1) * (n - 2);
    const double k3 = -double(l) * l * (n - 1) - double(n) * (n - 1) * (n - 2);
    const double k4 = -0.5 * n * (n + l - 2) * (n - l - 2);
    const double* a = row(n - 2);
    const double* b = row(n - 4);
    double* r = row(n);
    const double inv = 1.0 / k1;
    for (int s = 0; s < count; ++s) r[s] = ((k2 * rho2[s] + k3) * a[s] + k4 * b[s]) * inv;
  }
}

}  // namespace

double ZernikeRadial(int n, int l, double rho) {
  HSH_CHECK(0 <= l && l <= n && (n - l) % 2 == 0, "need 0 <= l <= n, n - l even");
  std::vector<double> rows(n + 1);
  const double rho_l = std::pow(rho, l), rho2 = rho * rho;
  KintnerColumn(n, l, &rho_l, &rho2, 1, [&](int k) { return &rows[k]; });
  return rows[n];
}

double ZernikeRadialReference(int n, int l, double rho) {
  HSH_CHECK(0 <= l && l <= n && (n - l) % 2 == 0, "need 0 <= l <= n, n - l even");
  using LD = long double;
  auto factorial = [](int k) {
    LD f = 1;
    for (int i = 2; i <= k; ++i) f *= i;
    return f;
  };
  LD sum = 0;
  for (int k = 0; k <= (n - l) / 2; ++k) {
    const LD c = ((k % 2) ? -1.0L : 1.0L) * factorial(n - k) /
                 (factorial(k) * factorial((n + l) / 2 - k) * factorial((n - l) / 2 - k));
    sum += c * std::pow(static_cast<LD>(rho), static_cast<LD>(n - 2 * k));
  }
  return static_cast<double>(sum);
}

void ZernikePolarBatch(int order, const double* theta, int count, double* out, int ld) {
  HSH_CHECK(order >= 0 && ld >= count, "need order >= 0 and ld >= count");
  thread_local std::vector<double> rho2, rho_l, rho;
  rho2.resize(count);
  rho_l.resize(count);
  rho.resize(count);
  for (int s = 0; s < count; ++s) {
    rho[s] = ZernikeRho(theta[s]);
    rho2[s] = rho[s] * rho[s];
    rho_l[s] = 1.0;
  }
  for (int l = 0; l <= order; ++l) {
    if (l > 0) for (int s = 0; s < count; ++s) rho_l[s] *= rho[s];
    KintnerColumn(order, l, rho_l.data(), rho2.data(), count,
                  [&](int n) { return out + static_cast<size_t>(ZernikeRadialIndex(n, l)) * ld; });
  }
  for (int n = 0; n <= order; ++n) {
    const double f = std::sqrt((n + 1) / (2 * kPi));
    for (int l = n % 2; l <= n; l += 2) {
      double* r = out + static_cast<size_t>(ZernikeRadialIndex(n, l)) * ld;
      for (int s = 0; s < count; ++s) r[s] *= f;
    }
  }
}

}  // namespace hsh
