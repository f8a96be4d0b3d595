#include "hsh/hsh.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "hsh/error.h"
#include "hsh/legendre.h"
#include "single_family.h"

namespace hsh {

void HshDegree(int k, int* n, int* m) {
  HSH_CHECK(k >= 0, "index must be >= 0");
  int nn = static_cast<int>(std::sqrt(static_cast<double>(k)));
  while (nn * nn > k) --nn;
  while ((nn + 1) * (nn + 1) <= k) ++nn;
  *n = nn;
  *m = k - nn * nn - nn;
}

void HshBatch(int order, const double* theta, const double* phi, int count, double* out, int ld) {
  HSH_CHECK(order >= 0 && ld >= count, "need order >= 0 and ld >= count");
  // The family (index tables) is kept per thread and order; HSH single j is
  // k = n^2 + n + m, so values go straight to row j of `out`. Directions are
  // taken in chunks whose polar and trigonometric tables stay in cache.
  thread_local std::unique_ptr<internal::SingleFamily> family;
  if (!family || family->order() != order) {
    family = internal::SingleFamily::Make(internal::SingleKind::kHsh, order);
  }
  constexpr int kChunk = 256;
  for (int s0 = 0; s0 < count; s0 += kChunk) {
    const int c = std::min(kChunk, count - s0);
    family->Values(theta + s0, phi + s0, c, out + s0, ld);
  }
}

double Hsh(int n, int m, const Direction& d) {
  HSH_CHECK(n >= 0 && -n <= m && m <= n, "need -n <= m <= n");
  std::vector<double> out(HshCount(n));
  HshBatch(n, &d.theta, &d.phi, 1, out.data(), 1);
  return out[HshIndex(n, m)];
}

double HshReference(int n, int m, const Direction& d) {
  HSH_CHECK(n >= 0 && -n <= m && m <= n, "need -n <= m <= n");
  const int am = m < 0 ? -m : m;
  const double t = HemisphericalLegendreReference(n, am, d.theta);
  if (m == 0) return t;
  if (m > 0) return std::sqrt(2.0) * std::cos(m * d.phi) * t;
  const double sign = (am % 2) ? -1.0 : 1.0;  // (-1)^m
  return sign * std::sqrt(2.0) * std::sin(am * d.phi) * t;
}

}  // namespace hsh
