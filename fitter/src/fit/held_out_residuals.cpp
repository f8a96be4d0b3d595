#include "internal/held_out_residuals.h"

#include <cblas.h>

#include <algorithm>
#include <memory>

#include "hsh/family.h"
#include "hshfit/cross_validation.h"
#include "hshfit/fit_target.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/design_matrix.h"
#include "hshfit/regularisation.h"
#include "hshfit/subset_basis.h"
#include "internal/parallel_for.h"
#include "internal/symmetric_eigen.h"

namespace hshfit::internal {
namespace {

// Rows per design block: bounds the block's memory (kChunk x K doubles, 66
// MB at K = 504), and large enough that each fold's share (~kChunk / 10
// rows) makes the BLAS products of both passes efficient: at 4096 rows,
// 410-row products ran at a fifth of the Gram's rate.
constexpr Eigen::Index kChunk = 16384;
// Eigenvalues of N_f below this fraction of the largest are dropped (as
// ComputeCoefficientStatistics does for the fit's own covariance).
constexpr double kRankTolerance = 1e-14;

// The basis whose functions are the model's, in its coefficients' order
// (its own basis, or the subset a pruned fit keeps), made once for every
// block; null when the model lists them in another order (then
// ModelDesignMatrix maps them per block).
std::unique_ptr<hsh::Basis> ModelFunctions(const Model& model) {
  auto basis = model.MakeBasis();
  if (basis->index() == model.index) return basis;
  auto subset = MakeSubsetBasis(model.family, model.order, model.index, model.theta_h_warp, model.caps);
  if (subset->index() == model.index) return subset;
  return nullptr;
}

// The design rows [begin, begin + n): the model's functions model the
// fitted target itself (y_hat = a^T c; f_hat = y_hat / k, model_evaluation.h).
Eigen::MatrixXd TargetDesign(const Model& model, const hsh::Basis* functions, const hsh::DirectionPairs& x,
                             Eigen::Index begin, Eigen::Index n) {
  return functions ? BuildDesignMatrix(*functions, x.Slice(begin, n)) : ModelDesignMatrix(model, x.Slice(begin, n));
}

// Calls fn(f, rows, A_f) for the samples of each fold f in each block of
// kChunk samples: their indices (into x) and design rows, unweighted.
template <typename Fn>
void ForEachFoldBlock(const Model& model, const hsh::Basis* functions, const hsh::DirectionPairs& x,
                      const std::vector<int>& fold, int F, const Fn& fn) {
  const Eigen::Index S = x.size();
  for (Eigen::Index begin = 0; begin < S; begin += kChunk) {
    const Eigen::Index n = std::min(kChunk, S - begin);
    const Eigen::MatrixXd A = TargetDesign(model, functions, x, begin, n);
    std::vector<std::vector<Eigen::Index>> local(F), rows(F);
    for (Eigen::Index r = 0; r < n; ++r) {
      local[fold[begin + r]].push_back(r);
      rows[fold[begin + r]].push_back(begin + r);
    }
    for (int f = 0; f < F; ++f)
      if (!rows[f].empty()) fn(f, rows[f], Eigen::MatrixXd(A(local[f], Eigen::all)));
  }
}

}  // namespace

HeldOutResiduals CrossValidatedResiduals(const Measurements& data, const FitOptions& options, const Model& model) {
  HeldOutResiduals out;
  const Eigen::Index S = data.size();
  const int K = model.n_coefficients(), C = model.n_channels();
  if (K > kMaxHeldOutCoefficients) {
    out.why_not = std::to_string(K) + " coefficients (held-out residuals are computed up to " +
                  std::to_string(kMaxHeldOutCoefficients) + ")";
    return out;
  }
  const bool isotropic = hsh::IsIsotropic(model.family);
  int n_groups = 0;
  IncidenceGroups(data.x, isotropic, &n_groups);
  const FoldKind kind =
      n_groups >= 2 && double(n_groups) * kMinSamplesPerIncidence <= double(S) ? FoldKind::kIncidence : FoldKind::kRandom;
  if (kind == FoldKind::kRandom && S < 2 * kFolds) {
    out.why_not = std::to_string(S) + " samples are too few for held-out residuals";
    return out;
  }
  out.fold = MakeFolds(data.x, kind, kFolds, isotropic, options.seed, &out.n_folds);
  const std::vector<int>& fold = out.fold;
  const int F = out.n_folds;
  out.folds = std::to_string(F) + " " + ToString(kind) + " folds";
  if (kind == FoldKind::kIncidence) out.n_incidences = n_groups;

  const Eigen::MatrixXd Y = TargetValues(data, options.target);
  const Eigen::VectorXd w = TargetRowWeights(data, options.target, options.use_sigma, 0);
  auto weight = [&](Eigen::Index s) { return w.size() ? w[s] : 1.0; };

  // Per-fold sums G_f (lower triangle, BLAS dsyrk), B_f (weighted rows), one
  // design block at a time.
  const auto functions = ModelFunctions(model);
  std::vector<Eigen::MatrixXd> G(F, Eigen::MatrixXd::Zero(K, K)), B(F, Eigen::MatrixXd::Zero(K, C));
  ForEachFoldBlock(model, functions.get(), data.x, fold, F,
                   [&](int f, const std::vector<Eigen::Index>& rows, Eigen::MatrixXd Aw) {
    Eigen::MatrixXd Yw = Y(rows, Eigen::all);
    for (Eigen::Index r = 0; r < Aw.rows(); ++r) {
      const double ws = weight(rows[r]);
      Aw.row(r) *= ws;
      Yw.row(r) *= ws;
    }
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, K, int(Aw.rows()), 1.0, Aw.data(), int(Aw.rows()), 1.0,
                G[f].data(), K);
    B[f].noalias() += Aw.transpose() * Yw;
  });
  Eigen::MatrixXd Gall = Eigen::MatrixXd::Zero(K, K), Ball = Eigen::MatrixXd::Zero(K, C);
  for (int f = 0; f < F; ++f) {
    Gall += G[f];
    Ball += B[f];
  }
  const Eigen::VectorXd penalty = (model.lambda * double(S)) * PenaltyWeights(model.index, options.regulariser);

  // Fold f's coefficients c_f and covariance Cov_f (1), overwriting G[f],
  // B[f]: the folds at once (each its own eigendecomposition).
  ParallelFor(F, WorkerThreads(), [&](int f) {
    Eigen::MatrixXd Gtr = Gall - G[f];
    Gtr.triangularView<Eigen::StrictlyUpper>() = Gtr.transpose();
    Eigen::MatrixXd N = Gtr;
    N.diagonal() += penalty;
    const SymmetricEigen e = EigenDecompose(N, true);
    const double evmax = e.values.maxCoeff();
    Eigen::VectorXd inv(K);
    for (int k = 0; k < K; ++k) inv[k] = evmax > 0 && e.values[k] > kRankTolerance * evmax ? 1.0 / e.values[k] : 0.0;
    const Eigen::MatrixXd Ninv = e.vectors * inv.asDiagonal() * e.vectors.transpose();
    B[f] = Ninv * (Ball - B[f]);
    G[f] = Ninv * Gtr * Ninv;
  });

  // Held-out residuals and leverages (1).
  out.residual.resize(S, C);
  out.leverage.resize(S);
  ForEachFoldBlock(model, functions.get(), data.x, fold, F,
                   [&](int f, const std::vector<Eigen::Index>& rows, Eigen::MatrixXd Af) {
    const Eigen::MatrixXd pred = Af * B[f];
    const int n = static_cast<int>(Af.rows());
    Eigen::MatrixXd AG(n, K);  // Af Cov_f: BLAS dgemm (both cores), the pass's bulk
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, K, K, 1.0, Af.data(), n, G[f].data(), K, 0.0,
                AG.data(), n);
    const Eigen::VectorXd h = AG.cwiseProduct(Af).rowwise().sum();
    for (std::size_t r = 0; r < rows.size(); ++r) {
      out.residual.row(rows[r]) = Y.row(rows[r]) - pred.row(Eigen::Index(r));
      out.leverage[rows[r]] = std::max(0.0, h[Eigen::Index(r)]);
    }
  });
  return out;
}

}  // namespace hshfit::internal
