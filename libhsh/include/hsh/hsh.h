// Hemispherical harmonics (HSH) on the upper hemisphere: the reference for
// hshfit's conventions (CONVENTIONS.md sections 1-2, the seed paper eqs. 2-6).
//
//   H_n^m(theta, phi) = N_n^|m| P_n^|m|(2 cos theta - 1) Phi_m(phi),
//   n >= 0, -n <= m <= n,
//   Phi_m = sqrt(2) cos(m phi)                 (m > 0)
//         = 1                                  (m = 0)
//         = (-1)^m sqrt(2) sin(-m phi)         (m < 0)            (eq. 5)
//   N_n^m = sqrt((2n+1)(n-m)! / (2 pi (n+m)!))                      (eq. 4)
//
// - P_n^m without the Condon-Shortley phase; see legendre.h for the
//   recurrence (no factorials; finite to order >= 60).
// - Orthonormal on the hemisphere with d omega = sin theta d theta d phi (eq. 6).
// - Single index k = n^2 + n + m; order N has (N+1)^2 functions.
// - Directions: radians, theta in [0, pi/2], phi in [0, 2 pi) (direction.h).
// - Check values: H_1^1(0.5, 0) = 0.4529667508,
//   H_1^-1(0.5, pi/2) = -0.4529667508, H_2^0(0.3, any) = 0.6636833862,
//   H_3^-2(1.2, 0.7) = -0.5124666087.
#pragma once

#include "hsh/direction.h"

namespace hsh {

constexpr int HshIndex(int n, int m) { return n * n + n + m; }
constexpr int HshCount(int order) { return (order + 1) * (order + 1); }
// Inverse of HshIndex.
void HshDegree(int k, int* n, int* m);

// H_n^m at one direction (fast path, recurrence).
double Hsh(int n, int m, const Direction& d);

// All (order+1)^2 functions at `count` directions, the batch hot path:
// out[k * ld + s] = H_k(theta[s], phi[s]), k = n^2 + n + m, ld >= count.
// Laid out function-major so that each function's values over the batch are
// contiguous (SIMD over samples).
void HshBatch(int order, const double* theta, const double* phi, int count, double* out, int ld);

// Slow reference evaluator (factorial formula in long double, std::cos/sin).
double HshReference(int n, int m, const Direction& d);

}  // namespace hsh
