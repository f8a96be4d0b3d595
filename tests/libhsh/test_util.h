// Shared helpers of the libhsh tests: deterministic random directions, exact
// quadrature rules, blocked Gram matrices and failure-message formatting, so
// each test states only what it checks.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hsh/basis.h"
#include "hsh/direction.h"
#include "hsh/family.h"
#include "hsh/quadrature.h"

namespace hsh::test {

// Named tolerances, each with the reason for its size.

// CONVENTIONS check values are given to 10 digits: half a unit in the 10th.
constexpr double kCheckValueTol = 5e-11;
// Single-hemisphere Gram by an exact rule: each entry sums O(N^2) rounded
// products of size O(N); measured 8.7e-15 at order 30.
constexpr double kSingleGramTol = 1e-12;
// Omega x Omega Gram by an exact tensor rule (the bound): sums of up
// to ~3e4 products of values up to ~10 at order 8; measured <= 1.7e-14.
constexpr double kTensorGramTol = 1e-11;
// High orders (60, 100), the bound: the recurrences keep ~n eps
// relative error per value; measured 2.1e-14 (HSH, order 100), 1.6e-14
// (Zernike, order 60).
constexpr double kHighOrderNormTol = 1e-9;
// Reciprocity (absolute, the issue's ~1e-15; relative to max |B| where that
// exceeds 1): B(u_i, u_o) and B(u_o, u_i) use the same two products, but
// FMA contraction rounds a b + c d and c d + a b differently, by up to an
// ulp of the value; measured <= 6.3e-16 to order 16.
constexpr double kReciprocityTol = 1e-15;
// Fast (recurrence) vs slow (factorial formula, long double) evaluators at
// order <= 12, relative to max(1, |value|): a few eps per recurrence step;
// measured <= 2.9e-15 at order 8.
constexpr double kReferenceTol = 1e-13;
// Fast vs Boost.Math to degree 20, relative to max(1, |value|): Boost's own
// recurrence plus a double-precision factorial normalisation; measured 5e-15.
constexpr double kBoostTol = 1e-13;
// Isotropy: rotating both azimuths by alpha changes dphi = phi_o - phi_i by a
// rounding error ~1e-15 that cos(m dphi) amplifies by m <= 16 (and the
// Chebyshev recurrence by another ~m); relative to the batch's max |B|;
// measured 1.0e-14 at order 16.
constexpr double kIsotropyTol = 1e-13;
// halfdiff-hsh: the same, times the condition of phi_d, ~1 / sin(theta_h)
// (phi_h and phi_d are undefined at the pole of h); the smallest theta_h of
// the checked pairs is 0.081 (order 16, pair 11): 10 x kIsotropyTol;
// measured 1.0e-13 at order 16.
constexpr double kHalfDiffIsotropyTol = 1e-12;

// The orders every invariant check runs at ("edge orders"), and the cheap
// high orders that only the pointwise checks run at.
inline const std::vector<int> kEdgeOrders = {0, 1, 2, 3, 6, 7, 8};
inline const std::vector<int> kHighOrders = {15, 16};

// Deterministic pseudo-random directions: cos theta uniform in [0, 1] (uniform
// over solid angle), phi uniform in [0, 2 pi); the first two directions are
// the normal and a grazing one (theta = pi/2) to include the edges.
std::vector<Direction> RandomDirections(int count, unsigned seed);
// `count` pairs of independent random directions.
DirectionPairs RandomPairs(int count, unsigned seed);

// Failure-message formatting.
std::string Str(const Direction& d);
std::string Str(const BasisIndex& b);
std::string Str(const Basis& basis);  // family, part, order and size
// "pair r: u_i = (...), u_o = (...)".
std::string StrPair(const DirectionPairs& x, Eigen::Index r);

// Position and value of the largest |a - b| (a and b of equal shape).
struct MaxDiff {
  double value = 0.0;
  Eigen::Index row = 0, col = 0;
};
MaxDiff MaxAbsDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);
// The same, relative to max(1, |b|) elementwise.
MaxDiff MaxRelDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

// Tensor product of ExactHemisphereQuadrature(order) with itself: exact for
// products of two tensor functions of order <= order.
PairQuadrature ExactPairQuadrature(int order);

// A rule on the half/difference domain of halfdiff-hsh (theta_h in [0, pi/2]
// by Gauss-Legendre in cos theta_h, d by ExactHemisphereQuadrature(order)),
// exact for products of two functions of order <= order under the measure
// sin(theta_h) d theta_h d omega_d (weights sum to 2 pi). The nodes are
// mapped to (u_i, u_o) pairs by FromHalfDiff, about a third of them below the
// horizon (theta up to pi); phi_h varies from node to node (any value is
// right for an isotropic family).
// With a theta_h warp gamma (basis.h) the nodes are placed at
// theta_h = UnwarpThetaH(u) for the rule's nodes u: exact for the warped
// family under its measure sin(u) du d omega_d.
PairQuadrature ExactHalfDiffQuadrature(int order, double theta_h_warp = 1.0);
// The same for halfdiff-hsh-aniso: h and d each by
// ExactHemisphereQuadrature(order), exact for products of two of its
// functions of order <= order under d omega_h d omega_d (weights sum to 4 pi^2).
PairQuadrature ExactHalfDiffAnisoQuadrature(int order, double theta_h_warp = 1.0);
// The rule on the (h, d) domain a half/difference family is orthonormal on.
PairQuadrature ExactHalfDiffQuadrature(Family family, int order, double theta_h_warp = 1.0);
using hsh::IsHalfDiff;  // family.h

// Inner products G(j, k) = <B_j, B_cols[k]> on Omega x Omega by the rule `q`,
// where B is the concatenation of the columns of `bases`; all columns when
// `cols` is empty. Computed in row blocks (A^T W A with A never stored whole).
Eigen::MatrixXd GramColumns(const std::vector<const Basis*>& bases, const PairQuadrature& q,
                            const std::vector<int>& cols);
// Largest |G - I| of such a (possibly column-sampled) Gram matrix.
MaxDiff GramDeviation(const Eigen::MatrixXd& g, const std::vector<int>& cols);

// A column sample of a concatenated index table: for each single function
// (n, m) the first column holding it as `a` and the first holding it as `b`
// (so every single function is tested in every role), the first and last
// columns, and `extra` random ones. Sorted, without duplicates.
std::vector<int> SampleColumns(const std::vector<BasisIndex>& index, int extra, unsigned seed);

// Single-hemisphere family of a basis family: HSH (H_n^m, eq. 5 signs) or
// Zernike (Z_n^|m| Phi_m without the (-1)^m sign), ordered by n then m, the
// Zernike ones restricted to n - |m| even.
struct SingleFunction {
  int n, m;
};
std::vector<SingleFunction> Singles(bool zernike, int order);
// Polar part Y_n^m(theta), m >= 0, through the public batch evaluators.
Eigen::MatrixXd PolarValues(bool zernike, int order, const std::vector<SingleFunction>& f,
                            const std::vector<Direction>& d);  // |d| x |f|, uses |m|
// Full single values Y_n^|m|(theta) Phi_m(phi): |d| x |f|.
Eigen::MatrixXd SingleValues(bool zernike, int order, const std::vector<Direction>& d);

// Largest |G - I| over same-m entries of the polar Gram
// G(j, k) = 2 pi int_0^{pi/2} Y_j Y_k sin(theta) d theta of all polar parts
// (n, m >= 0) of order <= `order`, by Gauss-Legendre in cos theta with
// `nodes` nodes (exact for nodes >= order + 1). `f` receives the functions,
// so row and col name them.
MaxDiff PolarGramDeviation(bool zernike, int order, int nodes, std::vector<SingleFunction>* f);

bool IsZernike(Family family);

// RecordProperty with a number in scientific notation (shown in the XML
// report, --gtest_output=xml), for the measured maxima.
void RecordValue(const std::string& key, double value);

}  // namespace hsh::test
