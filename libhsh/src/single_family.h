// Private: a family of single-hemisphere functions S_j(u) = Y_n^|m|(theta)
// Phi_m(phi), orthonormal on the hemisphere, from which every reciprocal
// tensor basis is built. Y is T (HSH, legendre.h) or Z (Zernike, zernike.h).
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "hsh/direction.h"

namespace hsh::internal {

enum class SingleKind { kHsh, kZernike };

// Values of a batch of `count` directions, each row contiguous over samples.
struct SingleTables {
  int count = 0;
  std::vector<double> polar;  // [polar_size][count]: Y_n^m(theta), m >= 0
  std::vector<double> value;  // [size][count]: S_j(theta, phi)
};

class SingleFamily {
 public:
  static std::unique_ptr<SingleFamily> Make(SingleKind kind, int order);

  SingleKind kind() const { return kind_; }
  int order() const { return order_; }
  int size() const { return static_cast<int>(n_.size()); }
  int n(int j) const { return n_[j]; }
  int m(int j) const { return m_[j]; }
  // Index j of (n, m), or -1 if (n, m) is not in the family.
  int Find(int n, int m) const;
  // Whether (n, m >= 0) has a polar part (Zernike: n - m even).
  bool Valid(int n, int m) const;
  int polar_size() const;
  int polar_slot(int n, int m) const;  // m >= 0
  // For HSH, the single index k = n^2 + n + m of j (the family order is k).
  int hsh_order_slot(int j) const { return j; }

  // Polar parts at `count` angles: out[polar_slot(n, m) * ld + s].
  void Polar(const double* theta, int count, double* out, int ld) const;
  // Polar parts and full values.
  void Tables(const double* theta, const double* phi, int count, SingleTables* t) const;
  // Full values only, written straight to out[j * ld + s] (ld >= count), from
  // per-thread scratch tables: no allocation once warm, no copy.
  void Values(const double* theta, const double* phi, int count, double* out, int ld) const;
  // Values only of the polar parts (for isotropic bases).
  void PolarTables(const double* theta, int count, SingleTables* t) const;

  // Slow reference: factorial formulas, std::cos/sin.
  double PolarReference(int n, int m, double theta) const;
  double Reference(int j, const Direction& d) const;
  // Azimuthal factor Phi_m(phi) in this family's sign convention.
  double Azimuth(int m, double phi) const;

 private:
  SingleFamily(SingleKind kind, int order);
  // S_j = Y * Phi from a polar table (polar_slot rows, stride count) and
  // cos/sin tables (rows m, stride count) into out[j * ld + s].
  void Combine(const double* polar, const double* c, const double* sn, int count, double* out,
               std::ptrdiff_t ld) const;
  SingleKind kind_;
  int order_;
  std::vector<int> n_, m_;
};

// cos(m x) and sin(m x) for m = 0..order by the Chebyshev recurrence
// cos((m+1)x) = 2 cos x cos(m x) - cos((m-1)x) (same for sin):
// c[m * ld + s], sn[m * ld + s]. sn may be null.
void TrigBatch(int order, const double* x, int count, double* c, double* sn, int ld);

}  // namespace hsh::internal
