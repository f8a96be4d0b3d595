#include "hshfit/design_matrix.h"

#include <algorithm>
#include <cstdlib>
#include <thread>
#include <vector>

#include "hsh/error.h"

namespace hshfit {
namespace {

// Rows per block: large enough for BLAS-3 efficiency in the Gram update,
// small enough that a block (rows x P doubles) stays in L2/L3.
Eigen::Index BlockRows(Eigen::Index P) { return std::clamp<Eigen::Index>(262144 / std::max<Eigen::Index>(P, 1), 64, 4096); }

// Runs body(begin, count) over contiguous row ranges on the worker threads.
template <typename Body>
void ParallelRows(Eigen::Index n, Body body) {
  const int threads = static_cast<int>(std::min<Eigen::Index>(WorkerThreads(), std::max<Eigen::Index>(n / 256, 1)));
  if (threads <= 1) {
    body(0, n, 0);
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
        body(b, e - b, t);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace

int WorkerThreads() {
  if (const char* env = std::getenv("HSHFIT_THREADS")) {
    const int n = std::atoi(env);
    if (n >= 1) return n;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

Eigen::MatrixXd BuildDesignMatrix(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                  const Eigen::VectorXd& row_weight) {
  HSH_CHECK(row_weight.size() == 0 || row_weight.size() == x.size(), "row weights must have S entries");
  const Eigen::Index S = x.size(), P = basis.size();
  Eigen::MatrixXd A(S, P);
  const Eigen::Index block = BlockRows(P);
  ParallelRows(S, [&](Eigen::Index begin, Eigen::Index count, int) {
    for (Eigen::Index r = begin; r < begin + count; r += block) {
      const Eigen::Index n = std::min(block, begin + count - r);
      auto rows = A.middleRows(r, n);
      basis.Evaluate(x, r, n, rows);
      if (row_weight.size()) rows = row_weight.segment(r, n).asDiagonal() * rows;
    }
  });
  return A;
}

NormalEquations AccumulateNormalEquations(const hsh::Basis& basis, const hsh::DirectionPairs& x,
                                          const Eigen::MatrixXd& Y, const Eigen::VectorXd& row_weight) {
  HSH_CHECK(Y.rows() == x.size(), "values must have S rows");
  HSH_CHECK(row_weight.size() == 0 || row_weight.size() == x.size(), "row weights must have S entries");
  const Eigen::Index S = x.size(), P = basis.size(), C = Y.cols();
  const int threads = WorkerThreads();
  std::vector<NormalEquations> part(threads);
  for (auto& p : part) {
    p.G.setZero(P, P);
    p.B.setZero(P, C);
    p.yy.setZero(C);
  }
  const Eigen::Index block = BlockRows(P);
  ParallelRows(S, [&](Eigen::Index begin, Eigen::Index count, int t) {
    Eigen::MatrixXd Ab(block, P);
    Eigen::MatrixXd Yb(block, C);
    NormalEquations& acc = part[t];
    for (Eigen::Index r = begin; r < begin + count; r += block) {
      const Eigen::Index n = std::min(block, begin + count - r);
      auto rows = Ab.topRows(n);
      basis.Evaluate(x, r, n, rows);
      Yb.topRows(n) = Y.middleRows(r, n);
      if (row_weight.size()) {
        rows = row_weight.segment(r, n).asDiagonal() * rows;
        Yb.topRows(n) = row_weight.segment(r, n).asDiagonal() * Yb.topRows(n);
      }
      acc.G.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
      acc.B.noalias() += rows.transpose() * Yb.topRows(n);
      acc.yy += Yb.topRows(n).colwise().squaredNorm().transpose();
    }
  });
  NormalEquations total = part[0];
  for (int t = 1; t < threads; ++t) {
    total.G += part[t].G;
    total.B += part[t].B;
    total.yy += part[t].yy;
  }
  total.G.triangularView<Eigen::StrictlyUpper>() = total.G.transpose();
  total.n_samples = S;
  return total;
}

}  // namespace hshfit
