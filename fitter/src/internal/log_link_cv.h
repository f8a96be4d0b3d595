// Private: the cross-validation score of a log-linked candidate of model
// selection (model_selection.h, "The link"), on the folds and score domain of
// the identity candidates (cv_problem.h).
//
// The fit of fold k minimises, per channel, the log link's objective
// (log_link_fit.h, (1)) over the other folds:
//   c_k = argmin sum_{s not in k} (w_s (exp(a_s . c) - y_s))^2 + S_-k lambda sum_j R_j c_j^2
// by Levenberg-Marquardt from the fold's own linear fit in log space
// (SolveLogLink's start), and its
// held-out error is the identity candidates' e_k with f_hat_s =
// exp(a_s . c_k) (divided by cos theta_i cos theta_o for brdf-coscos), so the
// two links are scored on the same samples by the same measure.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hsh/basis.h"
#include "hshfit/measurements.h"
#include "hshfit/model.h"
#include "internal/cv_problem.h"

namespace hshfit::internal {

class LogLinkCv {
 public:
  // `data` and `setup` must outlive the problem.
  LogLinkCv(const Measurements& data, const hsh::Basis& basis, Target target, const ScoreSetup& setup,
            bool use_sigma);
  // Per-fold errors e_k of the fits of the first n functions at `lambda`.
  std::vector<double> PrefixFoldErrors(int n, double lambda) const;
  // The fit of the first n functions on all samples (n x C coefficients).
  Eigen::MatrixXd FitAll(int n, double lambda) const;

 private:
  // The fit of the first n functions on the samples `rows` (n x C).
  Eigen::MatrixXd Solve(const std::vector<Eigen::Index>& rows, int n, double lambda) const;

  const Measurements& data_;
  const ScoreSetup& setup_;
  Target target_;
  bool use_sigma_;
  Eigen::MatrixXd A_;   // unweighted design, S x P
  Eigen::MatrixXd Y_;   // target values, S x C
  Eigen::VectorXd cc_;  // the target factor k (TargetFactor), y = k f
  Eigen::VectorXd R_;   // smoothness weights
};

}  // namespace hshfit::internal
