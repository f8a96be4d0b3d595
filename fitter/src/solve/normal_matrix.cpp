#include "internal/normal_matrix.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "hsh/error.h"

namespace hshfit::internal {
namespace {

// The tests of normal_matrix.h on a finished factor with pivots `d`.
RankCheck Check(bool factored, const Eigen::VectorXd& d, double rcond, const Eigen::MatrixXd& N, double accept) {
  RankCheck c;
  const Eigen::Index P = N.rows();
  const double top = N.diagonal().maxCoeff();
  c.factored = factored && d.size() == P && (d.array() > 0).all() && top > 0 && std::isfinite(top);
  if (!c.factored) return c;
  c.pivot_ratio = d.minCoeff() / top;
  c.rcond = rcond;
  c.full_rank = c.pivot_ratio >= accept && rcond >= kRankRatio / double(P);
  return c;
}

template <typename Factor>
Eigen::MatrixXd Inverse(const Factor& f, Eigen::Index P) {
  return f.solve(Eigen::MatrixXd::Identity(P, P));
}

}  // namespace

std::string RankCheck::Describe() const {
  std::ostringstream os;
  os.precision(2);
  if (!factored) {
    os << "a pivot of the factorisation is <= 0";
  } else {
    os << "pivot ratio " << pivot_ratio << ", rcond " << rcond;
  }
  os << " (rank threshold " << kRankRatio << " of the largest)";
  return os.str();
}

RankCheck CheckNormalMatrix(const Eigen::MatrixXd& N, Eigen::MatrixXd* L) {
  HSH_CHECK(N.rows() == N.cols() && N.rows() > 0, "normal matrix must be square and non-empty");
  const Eigen::LLT<Eigen::MatrixXd> llt(N);
  const bool ok = llt.info() == Eigen::Success;
  const Eigen::VectorXd d = llt.matrixLLT().diagonal().array().square();
  const RankCheck c = Check(ok, d, ok ? llt.rcond() : 0.0, N, kRankRatio);
  if (ok && L) *L = llt.matrixL();
  return c;
}

NormalSolution SolveNormalMatrix(const Eigen::MatrixXd& N, const Eigen::MatrixXd& B, Factorisation f,
                                 bool minimum_norm_fallback, bool want_inverse, double accept_ratio,
                                 double pinv_ratio) {
  HSH_CHECK(N.rows() == N.cols() && N.rows() == B.rows() && N.rows() > 0, "normal matrix and right-hand side shapes");
  HSH_CHECK(accept_ratio >= kRankRatio && pinv_ratio > 0, "rank thresholds");
  const Eigen::Index P = N.rows();
  NormalSolution s;
  if (f == Factorisation::kLlt) {
    const Eigen::LLT<Eigen::MatrixXd> llt(N);
    const bool ok = llt.info() == Eigen::Success;
    s.check = Check(ok, llt.matrixLLT().diagonal().array().square(), ok ? llt.rcond() : 0.0, N, accept_ratio);
    if (s.check.full_rank) {
      s.x = llt.solve(B);
      if (want_inverse) s.inverse = Inverse(llt, P);
    }
  } else {
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
    const bool ok = ldlt.info() == Eigen::Success;
    s.check = Check(ok, ldlt.vectorD(), ok ? ldlt.rcond() : 0.0, N, accept_ratio);
    if (s.check.full_rank) {
      s.x = ldlt.solve(B);
      if (want_inverse) s.inverse = Inverse(ldlt, P);
    }
  }
  if (s.check.full_rank) {
    s.rank = static_cast<int>(P);
    return s;
  }
  if (!minimum_norm_fallback) return s;
  // N^+ B = V diag(1/ev, kept) V^T B. Eigen's own solver (not LAPACK
  // through OpenBLAS): the fallback does not depend on the BLAS kernel.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(N);
  if (eig.info() != Eigen::Success) throw hsh::Error("normal matrix: eigen-decomposition failed (non-finite entries?)");
  const Eigen::VectorXd& ev = eig.eigenvalues();
  const double top = std::max(ev.maxCoeff(), 1e-300);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(P);
  for (Eigen::Index k = 0; k < P; ++k)
    if (ev[k] > pinv_ratio * top) {
      inv[k] = 1.0 / ev[k];
      ++s.rank;
    }
  const Eigen::MatrixXd& V = eig.eigenvectors();
  s.x = V * (inv.asDiagonal() * (V.transpose() * B));
  if (want_inverse) s.inverse = V * inv.asDiagonal() * V.transpose();
  s.fallback = true;
  return s;
}

}  // namespace hshfit::internal
