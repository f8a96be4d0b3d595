// Per-fold normal equations: the fold designs are the rows of the whole
// design, and the weighted G_k, B_k, yy_k are those of the fold's rows.
#include "internal/fold_systems.h"

#include <gtest/gtest.h>

#include "hsh/basis.h"
#include "hshfit/design_matrix.h"
#include "hshfit/sampling.h"

namespace hshfit::internal {
namespace {

TEST(FoldSystems, FoldDesignsGramsAndRhsAreThoseOfEachFoldsRows) {
  SamplingOptions so;
  so.count = 500;
  so.seed = 11;
  const hsh::DirectionPairs x = Sample(Sampling::kUniform, so);
  const auto basis = hsh::MakeBasis(hsh::Family::kHalfDiffHsh, 4);
  const Eigen::Index S = x.size(), P = basis->size();
  // Three folds of unequal size, rows out of order, one empty.
  std::vector<std::vector<Eigen::Index>> rows(4);
  for (Eigen::Index s = S - 1; s >= 0; --s) rows[s % 7 == 0 ? 0 : (s % 3 == 0 ? 1 : 3)].push_back(s);
  const Eigen::MatrixXd A = BuildDesignMatrix(*basis, x);
  Eigen::MatrixXd Y(S, 2);
  Eigen::VectorXd w(S);
  for (Eigen::Index s = 0; s < S; ++s) {
    Y(s, 0) = std::cos(x.theta_i[s]) + x.phi_o[s];
    Y(s, 1) = std::sin(3 * x.theta_o[s]);
    w[s] = 1.0 + 0.5 * std::sin(double(s));
  }
  const std::vector<Eigen::MatrixXd> Ak = FoldDesigns(*basis, x, rows);
  ASSERT_EQ(Ak.size(), rows.size());
  for (const Eigen::VectorXd& weights : {Eigen::VectorXd(), w}) {
    const FoldGrams g = MakeFoldGrams(Ak, weights, rows);
    const FoldRhs b = MakeFoldRhs(Ak, Y, weights, rows);
    Eigen::MatrixXd G_total = Eigen::MatrixXd::Zero(P, P);
    for (size_t k = 0; k < rows.size(); ++k) {
      const Eigen::Index n = static_cast<Eigen::Index>(rows[k].size());
      Eigen::MatrixXd a(n, P), y(n, 2);
      Eigen::VectorXd wk = Eigen::VectorXd::Ones(n);
      for (Eigen::Index r = 0; r < n; ++r) {
        a.row(r) = A.row(rows[k][r]);
        y.row(r) = Y.row(rows[k][r]);
        if (weights.size()) wk[r] = weights[rows[k][r]];
      }
      // The fold's design is the whole design's rows, bit for bit (the
      // same basis evaluation per sample).
      EXPECT_EQ(Ak[k], a) << "fold " << k;
      const Eigen::MatrixXd aw = wk.asDiagonal() * a, yw = wk.asDiagonal() * y;
      // Sums of <= 500 products of O(1) terms in another order: rounding
      // ~1e-14 of the largest entry.
      const double tol = 1e-12 * std::max(1.0, (aw.transpose() * aw).cwiseAbs().maxCoeff());
      EXPECT_LE((g.G[k] - aw.transpose() * aw).cwiseAbs().maxCoeff(), tol) << "fold " << k;
      EXPECT_LE((b.B[k] - aw.transpose() * yw).cwiseAbs().maxCoeff(), tol) << "fold " << k;
      EXPECT_LE((b.yy[k] - yw.colwise().squaredNorm().transpose()).cwiseAbs().maxCoeff(), tol) << "fold " << k;
      EXPECT_EQ(g.G[k], g.G[k].transpose()) << "fold " << k;
      G_total += g.G[k];
    }
    EXPECT_EQ(g.total, G_total);
  }
  // SplitIntoFolds of the held design (the anisotropy test's): the same fold
  // rows, bit for bit, and the same Grams and right-hand sides.
  const FoldSystems f = SplitIntoFolds(A, Y, rows);
  ASSERT_EQ(f.A.size(), rows.size());
  Eigen::MatrixXd G_total = Eigen::MatrixXd::Zero(P, P);
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(f.A[k], Ak[k]) << "fold " << k;
    Eigen::MatrixXd y(rows[k].size(), 2);
    for (size_t r = 0; r < rows[k].size(); ++r) y.row(Eigen::Index(r)) = Y.row(rows[k][r]);
    EXPECT_EQ(f.Y[k], y) << "fold " << k;
    // As above: rounding ~1e-14 of the largest entry.
    const double tol = 1e-12 * std::max(1.0, (Ak[k].transpose() * Ak[k]).cwiseAbs().maxCoeff());
    EXPECT_LE((f.G[k] - Ak[k].transpose() * Ak[k]).cwiseAbs().maxCoeff(), tol) << "fold " << k;
    EXPECT_LE((f.B[k] - Ak[k].transpose() * y).cwiseAbs().maxCoeff(), tol) << "fold " << k;
    G_total += f.G[k];
  }
  EXPECT_EQ(f.G_total, G_total);
}

}  // namespace
}  // namespace hshfit::internal
