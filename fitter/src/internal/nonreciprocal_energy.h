// Private: the non-reciprocal energy check of a fit (FitReport::
// nonreciprocal_energy_fraction): the energy that the complement C of the
// fit's reciprocal basis B (the functions odd under the Helmholtz swap)
// would add to the fit, / ||y||^2, i.e. what the projection onto the
// reciprocal subspace removed.
//
// Which complement (ComplementCheckOrder). The joint sums of [B, C] cost
// S (P + Pc)^2 flops against the Gram's S P^2, and the full complement of
// an order is nearly as large as the basis (isotropic-hsh order 12: P = 455,
// Pc = 364, 3.2x the Gram's flops). So the complement is the full one of the
// fit's order while P + Pc <= kFullComplementSize (a joint Gram of at most
// 256 columns, cheap beside the fit's fixed parts: the physical checks alone
// evaluate ~150k pairs x P), else the complement of the highest order n <=
// order with Pc(n) <= P / kComplementShare, so that the extra flops
// S (2 P Pc + Pc^2) stay <= 0.27 of the Gram's. What it changes: above the
// full size the energy is that of the lower-order complement: a lower bound
// of the full one (the lower order's functions are among the full order's),
// the low-order non-reciprocal part without the energy (noise, high-order
// structure) in the high-order functions. The order used is in the model
// (nonreciprocal_complement_order). Also P + Pc <= kMaxComplementCheckSize.
#pragma once

#include <Eigen/Core>

#include "hsh/family.h"
#include "hshfit/design_matrix.h"

namespace hshfit::internal {

constexpr int kFullComplementSize = 256;
constexpr int kComplementShare = 8;
constexpr int kMaxComplementCheckSize = 2000;

// The order of the complement the check fits beside a basis of P functions
// of (family, order) as the file comment says; -1: no check (the family has
// no complement, or none fits the bounds).
int ComplementCheckOrder(hsh::Family family, int order, int P);

// The fraction from the joint normal equations of [B, C] (B first, P
// columns; `joint.yy` the target energy per channel), the penalties of B
// (`penalty`, P) and C (`complement_penalty`, Pc) on the diagonal, and the
// residual `rss` (all channels) of the reciprocal fit:
//   max(0, rss - rss_full) / sum yy,   rss_full = sum yy - b^T N_f^-1 b,
// N_f = joint.G + diag(penalty, complement_penalty), b = joint.B. By block
// elimination with N = G_BB + D_B, X = N^-1 G_BC, c0 = N^-1 b_B,
//   b^T N_f^-1 b = b_B^T c0 + r^T M^+ r,  r = b_C - G_CB c0,
//   M = G_CC + D_C - G_CB X                           (the Schur complement),
// M^+ its eigen pseudo-inverse (eigenvalues below 1e-12 of the largest
// dropped): O(P^2 Pc + Pc^3) after one Cholesky of N, not an eigen-
// decomposition of the (P + Pc)-square N_f. When N is not positive definite
// (a rank-deficient unpenalised basis) it falls back to the truncated eigen
// pseudo-inverse of N_f (eigenvalues below 1e-12 of the largest dropped).
// Either is accurate to ~1e-12 cond^2 of ||y||^2, far below the energies it
// reports.
double NonreciprocalEnergyFraction(const NormalEquations& joint, int P, const Eigen::VectorXd& penalty,
                                   const Eigen::VectorXd& complement_penalty, double rss);

}  // namespace hshfit::internal
