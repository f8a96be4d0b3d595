#include "internal/nonreciprocal_energy.h"

#include <Eigen/Dense>
#include <algorithm>

#include "hsh/basis.h"
#include "hsh/error.h"
#include "internal/normal_matrix.h"
#include "internal/symmetric_eigen.h"

namespace hshfit::internal {
namespace {

// Eigenvalues below this fraction of the scale count as zero in the
// pseudo-inverses of the check (nonreciprocal_energy.h).
constexpr double kDropRatio = 1e-12;

// sum_k ||row k of V^T R||^2 / ev_k over the eigenpairs of the symmetric S
// with ev_k > kDropRatio scale (scale <= 0: S's largest eigenvalue):
// trace(R^T S^+ R), truncated.
double TruncatedQuadraticForm(const Eigen::MatrixXd& S, const Eigen::MatrixXd& R, double scale) {
  const SymmetricEigen eig = EigenDecompose(S, true);
  if (scale <= 0) scale = eig.values.maxCoeff();
  const Eigen::MatrixXd z = eig.vectors.transpose() * R;
  double sum = 0;
  for (Eigen::Index k = 0; k < eig.values.size(); ++k)
    if (eig.values[k] > kDropRatio * scale) sum += z.row(k).squaredNorm() / eig.values[k];
  return sum;
}

}  // namespace

int ComplementCheckOrder(hsh::Family family, int order, int P) {
  if (hsh::BasisSize(family, order, hsh::Part::kComplement) <= 0) return -1;
  if (P + hsh::BasisSize(family, order, hsh::Part::kComplement) <= kFullComplementSize) return order;
  for (int n = order; n >= 0; --n) {
    const int Pc = hsh::BasisSize(family, n, hsh::Part::kComplement);
    if (Pc > 0 && kComplementShare * Pc <= P && P + Pc <= kMaxComplementCheckSize) return n;
  }
  return -1;
}

double NonreciprocalEnergyFraction(const NormalEquations& joint, int P, const Eigen::VectorXd& penalty,
                                   const Eigen::VectorXd& complement_penalty, double rss) {
  const Eigen::Index K = joint.G.rows(), Pc = K - P, C = joint.B.cols();
  HSH_CHECK(joint.G.cols() == K && joint.B.rows() == K && P > 0 && Pc > 0, "non-reciprocal check: joint sums shape");
  HSH_CHECK(penalty.size() == P && complement_penalty.size() == Pc, "non-reciprocal check: penalty sizes");
  const double yy = joint.yy.sum();
  Eigen::MatrixXd Nf = joint.G;
  Nf.diagonal().head(P) += penalty;
  Nf.diagonal().tail(Pc) += complement_penalty;
  // lambda_max(N_f) lies in [max diag, K max diag]: the diagonal sets the
  // scale of the drop threshold without an eigen-decomposition of N_f.
  const double scale = Nf.diagonal().maxCoeff();
  double explained = 0;
  Eigen::MatrixXd L;
  const RankCheck check = CheckNormalMatrix(Nf.topLeftCorner(P, P), &L);
  if (check.full_rank) {
    // [W, u] = L^-1 [G_BC, b_B]: G_CB N^-1 G_BC = W^T W, b_B^T N^-1 b_B =
    // ||u||^2, r = b_C - W^T u.
    Eigen::MatrixXd Wu(P, Pc + C);
    Wu << Nf.topRightCorner(P, Pc), joint.B.topRows(P);
    L.triangularView<Eigen::Lower>().solveInPlace(Wu);
    const auto W = Wu.leftCols(Pc);
    const auto u = Wu.rightCols(C);
    Eigen::MatrixXd M = Nf.bottomRightCorner(Pc, Pc);
    M.selfadjointView<Eigen::Lower>().rankUpdate(W.transpose(), -1.0);
    const Eigen::MatrixXd r = joint.B.bottomRows(Pc) - W.transpose() * u;
    explained = u.squaredNorm() + TruncatedQuadraticForm(M, r, scale);
  } else {
    explained = TruncatedQuadraticForm(Nf, joint.B, 0.0);  // the whole N_f, relative to its own largest
  }
  const double rss_full = std::max(0.0, yy - explained);
  return std::max(0.0, rss - rss_full) / std::max(yy, 1e-300);
}

}  // namespace hshfit::internal
