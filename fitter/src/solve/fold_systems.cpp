#include "internal/fold_systems.h"

#include <cblas.h>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"

namespace hshfit::internal {
namespace {

// A^T A of a held n x P matrix (full symmetric): one BLAS dsyrk.
Eigen::MatrixXd GramOf(const Eigen::MatrixXd& a) {
  const Eigen::Index P = a.cols();
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(P, P);
  if (a.rows() > 0 && P > 0)
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, int(P), int(a.rows()), 1.0, a.data(), int(a.rows()), 0.0,
                G.data(), int(P));
  G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
  return G;
}

// w[rows] (empty w: empty).
Eigen::VectorXd Gather(const Eigen::VectorXd& w, const std::vector<Eigen::Index>& rows) {
  Eigen::VectorXd out;
  if (w.size() == 0) return out;
  out.resize(static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) out[r] = w[rows[r]];
  return out;
}

}  // namespace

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
    // Column by column (A is column major): each column's gather reads one
    // column of A in order, where row by row strides across all of them.
    for (Eigen::Index j = 0; j < P; ++j)
      for (Eigen::Index r = 0; r < n; ++r) a(r, j) = A(rows[k][r], j);
    for (Eigen::Index j = 0; j < C; ++j)
      for (Eigen::Index r = 0; r < n; ++r) y(r, j) = Y(rows[k][r], j);
    f.G[k] = GramOf(a);
    f.B[k] = a.transpose() * y;
    f.yy[k] = y.colwise().squaredNorm().transpose();
    f.G_total += f.G[k];
    f.B_total += f.B[k];
    f.yy_total += f.yy[k];
  }
  return f;
}

std::vector<Eigen::MatrixXd> FoldDesigns(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                         const std::vector<std::vector<Eigen::Index>>& rows) {
  std::vector<Eigen::MatrixXd> A(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const Eigen::Index n = static_cast<Eigen::Index>(rows[k].size());
    hsh::DirectionPairs xk(n);
    for (Eigen::Index r = 0; r < n; ++r) {
      const Eigen::Index s = rows[k][r];
      HSH_CHECK(s >= 0 && s < x.size(), "fold row out of range");
      xk.theta_i[r] = x.theta_i[s];
      xk.phi_i[r] = x.phi_i[s];
      xk.theta_o[r] = x.theta_o[s];
      xk.phi_o[r] = x.phi_o[s];
    }
    A[k] = BuildDesignMatrix(basis, xk);
  }
  return A;
}

FoldGrams MakeFoldGrams(const std::vector<Eigen::MatrixXd>& A, const Eigen::VectorXd& w,
                        const std::vector<std::vector<Eigen::Index>>& rows) {
  HSH_CHECK(A.size() == rows.size(), "one design per fold");
  const Eigen::Index P = A.empty() ? 0 : A.front().cols();
  FoldGrams g;
  g.G.resize(A.size());
  g.total = Eigen::MatrixXd::Zero(P, P);
  for (size_t k = 0; k < A.size(); ++k) {
    g.G[k] = w.size() == 0 ? GramOf(A[k]) : GramOf(Gather(w, rows[k]).asDiagonal() * A[k]);
    g.total += g.G[k];
  }
  return g;
}

FoldRhs MakeFoldRhs(const std::vector<Eigen::MatrixXd>& A, const Eigen::MatrixXd& Y, const Eigen::VectorXd& w,
                    const std::vector<std::vector<Eigen::Index>>& rows) {
  HSH_CHECK(A.size() == rows.size(), "one design per fold");
  const Eigen::Index P = A.empty() ? 0 : A.front().cols(), C = Y.cols();
  FoldRhs f;
  f.B.resize(A.size());
  f.yy.resize(A.size());
  f.B_total = Eigen::MatrixXd::Zero(P, C);
  f.yy_total = Eigen::VectorXd::Zero(C);
  for (size_t k = 0; k < A.size(); ++k) {
    const Eigen::Index n = static_cast<Eigen::Index>(rows[k].size());
    Eigen::MatrixXd y(n, C);
    for (Eigen::Index r = 0; r < n; ++r) y.row(r) = Y.row(rows[k][r]);
    if (w.size()) {
      const Eigen::VectorXd wk = Gather(w, rows[k]);
      y = wk.asDiagonal() * y;  // W_k Y_k
      f.B[k] = A[k].transpose() * (wk.asDiagonal() * y);
    } else {
      f.B[k] = A[k].transpose() * y;
    }
    f.yy[k] = y.colwise().squaredNorm().transpose();
    f.B_total += f.B[k];
    f.yy_total += f.yy[k];
  }
  return f;
}

}  // namespace hshfit::internal
