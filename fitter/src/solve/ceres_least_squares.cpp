// Ceres Solver back end: the linear problem as residual blocks, one per
// sample (so a robust loss acts per sample) plus one block for the Tikhonov
// penalty. Ceres headers stay in this translation unit.
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>

#include "hsh/error.h"
#include "internal/solver_internal.h"
#include "internal/ceres_pieces.h"

namespace hshfit::internal {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// r = a . c - y for one sample; the Jacobian is the constant row a.
class LinearRow final : public ceres::CostFunction {
 public:
  LinearRow(const double* row, int p, double y) : row_(row), p_(p), y_(y) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(p);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* c = parameters[0];
    double r = -y_;
    for (int j = 0; j < p_; ++j) r += row_[j] * c[j];
    residuals[0] = r;
    if (jacobians && jacobians[0]) std::copy(row_, row_ + p_, jacobians[0]);
    return true;
  }

 private:
  const double* row_;
  int p_;
  double y_;
};

}  // namespace

Solution SolveWithCeres(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                        const Eigen::VectorXd& penalty, const SolverOptions& options) {
  const int P = static_cast<int>(A.cols());
  const Eigen::Index S = A.rows();
  const RowMajor rows = A;

  ceres::Solver::Options so;
  switch (options.solver) {
    case Solver::kCeresDenseQr: so.linear_solver_type = ceres::DENSE_QR; break;
    case Solver::kCeresSparseNormalCholesky: so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY; break;
    default:
      so.linear_solver_type = ceres::CGNR;
      so.preconditioner_type = ceres::JACOBI;
      so.max_linear_solver_iterations = options.max_iterations > 0 ? options.max_iterations : 10 * P;
      so.min_linear_solver_iterations = 1;
      break;
  }
  // A linear problem: a huge initial trust region makes the first
  // Levenberg-Marquardt step the Gauss-Newton (least-squares) step.
  so.initial_trust_region_radius = 1e16;
  so.max_trust_region_radius = 1e32;
  so.min_lm_diagonal = 1e-32;
  // Robust losses iterate (IRLS-like); 1e-10 relative change of the cost is
  // far below the noise the loss guards against, and 30 iterations per scale
  // round are enough for Huber/Cauchy from the least-squares start.
  so.max_num_iterations = options.loss == Loss::kNone ? 10 : 30;
  so.function_tolerance = options.loss == Loss::kNone ? 1e-15 : 1e-10;
  so.gradient_tolerance = 1e-30;
  so.parameter_tolerance = 1e-15;
  so.num_threads = 2;
  so.logging_type = ceres::SILENT;

  Solution sol;
  sol.coefficients.setZero(P, Y.cols());
  for (Eigen::Index c = 0; c < Y.cols(); ++c) {
    double scale = options.loss_scale;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(P);
    if (options.loss != Loss::kNone) {
      // Start from the plain least-squares solution; its residuals set the scale.
      SolverOptions plain;
      plain.solver = Solver::kCod;
      x = SolveLeastSquares(A, Y.col(c), penalty, plain).coefficients;
      if (scale <= 0) scale = std::max(1.4826 * internal::MedianAbs(A * x - Y.col(c)), 1e-300);
    }
    // With an automatic scale, alternate the robust fit with re-estimating
    // the scale from its residuals (1.4826 MAD): the least-squares start is
    // pulled towards the outliers, so its MAD overstates the noise.
    const int rounds = (options.loss != Loss::kNone && options.loss_scale <= 0) ? 6 : 1;
    for (int round = 0; round < rounds; ++round) {
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
      po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      for (Eigen::Index s = 0; s < S; ++s) {
        ceres::LossFunction* loss = nullptr;
        if (options.loss == Loss::kHuber) loss = new ceres::HuberLoss(scale);
        if (options.loss == Loss::kCauchy) loss = new ceres::CauchyLoss(scale);
        problem.AddResidualBlock(new LinearRow(rows.row(s).data(), P, Y(s, c)), loss, x.data());
      }
      if (auto* pb = internal::MakePenaltyBlock(penalty)) problem.AddResidualBlock(pb, nullptr, x.data());
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      if (!summary.IsSolutionUsable())
        throw hsh::Error("Ceres failed: " + summary.message);
      sol.iterations += static_cast<int>(summary.iterations.size());
      sol.message = summary.BriefReport();
      if (rounds > 1) {
        const double next = std::max(1.4826 * internal::MedianAbs(A * x - Y.col(c)), 1e-300);
        const bool settled = std::abs(next - scale) <= 0.02 * scale;
        scale = next;
        if (settled) break;
      }
    }
    sol.coefficients.col(c) = x;
  }
  return sol;
}

}  // namespace hshfit::internal
