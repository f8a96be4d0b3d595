// Zernike functions on the hemisphere through the equal-area map, the
// single-hemisphere part of the Koenderink-van Doorn reciprocal basis
// (CONVENTIONS.md section 3; the seed paper's baseline).
//
//   rho = sqrt(2) sin(theta / 2)   (so rho^2 = 1 - cos theta, d omega = 2 rho d rho d phi)
//   R_n^l(rho): the standard radial Zernike polynomial, 0 <= l <= n, n - l even,
//   R_n^l(1) = 1, int_0^1 R_n^l R_m^l rho d rho = delta_nm / (2 (n + 1)).
//
// R is evaluated with Kintner's three-term recurrence in n (no factorial sum):
//   R_l^l = rho^l,  R_{l+2}^l = (l+2) rho^{l+2} - (l+1) rho^l,
//   K1 R_n^l = (K2 rho^2 + K3) R_{n-2}^l + K4 R_{n-4}^l,
//   K1 = (n+l)(n-l)(n-2)/2,  K2 = 2n(n-1)(n-2),
//   K3 = -l^2 (n-1) - n(n-1)(n-2),  K4 = -n(n+l-2)(n-l-2)/2.
//
// The normalised polar part used by the reciprocal bases is
//   Z_n^l(theta) = sqrt((n+1) / (2 pi)) R_n^l(rho(theta)),
// chosen so that Z_n^l(theta) Phi_l(phi) (Phi as for HSH, without the (-1)^m
// sign) is orthonormal on the hemisphere, exactly like T_n^m for HSH.
#pragma once

namespace hsh {

// Equal-area map of the hemisphere onto the unit disk.
double ZernikeRho(double theta);

// Position of (n, l), 0 <= l <= n, n - l even, in a table of all such pairs up
// to some order: pairs are ordered by n, then l.
int ZernikeRadialIndex(int n, int l);
// Number of (n, l) pairs with n <= order.
int ZernikeRadialCount(int order);

// R_n^l at one radius, recurrence.
double ZernikeRadial(int n, int l, double rho);
// Factorial sum in long double: the slow reference (loses digits at high n).
double ZernikeRadialReference(int n, int l, double rho);

// Normalised polar parts Z_n^l(theta) for all valid (n, l), n <= order, at
// `count` polar angles: out[ZernikeRadialIndex(n, l) * ld + s].
void ZernikePolarBatch(int order, const double* theta, int count, double* out, int ld);

}  // namespace hsh
