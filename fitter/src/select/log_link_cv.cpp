// Cross-validation of log-linked candidates (internal/log_link_cv.h).
#include "internal/log_link_cv.h"

#include <cmath>

#include "hshfit/design_matrix.h"
#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/regularisation.h"
#include "internal/log_link_fit.h"

namespace hshfit::internal {

LogLinkCv::LogLinkCv(const Measurements& data, const hsh::Basis& basis, Target target, const ScoreSetup& setup,
                     bool use_sigma)
    : data_(data), setup_(setup), target_(target), use_sigma_(use_sigma) {
  A_ = BuildDesignMatrix(basis, data.x);
  Y_ = TargetValues(data, target);
  cc_ = TargetFactor(data.x, target);
  R_ = PenaltyWeights(basis.index(), Regulariser::kSmoothness);
}

Eigen::MatrixXd LogLinkCv::Solve(const std::vector<Eigen::Index>& rows, int n, double lambda) const {
  const Eigen::Index S = static_cast<Eigen::Index>(rows.size());
  const Eigen::VectorXd w_all = TargetRowWeights(data_, target_, use_sigma_);
  Eigen::MatrixXd A(S, n);
  Eigen::MatrixXd Y(S, Y_.cols());
  Eigen::VectorXd w(w_all.size() ? S : 0);
  for (Eigen::Index r = 0; r < S; ++r) {
    A.row(r) = A_.row(rows[r]).head(n);
    Y.row(r) = Y_.row(rows[r]);
    if (w.size()) w[r] = w_all[rows[r]];
  }
  const Eigen::VectorXd penalty = (lambda * double(S)) * R_.head(n);
  Eigen::MatrixXd c(n, Y.cols());
  for (Eigen::Index ch = 0; ch < Y.cols(); ++ch)
    c.col(ch) = SolveLogLink(A, Y.col(ch), w, penalty, SolverOptions()).coefficients;
  return c;
}

std::vector<double> LogLinkCv::PrefixFoldErrors(int n, double lambda) const {
  const int K = setup_.n_folds;
  std::vector<double> err(K, 0.0);
  for (int k = 0; k < K; ++k) {
    std::vector<Eigen::Index> train;
    for (int j = 0; j < K; ++j)
      if (j != k) train.insert(train.end(), setup_.rows[j].begin(), setup_.rows[j].end());
    const Eigen::MatrixXd c = Solve(train, n, lambda);
    for (Eigen::Index s : setup_.rows[k]) {
      const Eigen::RowVectorXd eta = A_.row(s).head(n) * c;
      for (Eigen::Index ch = 0; ch < c.cols(); ++ch) {
        double f_hat = std::exp(eta[ch]);
        f_hat /= cc_[s];
        const double d = (f_hat - setup_.f(s, ch)) * setup_.inv_d(s, ch);
        err[k] += d * d;
      }
    }
  }
  return err;
}

Eigen::MatrixXd LogLinkCv::FitAll(int n, double lambda) const {
  std::vector<Eigen::Index> all(A_.rows());
  for (Eigen::Index s = 0; s < A_.rows(); ++s) all[s] = s;
  return Solve(all, n, lambda);
}

}  // namespace hshfit::internal
