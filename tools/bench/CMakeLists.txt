# Optional Google Benchmark programs (HSH_BUILD_BENCHMARKS=ON). Run them through
# run_basis_bench.sh, which keeps the JSON results in results/ named by
# machine and date.
find_package(benchmark REQUIRED)

add_executable(basis_bench basis_bench.cpp)
target_link_libraries(basis_bench PRIVATE hsh::hsh benchmark::benchmark)
