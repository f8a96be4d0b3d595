# Optional Google Benchmark programs (HSH_BUILD_BENCHMARKS=ON). Run them through
# run_basis_bench.sh, which keeps the JSON results in results/ named by
# machine and date.
find_package(benchmark REQUIRED)

add_executable(basis_bench basis_bench.cpp)
target_link_libraries(basis_bench PRIVATE hshfit::hsh benchmark::benchmark)

# Stage-by-stage timing of one fit (plain program, no Google Benchmark).
add_executable(fit_stages fit_stages.cpp)
target_link_libraries(fit_stages PRIVATE hshfit::io)

# Fitter hot paths vs this machine's limits (Gram vs DGEMM, basis rows, TSQR,
# end-to-end fits); run through run_fit_bench.sh.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS_BENCH REQUIRED IMPORTED_TARGET openblas)
add_executable(fit_bench fit_bench.cpp)
target_link_libraries(fit_bench PRIVATE hshfit::io benchmark::benchmark PkgConfig::OPENBLAS_BENCH)
