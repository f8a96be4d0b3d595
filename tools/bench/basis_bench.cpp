// Throughput of libhsh's basis evaluation (Google Benchmark):
// - HshBatch (all (N+1)^2 single HSH at a block of directions) against the
//   slow reference HshReference evaluating the same functions one by one,
//   in directions per second, with the batch's largest deviation from the
//   reference as an accuracy counter;
// - Basis::Evaluate (design-matrix rows) of isotropic-hsh and helmholtz-hsh
//   and of their Zernike counterparts zernike-iso and zernike-aniso (the seed
//   paper's evaluation-cost claim, docs/PAPER.md), in rows (direction pairs)
//   per second.
// Orders 4, 8 and 16. Run through run_basis_bench.sh.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "hsh/basis.h"
#include "hsh/hsh.h"

namespace {

constexpr int kDirections = 4096;  // a block of directions / pairs
constexpr int kReferenceDirections = 64;  // the reference is ~1000x slower
constexpr long long kMaxBlockValues = 16 << 20;  // 128 MB design-matrix block

struct Directions {
  std::vector<double> theta, phi;
};

Directions RandomDirections(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Directions d;
  for (int s = 0; s < count; ++s) {
    d.theta.push_back(std::acos(u(rng)));
    d.phi.push_back(2 * hsh::kPi * u(rng));
  }
  return d;
}

void BM_HshBatch(benchmark::State& state) {
  const int order = static_cast<int>(state.range(0));
  const Directions d = RandomDirections(kDirections, 1);
  std::vector<double> out(static_cast<size_t>(hsh::HshCount(order)) * kDirections);
  for (auto _ : state) {
    hsh::HshBatch(order, d.theta.data(), d.phi.data(), kDirections, out.data(), kDirections);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kDirections);
  // Accuracy beside time: the largest |batch - reference| over a few directions.
  double err = 0;
  for (int s = 0; s < kReferenceDirections; ++s) {
    for (int k = 0; k < hsh::HshCount(order); ++k) {
      int n, m;
      hsh::HshDegree(k, &n, &m);
      const double ref = hsh::HshReference(n, m, {d.theta[s], d.phi[s]});
      err = std::max(err, std::abs(out[static_cast<size_t>(k) * kDirections + s] - ref));
    }
  }
  state.counters["max_abs_err_vs_reference"] = err;
}

void BM_HshReference(benchmark::State& state) {
  const int order = static_cast<int>(state.range(0));
  const Directions d = RandomDirections(kReferenceDirections, 1);
  std::vector<double> out(hsh::HshCount(order));
  for (auto _ : state) {
    for (int s = 0; s < kReferenceDirections; ++s) {
      for (int n = 0; n <= order; ++n)
        for (int m = -n; m <= n; ++m)
          out[hsh::HshIndex(n, m)] = hsh::HshReference(n, m, {d.theta[s], d.phi[s]});
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kReferenceDirections);
}

// Rows of `basis` per second at 4096 pairs, fewer where the block would
// exceed kMaxBlockValues (helmholtz-hsh order 16 has 41905 columns).
void EvaluateRows(benchmark::State& state, const hsh::Basis& basis) {
  const int rows = static_cast<int>(std::min<long long>(kDirections, kMaxBlockValues / basis.size()));
  const Directions in = RandomDirections(rows, 2), out = RandomDirections(rows, 3);
  hsh::DirectionPairs x(rows);
  for (int s = 0; s < rows; ++s) x.set(s, {in.theta[s], in.phi[s]}, {out.theta[s], out.phi[s]});
  Eigen::MatrixXd a(rows, basis.size());
  for (auto _ : state) {
    basis.Evaluate(x, 0, rows, a);
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * rows);
  state.counters["rows"] = rows;
  state.SetLabel(basis.name());
}

void BM_BasisEvaluate(benchmark::State& state) {
  const auto family = static_cast<hsh::Family>(state.range(0));
  EvaluateRows(state, *hsh::MakeBasis(family, static_cast<int>(state.range(1))));
}

// The half/difference families with and without the theta_h warp (issue
// 17): warp_pct = 100 gamma (100: unwarped; the warp is one pow per pair).
void BM_HalfDiffEvaluate(benchmark::State& state) {
  const auto family = static_cast<hsh::Family>(state.range(0));
  const double gamma = double(state.range(2)) / 100;
  EvaluateRows(state, *hsh::MakeBasis(family, static_cast<int>(state.range(1)), hsh::Part::kReciprocal, gamma));
}

BENCHMARK(BM_HshBatch)->ArgName("order")->Arg(4)->Arg(8)->Arg(16);
BENCHMARK(BM_HshReference)->ArgName("order")->Arg(4)->Arg(8)->Arg(16);
BENCHMARK(BM_BasisEvaluate)
    ->ArgNames({"family", "order"})
    ->ArgsProduct({{static_cast<int>(hsh::Family::kIsotropicHsh),
                    static_cast<int>(hsh::Family::kHelmholtzHsh),
                    static_cast<int>(hsh::Family::kZernikeIso),
                    static_cast<int>(hsh::Family::kZernikeAniso)},
                   {4, 8, 16}});
BENCHMARK(BM_HalfDiffEvaluate)
    ->ArgNames({"family", "order", "warp_pct"})
    ->ArgsProduct({{static_cast<int>(hsh::Family::kHalfDiffHsh)}, {6, 8, 16}, {100, 50}})
    ->Args({static_cast<int>(hsh::Family::kHalfDiffHshAniso), 4, 100})
    ->Args({static_cast<int>(hsh::Family::kHalfDiffHshAniso), 4, 50});

}  // namespace

BENCHMARK_MAIN();
