#include "hshfit/tsqr.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "hsh/error.h"
#include "hshfit/design_matrix.h"

extern "C" {
// LAPACK (OpenBLAS): QR of [A; B], A n x n upper triangular, B m x n with its
// last l rows upper trapezoidal; A <- R, B <- Householder vectors.
void dtpqrt_(const int* m, const int* n, const int* l, const int* nb, double* a, const int* lda, double* b,
             const int* ldb, double* t, const int* ldt, double* work, int* info);
}

namespace hshfit {
namespace {

// Scratch for dtpqrt's block reflectors.
struct TpqrtWork {
  std::vector<double> t, work;
};

// R <- R factor of [R; B(0:m, :)], B (m x n, leading dimension ldb) destroyed;
// `l` trailing rows of B upper trapezoidal (0: rectangular).
void Absorb(Eigen::MatrixXd& R, double* B, int m, int ldb, int l, TpqrtWork& w) {
  const int n = static_cast<int>(R.cols());
  if (m == 0 || n == 0) return;
  const int nb = std::max(1, std::min(n, 32));
  w.t.resize(static_cast<size_t>(nb) * n);
  w.work.resize(static_cast<size_t>(nb) * n);
  const int lda = n;
  int info = 0;
  dtpqrt_(&m, &n, &l, &nb, R.data(), &lda, B, &ldb, w.t.data(), &nb, w.work.data(), &info);
  HSH_CHECK(info == 0, "dtpqrt failed (argument " + std::to_string(-info) + ")");
}

// Merges the per-thread factors into part[0].
TsqrFactor Merge(std::vector<Eigen::MatrixXd>& part, Eigen::Index K, Eigen::Index rows) {
  TpqrtWork w;
  for (size_t t = 1; t < part.size(); ++t) {
    const int n = static_cast<int>(part[t].rows());
    Absorb(part[0], part[t].data(), n, n, n, w);
  }
  TsqrFactor f;
  f.R = std::move(part[0]);
  f.R.triangularView<Eigen::StrictlyLower>().setZero();
  f.n_columns = K;
  f.n_rows = rows;
  return f;
}

// TSQR of the S x (K + C) rows produced block by block by fill(r, m, out).
template <typename Fill>
TsqrFactor Factorise(Eigen::Index S, Eigen::Index K, Eigen::Index C, Fill fill) {
  const Eigen::Index n = K + C;
  const int threads = RowBlockThreads(S);
  std::vector<Eigen::MatrixXd> part(threads, Eigen::MatrixXd::Zero(n, n));
  std::vector<Eigen::MatrixXd> block(threads);
  std::vector<TpqrtWork> work(threads);
  const Eigen::Index rows = StreamBlockRows(n);
  ForEachRowBlock(S, rows, [&](Eigen::Index r, Eigen::Index m, int t) {
    Eigen::MatrixXd& a = block[t];
    if (a.rows() != rows) a.resize(rows, n);
    fill(r, m, a);
    Absorb(part[t], a.data(), static_cast<int>(m), static_cast<int>(rows), 0, work[t]);
  });
  return Merge(part, K, S);
}

}  // namespace

TsqrFactor TsqrFactorise(const std::vector<const hsh::Basis*>& bases, const hsh::DirectionPairs& x,
                         const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight) {
  HSH_CHECK(Y.rows() == x.size(), "values must have S rows");
  HSH_CHECK(row_weight.size() == 0 || row_weight.size() == x.size(), "row weights must have S entries");
  Eigen::Index K = 0;
  for (const hsh::Basis* b : bases) K += b->size();
  const Eigen::Index C = Y.cols();
  return Factorise(x.size(), K, C, [&](Eigen::Index r, Eigen::Index m, Eigen::MatrixXd& a) {
    Eigen::Index col = 0;
    for (const hsh::Basis* b : bases) {
      b->Evaluate(x, r, m, a.block(0, col, m, b->size()));
      col += b->size();
    }
    a.block(0, K, m, C) = Y.middleRows(r, m);
    if (row_weight.size()) a.topRows(m) = row_weight.segment(r, m).asDiagonal() * a.topRows(m);
  });
}

TsqrFactor TsqrFactorise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Y) {
  HSH_CHECK(A.rows() == Y.rows(), "design matrix and values have different row counts");
  const Eigen::Index K = A.cols(), C = Y.cols();
  return Factorise(A.rows(), K, C, [&](Eigen::Index r, Eigen::Index m, Eigen::MatrixXd& a) {
    a.block(0, 0, m, K) = A.middleRows(r, m);
    a.block(0, K, m, C) = Y.middleRows(r, m);
  });
}

void TsqrCombine(TsqrFactor* f, const TsqrFactor& other) {
  HSH_CHECK(f->R.rows() == other.R.rows() && f->R.cols() == other.R.cols() && f->n_columns == other.n_columns,
            "TSQR: factors of different shapes cannot be combined");
  Eigen::MatrixXd below = other.R;
  const int n = static_cast<int>(below.rows());
  TpqrtWork w;
  Absorb(f->R, below.data(), n, n, n, w);
  f->R.triangularView<Eigen::StrictlyLower>().setZero();
  f->n_rows += other.n_rows;
}

Solution TsqrSolve(const TsqrFactor& f, Eigen::Index P, const Eigen::VectorXd& penalty) {
  const Eigen::Index K = f.n_columns, C = f.R.cols() - K;
  HSH_CHECK(P >= 1 && P <= K, "TSQR: P must be in [1, K]");
  HSH_CHECK(penalty.size() == 0 || penalty.size() == P, "penalty must have P entries");
  // [R11 z] for the first P columns, then the Tikhonov rows.
  Eigen::MatrixXd R(P + C, P + C);
  R.setZero();
  R.topLeftCorner(P, P) = f.R.topLeftCorner(P, P);
  R.topRightCorner(P, C) = f.R.block(0, K, P, C);
  Eigen::Index extra = 0;
  for (Eigen::Index j = 0; j < penalty.size(); ++j) extra += penalty[j] > 0;
  if (extra > 0) {
    Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(extra, P + C);
    Eigen::Index k = 0;
    for (Eigen::Index j = 0; j < P; ++j)
      if (penalty[j] > 0) rows(k++, j) = std::sqrt(penalty[j]);
    TpqrtWork w;
    Absorb(R, rows.data(), static_cast<int>(extra), static_cast<int>(extra), 0, w);
  }
  const auto R11 = R.topLeftCorner(P, P).triangularView<Eigen::Upper>();
  const Eigen::VectorXd d = R.diagonal().head(P).cwiseAbs();
  if (!(d.minCoeff() > 0) || !d.allFinite())
    throw hsh::Error("TSQR: the design is rank deficient (a zero pivot in R): give a positive "
                     "penalty (FitOptions: lambda > 0, lambda_rule gcv or cv), or a rank-revealing solver "
                     "(SolverOptions::solver cod or svd)");
  Solution sol;
  sol.coefficients = R11.solve(R.topRightCorner(P, C));
  return sol;
}

void TsqrNormalEquations(const TsqrFactor& f, Eigen::Index P, Eigen::MatrixXd* G, Eigen::MatrixXd* B,
                         Eigen::VectorXd* yy) {
  const Eigen::Index K = f.n_columns, C = f.R.cols() - K;
  HSH_CHECK(P >= 0 && P <= K, "TSQR: P must be in [0, K]");
  const Eigen::MatrixXd R11 = f.R.topLeftCorner(P, P).triangularView<Eigen::Upper>();
  if (G) {
    G->setZero(P, P);
    G->selfadjointView<Eigen::Lower>().rankUpdate(R11.transpose());
    G->triangularView<Eigen::StrictlyUpper>() = G->transpose();
  }
  if (B) *B = R11.transpose() * f.R.block(0, K, P, C);
  if (yy) *yy = f.R.rightCols(C).colwise().squaredNorm().transpose();
}

}  // namespace hshfit
