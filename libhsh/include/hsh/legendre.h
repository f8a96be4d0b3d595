// Normalised associated Legendre functions on the hemisphere, the polar part
// of the hemispherical harmonics (CONVENTIONS.md section 2, paper eqs. 2-4).
//
//   T_n^m(theta) = N_n^m P_n^m(2 cos theta - 1),  0 <= m <= n,
//   N_n^m = sqrt((2n+1)(n-m)! / (2 pi (n+m)!)),
//
// P_n^m in Rodrigues' form WITHOUT the Condon-Shortley phase
// (P_1^1(x) = +sqrt(1 - x^2)). Normalised so that
// int_0^{pi/2} T_n^m T_p^m sin(theta) d theta = delta_np / (2 pi).
//
// Evaluated with the normalised three-term recurrences (no factorials), with
// Q_n^m = sqrt(2 pi) T_n^m, x = 2 cos theta - 1, s = sqrt(1 - x^2):
//   Q_0^0 = 1,  Q_m^m = sqrt((2m+1)/(2m)) s Q_{m-1}^{m-1},
//   Q_{m+1}^m = sqrt(2m+3) x Q_m^m,
//   Q_n^m = a_nm (x Q_{n-1}^m - b_nm Q_{n-2}^m),
//   a_nm = sqrt((4n^2-1)/(n^2-m^2)),  b_nm = sqrt(((n-1)^2-m^2)/(4(n-1)^2-1)).
// Finite and accurate to n >= 60 (tested to 100).
#pragma once

namespace hsh {

// Number of (n, m) pairs with 0 <= m <= n <= order.
constexpr int LegendreCount(int order) { return (order + 1) * (order + 2) / 2; }
// Position of (n, m) in a table of all 0 <= m <= n: n(n+1)/2 + m.
constexpr int LegendreIndex(int n, int m) { return n * (n + 1) / 2 + m; }

// T_n^m for all 0 <= m <= n <= order at `count` polar angles.
// out[LegendreIndex(n, m) * ld + s] for s < count; ld >= count.
void HemisphericalLegendreBatch(int order, const double* theta, int count, double* out, int ld);

// One value T_n^m(theta), through the same recurrence.
double HemisphericalLegendre(int n, int m, double theta);

// Slow reference: the factorial/Rodrigues formula in long double (explicit
// polynomial coefficients). Obviously right at low order; loses digits at high
// order, which the stability study shows. Not for production use.
double HemisphericalLegendreReference(int n, int m, double theta);

}  // namespace hsh
