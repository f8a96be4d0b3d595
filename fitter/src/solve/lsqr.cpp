// LSQR (Paige and Saunders 1982, Algorithm LSQR without damping) on the
// augmented operator [A; diag(sqrt(penalty))]: matrix-free, using only
// products with A and A^T. Converged when ||A^T r|| <= tol ||A|| ||r|| or
// ||r|| <= tol ||b||.
#include <Eigen/Dense>
#include <cmath>

#include "hsh/error.h"
#include "internal/solver_internal.h"

namespace hshfit::internal {

Solution SolveWithLsqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                       const Eigen::VectorXd& penalty, const SolverOptions& options) {
  const Eigen::Index P = A.cols();
  const Eigen::VectorXd d = penalty.cwiseMax(0.0).cwiseSqrt();
  const int max_it = options.max_iterations > 0 ? options.max_iterations : static_cast<int>(20 * P + 100);
  const double tol = std::max(options.tolerance, 1e-15);
  // Frobenius norm of the operator, for the stopping rule.
  const double anorm = std::sqrt(A.squaredNorm() + d.squaredNorm());
  Solution sol;
  sol.coefficients.setZero(P, Y.cols());
  for (Eigen::Index c = 0; c < Y.cols(); ++c) {
    // u = [u1 (S); u2 (P)], the augmented right-hand side is [y; 0].
    Eigen::VectorXd u1 = Y.col(c), u2 = Eigen::VectorXd::Zero(P);
    double beta = u1.norm();
    const double bnorm = beta;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(P);
    if (beta == 0) continue;
    u1 /= beta;
    Eigen::VectorXd v = A.transpose() * u1;
    double alpha = v.norm();
    if (alpha == 0) continue;
    v /= alpha;
    Eigen::VectorXd w = v;
    double phibar = beta, rhobar = alpha;
    int it = 0;
    for (; it < max_it; ++it) {
      // Bidiagonalisation: u = A v - alpha u.
      u1 = A * v - alpha * u1;
      u2 = d.cwiseProduct(v) - alpha * u2;
      beta = std::sqrt(u1.squaredNorm() + u2.squaredNorm());
      if (beta > 0) {
        u1 /= beta;
        u2 /= beta;
        v = A.transpose() * u1 + d.cwiseProduct(u2) - beta * v;
        alpha = v.norm();
        if (alpha > 0) v /= alpha;
      }
      const double rho = std::hypot(rhobar, beta);
      const double cs = rhobar / rho, sn = beta / rho;
      const double theta = sn * alpha;
      rhobar = -cs * alpha;
      const double phi = cs * phibar;
      phibar = sn * phibar;
      x += (phi / rho) * w;
      w = v - (theta / rho) * w;
      // phibar = ||r||; phibar * alpha * |cs| = ||A^T r||.
      const double rnorm = phibar, arnorm = phibar * alpha * std::abs(cs);
      if (rnorm <= tol * bnorm || arnorm <= tol * anorm * rnorm || alpha == 0) {
        ++it;
        break;
      }
    }
    sol.coefficients.col(c) = x;
    sol.iterations += it;
  }
  return sol;
}

}  // namespace hshfit::internal
