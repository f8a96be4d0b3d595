#include "single_family.h"

#include <cmath>

#include "hsh/error.h"
#include "hsh/legendre.h"
#include "hsh/zernike.h"

namespace hsh::internal {

SingleFamily::SingleFamily(SingleKind kind, int order) : kind_(kind), order_(order) {
  HSH_CHECK(order >= 0, "order must be >= 0");
  for (int n = 0; n <= order; ++n) {
    for (int m = -n; m <= n; ++m) {
      if (!Valid(n, m < 0 ? -m : m)) continue;
      n_.push_back(n);
      m_.push_back(m);
    }
  }
}

std::unique_ptr<SingleFamily> SingleFamily::Make(SingleKind kind, int order) {
  return std::unique_ptr<SingleFamily>(new SingleFamily(kind, order));
}

bool SingleFamily::Valid(int n, int m) const {
  if (m < 0 || m > n || n > order_) return false;
  return kind_ == SingleKind::kHsh || (n - m) % 2 == 0;
}

int SingleFamily::Find(int n, int m) const {
  if (n < 0 || n > order_ || !Valid(n, m < 0 ? -m : m)) return -1;
  if (kind_ == SingleKind::kHsh) return n * n + n + m;
  // Zernike: order n holds n + 1 functions l = -n, -n + 2, ..., n.
  return n * (n + 1) / 2 + (m + n) / 2;
}

int SingleFamily::polar_size() const {
  return kind_ == SingleKind::kHsh ? LegendreCount(order_) : ZernikeRadialCount(order_);
}

int SingleFamily::polar_slot(int n, int m) const {
  return kind_ == SingleKind::kHsh ? LegendreIndex(n, m) : ZernikeRadialIndex(n, m);
}

void SingleFamily::Polar(const double* theta, int count, double* out, int ld) const {
  if (kind_ == SingleKind::kHsh) {
    HemisphericalLegendreBatch(order_, theta, count, out, ld);
  } else {
    ZernikePolarBatch(order_, theta, count, out, ld);
  }
}

void SingleFamily::PolarTables(const double* theta, int count, SingleTables* t) const {
  t->count = count;
  t->polar.resize(static_cast<size_t>(polar_size()) * count);
  Polar(theta, count, t->polar.data(), count);
}

void SingleFamily::Tables(const double* theta, const double* phi, int count, SingleTables* t) const {
  PolarTables(theta, count, t);
  thread_local std::vector<double> c, sn;
  c.resize(static_cast<size_t>(order_ + 1) * count);
  sn.resize(c.size());
  TrigBatch(order_, phi, count, c.data(), sn.data(), count);
  t->value.resize(static_cast<size_t>(size()) * count);
  Combine(t->polar.data(), c.data(), sn.data(), count, t->value.data(), count);
}

void SingleFamily::Values(const double* theta, const double* phi, int count, double* out,
                          int ld) const {
  HSH_CHECK(ld >= count, "leading dimension must be >= count");
  thread_local std::vector<double> polar, c, sn;
  polar.resize(static_cast<size_t>(polar_size()) * count);
  c.resize(static_cast<size_t>(order_ + 1) * count);
  sn.resize(c.size());
  Polar(theta, count, polar.data(), count);
  TrigBatch(order_, phi, count, c.data(), sn.data(), count);
  Combine(polar.data(), c.data(), sn.data(), count, out, ld);
}

void SingleFamily::Combine(const double* polar, const double* c, const double* sn, int count,
                           double* out, std::ptrdiff_t ld) const {
  const double sqrt2 = std::sqrt(2.0);
  for (int j = 0; j < size(); ++j) {
    const int m = m_[j], am = m < 0 ? -m : m;
    const double* y = polar + static_cast<size_t>(polar_slot(n_[j], am)) * count;
    double* v = out + j * ld;
    if (m == 0) {
      for (int s = 0; s < count; ++s) v[s] = y[s];
      continue;
    }
    double f = sqrt2;
    if (m < 0 && kind_ == SingleKind::kHsh && (am % 2)) f = -sqrt2;  // (-1)^m, eq. 5
    const double* trig = (m > 0 ? c : sn) + static_cast<size_t>(am) * count;
    for (int s = 0; s < count; ++s) v[s] = f * y[s] * trig[s];
  }
}

double SingleFamily::PolarReference(int n, int m, double theta) const {
  if (kind_ == SingleKind::kHsh) return HemisphericalLegendreReference(n, m, theta);
  return std::sqrt((n + 1) / (2 * kPi)) * ZernikeRadialReference(n, m, ZernikeRho(theta));
}

double SingleFamily::Azimuth(int m, double phi) const {
  if (m == 0) return 1.0;
  const int am = m < 0 ? -m : m;
  if (m > 0) return std::sqrt(2.0) * std::cos(am * phi);
  const double sign = (kind_ == SingleKind::kHsh && (am % 2)) ? -1.0 : 1.0;
  return sign * std::sqrt(2.0) * std::sin(am * phi);
}

double SingleFamily::Reference(int j, const Direction& d) const {
  const int am = m_[j] < 0 ? -m_[j] : m_[j];
  return PolarReference(n_[j], am, d.theta) * Azimuth(m_[j], d.phi);
}

void TrigBatch(int order, const double* x, int count, double* c, double* sn, int ld) {
  for (int s = 0; s < count; ++s) c[s] = 1.0;
  if (sn) for (int s = 0; s < count; ++s) sn[s] = 0.0;
  if (order < 1) return;
  double* c1 = c + ld;
  double* s1 = sn ? sn + ld : nullptr;
  for (int s = 0; s < count; ++s) {
    c1[s] = std::cos(x[s]);
    if (s1) s1[s] = std::sin(x[s]);
  }
  for (int m = 2; m <= order; ++m) {
    double* cm = c + static_cast<size_t>(m) * ld;
    const double* cp = c + static_cast<size_t>(m - 1) * ld;
    const double* cpp = c + static_cast<size_t>(m - 2) * ld;
    for (int s = 0; s < count; ++s) cm[s] = 2.0 * c1[s] * cp[s] - cpp[s];
    if (sn) {
      double* sm = sn + static_cast<size_t>(m) * ld;
      const double* sp = sn + static_cast<size_t>(m - 1) * ld;
      const double* spp = sn + static_cast<size_t>(m - 2) * ld;
      for (int s = 0; s < count; ++s) sm[s] = 2.0 * c1[s] * sp[s] - spp[s];
    }
  }
}

}  // namespace hsh::internal
