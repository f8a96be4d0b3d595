#include "hshfit/design_matrix.h"

#include <cblas.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>

#include "hsh/error.h"
#include "internal/blas_threads.h"
#include "internal/huge_pages.h"

namespace hshfit {
namespace {

// Rows of [A_0, A_1, ...] for rows [r, r + n) into out (n x sum P_k),
// weighted by row_weight when given.
void EvaluateBlock(const std::vector<const hsh::Basis*>& bases, const hsh::DirectionPairs& x,
                   const Eigen::VectorXd& row_weight, Eigen::Index r, Eigen::Index n,
                   Eigen::Ref<Eigen::MatrixXd> out) {
  Eigen::Index col = 0;
  for (const hsh::Basis* b : bases) {
    b->Evaluate(x, r, n, out.middleCols(col, b->size()));
    col += b->size();
  }
  if (row_weight.size()) out = row_weight.segment(r, n).asDiagonal() * out;
}

using internal::SingleThreadedBlas;

// Lower triangle -> full symmetric.
void Symmetrise(Eigen::MatrixXd& G) { G.triangularView<Eigen::StrictlyUpper>() = G.transpose(); }

}  // namespace

int WorkerThreads() {
  if (const char* env = std::getenv("HSHFIT_THREADS")) {
    const int n = std::atoi(env);
    if (n >= 1) return n;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

Eigen::Index StreamBlockRows(Eigen::Index P) {
  return std::clamp<Eigen::Index>((Eigen::Index(1) << 20) / std::max<Eigen::Index>(P, 1), 256, 8192);
}

int RowBlockThreads(Eigen::Index n) {
  return static_cast<int>(std::min<Eigen::Index>(WorkerThreads(), std::max<Eigen::Index>(n / 256, 1)));
}

void ForEachRowBlock(Eigen::Index n, Eigen::Index block,
                     const std::function<void(Eigen::Index, Eigen::Index, int)>& body) {
  HSH_CHECK(block >= 1, "row block size must be positive");
  const int threads = RowBlockThreads(n);
  SingleThreadedBlas single;
  auto run = [&](Eigen::Index b, Eigen::Index e, int t) {
    for (Eigen::Index r = b; r < e; r += block) body(r, std::min(block, e - r), t);
  };
  if (threads <= 1) {
    run(0, n, 0);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(threads);
  const Eigen::Index per = (n + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    const Eigen::Index b = t * per, e = std::min(n, b + per);
    if (b >= e) break;
    pool.emplace_back([&, t, b, e] {
      try {
        run(b, e, t);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

Eigen::MatrixXd BuildDesignMatrix(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                  const Eigen::VectorXd& row_weight) {
  HSH_CHECK(row_weight.size() == 0 || row_weight.size() == x.size(), "row weights must have S entries");
  const Eigen::Index S = x.size(), P = basis.size();
  Eigen::MatrixXd A(S, P);
  internal::AdviseHugePages(A);
  const std::vector<const hsh::Basis*> bases{&basis};
  ForEachRowBlock(S, StreamBlockRows(P), [&](Eigen::Index r, Eigen::Index n, int) {
    EvaluateBlock(bases, x, row_weight, r, n, A.middleRows(r, n));
  });
  return A;
}

Eigen::MatrixXd Gram(const Eigen::MatrixXd& A) {
  const Eigen::Index S = A.rows(), P = A.cols();
  const int threads = RowBlockThreads(S);
  std::vector<Eigen::MatrixXd> part(threads, Eigen::MatrixXd::Zero(P, P));
  ForEachRowBlock(S, StreamBlockRows(P), [&](Eigen::Index r, Eigen::Index n, int t) {
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, int(P), int(n), 1.0, A.data() + r, int(S), 1.0,
                part[t].data(), int(P));
  });
  for (int t = 1; t < threads; ++t) part[0] += part[t];
  Symmetrise(part[0]);
  return part[0];
}

NormalEquations AccumulateNormalEquations(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                          const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight) {
  return AccumulateNormalEquations(std::vector<const hsh::Basis*>{&basis}, x, Y, row_weight);
}

NormalEquations AccumulateNormalEquations(const std::vector<const hsh::Basis*>& bases,
                                          const hsh::DirectionPairs& x, const Eigen::MatrixXd& Y,
                                          const Eigen::VectorXd& row_weight) {
  HSH_CHECK(Y.rows() == x.size(), "values must have S rows");
  HSH_CHECK(row_weight.size() == 0 || row_weight.size() == x.size(), "row weights must have S entries");
  const Eigen::Index S = x.size(), C = Y.cols();
  Eigen::Index P = 0;
  for (const hsh::Basis* b : bases) P += b->size();
  const int threads = RowBlockThreads(S);
  std::vector<NormalEquations> part(threads);
  for (auto& p : part) {
    p.G.setZero(P, P);
    p.B.setZero(P, C);
    p.yy.setZero(C);
  }
  const Eigen::Index block = StreamBlockRows(P);
  std::vector<Eigen::MatrixXd> Ab(threads), Yb(threads);
  ForEachRowBlock(S, block, [&](Eigen::Index r, Eigen::Index n, int t) {
    Eigen::MatrixXd& a = Ab[t];
    Eigen::MatrixXd& y = Yb[t];
    if (a.rows() != block) {
      a.resize(block, P);
      y.resize(block, C);
    }
    auto rows = a.topRows(n);
    EvaluateBlock(bases, x, row_weight, r, n, rows);
    y.topRows(n) = Y.middleRows(r, n);
    if (row_weight.size()) y.topRows(n) = row_weight.segment(r, n).asDiagonal() * y.topRows(n);
    NormalEquations& acc = part[t];
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, int(P), int(n), 1.0, a.data(), int(block), 1.0,
                acc.G.data(), int(P));
    if (C > 0)
      cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, int(P), int(C), int(n), 1.0, a.data(), int(block),
                  y.data(), int(block), 1.0, acc.B.data(), int(P));
    acc.yy += y.topRows(n).colwise().squaredNorm().transpose();
  });
  NormalEquations total = std::move(part[0]);
  for (int t = 1; t < threads; ++t) {
    total.G += part[t].G;
    total.B += part[t].B;
    total.yy += part[t].yy;
  }
  Symmetrise(total.G);
  total.n_samples = S;
  return total;
}

Eigen::MatrixXd PredictRows(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                            const Eigen::MatrixXd& coefficients, const Eigen::VectorXd& row_weight) {
  HSH_CHECK(coefficients.rows() == basis.size(), "coefficients must have P rows");
  HSH_CHECK(row_weight.size() == 0 || row_weight.size() == x.size(), "row weights must have S entries");
  const Eigen::Index S = x.size(), P = basis.size(), C = coefficients.cols();
  Eigen::MatrixXd out(S, C);
  const Eigen::Index block = StreamBlockRows(P);
  const int threads = RowBlockThreads(S);
  std::vector<Eigen::MatrixXd> Ab(threads);
  const std::vector<const hsh::Basis*> bases{&basis};
  ForEachRowBlock(S, block, [&](Eigen::Index r, Eigen::Index n, int t) {
    Eigen::MatrixXd& a = Ab[t];
    if (a.rows() != block) a.resize(block, P);
    EvaluateBlock(bases, x, row_weight, r, n, a.topRows(n));
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, int(n), int(C), int(P), 1.0, a.data(), int(block),
                coefficients.data(), int(P), 0.0, out.data() + r, int(S));
  });
  return out;
}

}  // namespace hshfit
