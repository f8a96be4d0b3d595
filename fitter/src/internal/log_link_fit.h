// Private: the log-linked fit behind Fit() for FitOptions::link == kLog
// (model.h). Ceres stays in log_link_fit.cpp.
//
// Model: y_s = exp(eta_s), eta = A c, A the basis at the samples, y the
// target (f, or f cos theta_i cos theta_o). Per channel it minimises
//   sum_s rho(w_s^2 (exp(a_s . c) - y_s)^2) + S lambda sum_j R_j c_j^2     (1)
// (w_s = 1/sigma_s in target units, or 1; rho a robust loss or the
// identity; R the regulariser's weights: the objective of the linear fit,
// fit.h, with exp(A c) for A c) by Levenberg-Marquardt with the analytic
// Jacobian d r_s / d c = w_s exp(a_s . c) a_s, i.e. J = W diag(y_hat) A.
// Start: the linear least-squares fit of log y with rows weighted by
// w_s y_s (the first-order weight of a relative error), y clamped below at
// kLogFloor max y so that zero or negative noisy values stay finite; or,
// when its cost (1) is higher, the level-only start (the first function's
// multiple of log of the weighted mean of y).
// Statistics at the solution c*: with N = J^T J + diag(S lambda R),
// dof = trace(N^+ J^T J); covariance N^+ J^T J N^+ (unscaled, as the linear
// fit's; channel 0's Jacobian when there are several channels); sigma2 the
// weighted residual variance RSS / (S - dof); condition and rank those of J.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hshfit/fit.h"

namespace hshfit::internal {

// Values below kLogFloor * max(y) are clamped for the log-space start.
constexpr double kLogFloor = 1e-6;

struct LogLinkSolution {
  Eigen::VectorXd coefficients;  // P
  int iterations = 0;
  bool converged = false;
  std::string message;  // Ceres' brief report
  std::string start = "log-space";  // or "level": the start LM ran from
};

// Minimises (1) for one channel: A is the S x P unweighted design, y the
// target, w the row weights (empty: 1), penalty = S lambda R (P).
LogLinkSolution SolveLogLink(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                             const Eigen::VectorXd& penalty, const SolverOptions& options);

// The whole fit: report, model (link = log), validation over folds when
// options.validate (each fold's model fitted from its own log-space start),
// physical checks.
FitReport FitLogLink(const Measurements& data, const FitOptions& options);

}  // namespace hshfit::internal
