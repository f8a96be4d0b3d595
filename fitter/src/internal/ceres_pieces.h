// Private: what the two Ceres fits (solve/ceres_least_squares.cpp, the
// linear robust fit, and fit/log_link_fit.cpp, the log-linked fit) share:
// the Tikhonov penalty as residual rows, and the residual scale of a robust
// loss. Includes Ceres: only for those two files.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace hshfit::internal {

// r_k = w_k c_{idx_k} (w_k = sqrt(penalty_idx_k)) for the penalised
// coefficients of one parameter block of size p.
class PenaltyBlock final : public ceres::CostFunction {
 public:
  PenaltyBlock(std::vector<int> idx, std::vector<double> w, int p) : idx_(std::move(idx)), w_(std::move(w)), p_(p) {
    set_num_residuals(static_cast<int>(idx_.size()));
    mutable_parameter_block_sizes()->push_back(p);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* c = parameters[0];
    for (size_t k = 0; k < idx_.size(); ++k) residuals[k] = w_[k] * c[idx_[k]];
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + idx_.size() * p_, 0.0);
      for (size_t k = 0; k < idx_.size(); ++k) jacobians[0][k * p_ + idx_[k]] = w_[k];
    }
    return true;
  }

 private:
  std::vector<int> idx_;
  std::vector<double> w_;
  int p_;
};

// The penalty block of diag(penalty) (its positive entries), or nullptr
// when nothing is penalised; the Ceres problem that adds it owns it.
inline PenaltyBlock* MakePenaltyBlock(const Eigen::VectorXd& penalty) {
  std::vector<int> idx;
  std::vector<double> w;
  for (Eigen::Index j = 0; j < penalty.size(); ++j)
    if (penalty[j] > 0) {
      idx.push_back(static_cast<int>(j));
      w.push_back(std::sqrt(penalty[j]));
    }
  return idx.empty() ? nullptr : new PenaltyBlock(std::move(idx), std::move(w), static_cast<int>(penalty.size()));
}

// median |r_s| (the robust scale is 1.4826 times it).
inline double MedianAbs(Eigen::VectorXd r) {
  r = r.cwiseAbs();
  const Eigen::Index mid = r.size() / 2;
  std::nth_element(r.data(), r.data() + mid, r.data() + r.size());
  return r[mid];
}

}  // namespace hshfit::internal
