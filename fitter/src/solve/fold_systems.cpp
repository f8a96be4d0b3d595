#include "internal/fold_systems.h"

namespace hshfit::internal {

FoldSystems SplitIntoFolds(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y,
                           const std::vector<std::vector<Eigen::Index>>& rows) {
  const Eigen::Index P = A.cols(), C = Y.cols();
  const size_t K = rows.size();
  FoldSystems f;
  f.A.resize(K);
  f.Y.resize(K);
  f.G.resize(K);
  f.B.resize(K);
  f.yy.resize(K);
  f.G_total = Eigen::MatrixXd::Zero(P, P);
  f.B_total = Eigen::MatrixXd::Zero(P, C);
  f.yy_total = Eigen::VectorXd::Zero(C);
  for (size_t k = 0; k < K; ++k) {
    const Eigen::Index n = static_cast<Eigen::Index>(rows[k].size());
    Eigen::MatrixXd& a = f.A[k];
    Eigen::MatrixXd& y = f.Y[k];
    a.resize(n, P);
    y.resize(n, C);
    for (Eigen::Index r = 0; r < n; ++r) {
      a.row(r) = A.row(rows[k][r]);
      y.row(r) = Y.row(rows[k][r]);
    }
    f.G[k] = Eigen::MatrixXd::Zero(P, P);
    f.G[k].selfadjointView<Eigen::Lower>().rankUpdate(a.transpose());
    f.G[k].triangularView<Eigen::StrictlyUpper>() = f.G[k].transpose();
    f.B[k] = a.transpose() * y;
    f.yy[k] = y.colwise().squaredNorm().transpose();
    f.G_total += f.G[k];
    f.B_total += f.B[k];
    f.yy_total += f.yy[k];
  }
  return f;
}

}  // namespace hshfit::internal
