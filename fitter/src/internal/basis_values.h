// Private: the values of a model at many direction pairs without holding
// its design matrix, in cache-sized blocks (the plausible fit's searches
// and verification passes, plausible_fit.cpp).
#pragma once

#include <Eigen/Core>

#include "hsh/basis.h"

namespace hshfit::internal {

// Rows of the plain design D c, D(s, j) = B_j(x_s) (no row weights, as
// BuildDesignMatrix(basis, x)), for all columns of c (basis.size() x C):
// kBasisValueRows rows at a time, each block evaluated into a per-thread
// buffer that stays in the core's cache and multiplied by c at once, the
// blocks on all cores. Each row of the result is that row of D times c;
// nothing of size S x basis.size() is allocated (a verification pass of
// 200k pairs x 504 functions would be 800 MB).
Eigen::MatrixXd BasisValues(const hsh::Basis& basis, const hsh::DirectionPairs& x, const Eigen::MatrixXd& c);

// 128 rows x 504 functions (halfdiff-hsh 11) = 0.5 MB of doubles: within
// one core's L2 cache.
constexpr Eigen::Index kBasisValueRows = 128;

}  // namespace hshfit::internal
