// fit_bench: the fitter's hot paths against this machine's limits, measured
// in the same run (tools/bench/run_fit_bench.sh keeps the JSON):
//   BM_FmaPeak/threads:T   512-bit FMA loop, the two-thread sanity check of
//                          PERF-NOTES (both vCPUs may share one core)
//   BM_Dgemm/n             OpenBLAS dgemm, its own threads (2 n^3 flops)
//   BM_DgemmTall/P         dgemm A^T A for the Gram's shape, 2 S P^2 flops
//   BM_Gram/P              hshfit::Gram (row split, single-threaded dsyrk per
//                          worker), S P^2 flops (the symmetric half)
//   BM_EigenRankUpdate/P   Eigen rankUpdate (the fitter's previous Gram)
//   BM_BasisRows/family/order  Basis::Evaluate rows per second, one thread
//   BM_Accumulate/family/order streamed normal equations (rows + Gram), threads
//   BM_Tsqr/family/order   streamed TSQR R factor
//   BM_Fit/family/order/solver  end-to-end hshfit::Fit (no checks)
// Counters: GFLOPS (flops / s) where defined, rows/s otherwise. S = 1e5.
#include <benchmark/benchmark.h>
#include <cblas.h>
#include <immintrin.h>

#include <Eigen/Core>
#include <random>
#include <thread>
#include <vector>

#include "hsh/basis.h"
#include "hshfit/design_matrix.h"
#include "hshfit/fit.h"
#include "hshfit/measurements.h"
#include "hshfit/sampling.h"
#include "hshfit/tsqr.h"

namespace {

constexpr Eigen::Index kS = 100000;

const hsh::DirectionPairs& Pairs() {
  static const hsh::DirectionPairs x = [] {
    hsh::DirectionPairs p(kS);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (Eigen::Index s = 0; s < kS; ++s) {
      // Uniform in solid angle on each hemisphere.
      p.set(s, {std::acos(u(rng)), 2 * M_PI * u(rng)}, {std::acos(u(rng)), 2 * M_PI * u(rng)});
    }
    return p;
  }();
  return x;
}

// 512-bit FMA chains, 12 independent accumulators per thread.
double FmaLoop(long iters) {
#ifdef __AVX512F__
  __m512d acc[12];
  for (int k = 0; k < 12; ++k) acc[k] = _mm512_set1_pd(1.0 + k * 1e-3);
  const __m512d a = _mm512_set1_pd(0.999999), b = _mm512_set1_pd(1e-7);
  for (long i = 0; i < iters; ++i)
    for (int k = 0; k < 12; ++k) acc[k] = _mm512_fmadd_pd(acc[k], a, b);
  double s = 0;
  for (int k = 0; k < 12; ++k) s += _mm512_reduce_add_pd(acc[k]);
  return s;
#else
  double acc[12] = {};
  for (long i = 0; i < iters; ++i)
    for (int k = 0; k < 12; ++k) acc[k] = acc[k] * 0.999999 + 1e-7;
  double s = 0;
  for (double v : acc) s += v;
  return s;
#endif
}

void BM_FmaPeak(benchmark::State& st) {
  const int threads = static_cast<int>(st.range(0));
  const long iters = 20000000;  // ~0.2 s per thread at 4.8 GFMA/s per lane group
  double flops = 0;
  for (auto _ : st) {
    std::vector<std::thread> pool;
    std::vector<double> out(threads);
    for (int t = 0; t < threads; ++t) pool.emplace_back([&, t] { out[t] = FmaLoop(iters); });
    for (auto& th : pool) th.join();
    benchmark::DoNotOptimize(out);
    flops += double(threads) * iters * 12 * 8 * 2;
  }
  st.counters["GFLOPS"] = benchmark::Counter(flops / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FmaPeak)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Dgemm(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n), b = Eigen::MatrixXd::Random(n, n);
  Eigen::MatrixXd c(n, n);
  for (auto _ : st) {
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, n, n, 1.0, a.data(), n, b.data(), n, 0.0, c.data(), n);
    benchmark::DoNotOptimize(c.data());
  }
  st.counters["GFLOPS"] = benchmark::Counter(2.0 * n * n * double(n) * st.iterations() / 1e9,
                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Dgemm)->Arg(2000)->Arg(4000)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_DgemmTall(benchmark::State& st) {
  const int P = static_cast<int>(st.range(0));
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(kS, P);
  Eigen::MatrixXd G(P, P);
  for (auto _ : st) {
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, P, P, int(kS), 1.0, A.data(), int(kS), A.data(), int(kS),
                0.0, G.data(), P);
    benchmark::DoNotOptimize(G.data());
  }
  st.counters["GFLOPS"] = benchmark::Counter(2.0 * kS * double(P) * P * st.iterations() / 1e9,
                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DgemmTall)->Arg(455)->Arg(1225)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Gram(benchmark::State& st) {
  const int P = static_cast<int>(st.range(0));
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(kS, P);
  for (auto _ : st) benchmark::DoNotOptimize(hshfit::Gram(A).data());
  st.counters["GFLOPS"] = benchmark::Counter(double(kS) * P * P * st.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Gram)->Arg(84)->Arg(455)->Arg(1225)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_EigenRankUpdate(benchmark::State& st) {
  const int P = static_cast<int>(st.range(0));
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(kS, P);
  for (auto _ : st) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(P, P);
    G.selfadjointView<Eigen::Lower>().rankUpdate(A.transpose());
    benchmark::DoNotOptimize(G.data());
  }
  st.counters["GFLOPS"] = benchmark::Counter(double(kS) * P * P * st.iterations() / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EigenRankUpdate)->Arg(455)->Arg(1225)->UseRealTime()->Unit(benchmark::kMillisecond);

// family: 0 helmholtz-hsh, 1 isotropic-hsh.
hsh::Family FamilyArg(int64_t f) { return f == 0 ? hsh::Family::kHelmholtzHsh : hsh::Family::kIsotropicHsh; }

void BM_BasisRows(benchmark::State& st) {
  const auto basis = hsh::MakeBasis(FamilyArg(st.range(0)), static_cast<int>(st.range(1)));
  const Eigen::Index block = hshfit::StreamBlockRows(basis->size());
  Eigen::MatrixXd out(block, basis->size());
  Eigen::Index r = 0;
  for (auto _ : st) {
    basis->Evaluate(Pairs(), r, block, out);
    benchmark::DoNotOptimize(out.data());
    r = (r + block) % (kS - block);
  }
  st.counters["rows/s"] = benchmark::Counter(double(block) * st.iterations(), benchmark::Counter::kIsRate);
  st.counters["P"] = basis->size();
}
BENCHMARK(BM_BasisRows)->Args({1, 12})->Args({0, 6})->Unit(benchmark::kMillisecond);

void BM_Accumulate(benchmark::State& st) {
  const auto basis = hsh::MakeBasis(FamilyArg(st.range(0)), static_cast<int>(st.range(1)));
  const Eigen::MatrixXd Y = Eigen::MatrixXd::Random(kS, 1);
  const double P = basis->size();
  for (auto _ : st) benchmark::DoNotOptimize(hshfit::AccumulateNormalEquations(*basis, Pairs(), Y).G.data());
  st.counters["GFLOPS"] = benchmark::Counter(double(kS) * P * P * st.iterations() / 1e9, benchmark::Counter::kIsRate);
  st.counters["P"] = P;
}
BENCHMARK(BM_Accumulate)->Args({1, 12})->Args({0, 6})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Tsqr(benchmark::State& st) {
  const auto basis = hsh::MakeBasis(FamilyArg(st.range(0)), static_cast<int>(st.range(1)));
  const Eigen::MatrixXd Y = Eigen::MatrixXd::Random(kS, 1);
  const double P = basis->size();
  for (auto _ : st) benchmark::DoNotOptimize(hshfit::TsqrFactorise({basis.get()}, Pairs(), Y).R.data());
  st.counters["GFLOPS"] = benchmark::Counter(2.0 * kS * P * P * st.iterations() / 1e9, benchmark::Counter::kIsRate);
  st.counters["P"] = P;
}
BENCHMARK(BM_Tsqr)->Args({1, 12})->Args({0, 6})->UseRealTime()->Unit(benchmark::kMillisecond);

// solver: 0 llt, 1 tsqr, 2 qr.
void BM_Fit(benchmark::State& st) {
  hshfit::Measurements data;
  data.x = Pairs();
  data.channels = {"value"};
  data.value.resize(kS, 1);
  for (Eigen::Index s = 0; s < kS; ++s) data.value(s, 0) = 0.3 + 0.1 * std::cos(data.x.theta_i[s] - data.x.theta_o[s]);
  hshfit::FitOptions o;
  o.family = FamilyArg(st.range(0));
  o.order = static_cast<int>(st.range(1));
  const hshfit::Solver solvers[] = {hshfit::Solver::kLlt, hshfit::Solver::kTsqr, hshfit::Solver::kQr};
  o.solver.solver = solvers[st.range(2)];
  o.physical_checks = false;
  for (auto _ : st) benchmark::DoNotOptimize(hshfit::Fit(data, o).model.coefficients.data());
}
BENCHMARK(BM_Fit)->Args({1, 12, 0})->Args({1, 12, 1})->Args({0, 6, 0})->Args({0, 6, 1})
    ->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
