// Private: nonnegative least squares and least-distance programming, the
// pieces of the constrained (physically plausible) fit (plausible_fit.h).
//
// Nnls: min ||M u - e||_2 subject to u >= 0, by the active-set algorithm
// NNLS of Lawson & Hanson, Solving Least Squares Problems (1974, SIAM 1995),
// ch. 23, Algorithm 23.10: the passive set grows by the variable of largest
// dual w = M^T (e - M u), each least-squares subproblem on the passive
// columns is solved from a QR of them kept up to date as columns join and
// leave (Householder, Givens), and a step that would leave the
// feasible set is cut back to its boundary (the variables that reach 0
// return to the active set). It ends when every active variable has
// w_j <= tol (the KKT conditions to rounding) or after max_iterations
// subproblem solves (converged = false).
//
// Warm start: `start` (optional) names variables to begin passive with (a
// previous solution's active set, when the problem changed a little). The
// least-squares solution on them is computed, and those it makes
// non-positive leave until the rest is positive: a feasible u that solves
// its own passive subproblem, the state Algorithm 23.10 keeps between
// outer iterations, so the algorithm goes on from there to the same
// optimum (the problem is convex), in as many iterations as the passive set
// changes instead of as many as it has members.
//
// LeastDistance: min ||z||_2 subject to E z >= f (Algorithm LDP, ch. 23,
// 23.27): with u the NNLS solution of [E^T; f^T] u = e_{n+1} and residual
// r = [E^T; f^T] u - e_{n+1}, z = -r_{1..n} / r_{n+1}; ||r|| = 0 means the
// constraints are incompatible. The constraints with u_j > 0 are the active
// ones (their Lagrange multipliers are u_j / (-r_{n+1}) > 0).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hshfit::internal {

struct NnlsResult {
  Eigen::VectorXd u;
  int iterations = 0;  // least-squares subproblems solved
  bool converged = true;
};

NnlsResult Nnls(const Eigen::MatrixXd& M, const Eigen::VectorXd& e, int max_iterations = -1,
               const std::vector<Eigen::Index>& start = {});

struct LeastDistanceResult {
  Eigen::VectorXd z;
  Eigen::VectorXd multipliers;  // per constraint, >= 0; > 0: active
  bool feasible = true;
  bool converged = true;
};

// `start`: constraints to begin active with (Nnls's warm start).
LeastDistanceResult LeastDistance(const Eigen::MatrixXd& E, const Eigen::VectorXd& f,
                                  const std::vector<Eigen::Index>& start = {});

}  // namespace hshfit::internal
