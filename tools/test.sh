#!/usr/bin/env bash
# README command 2 (and .ci/run): install what is missing, build everything
# and run the whole test suite with ctest, then the numerical tests under a
# second OpenBLAS kernel. With CI=true it also builds the
# fitter tests with AddressSanitizer + UndefinedBehaviorSanitizer and runs
# the bad-input and random-corruption tests (and the CLI's bad-input sweep)
# under them.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=$(nproc)
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$JOBS"
ctest --test-dir "$BUILD_DIR" -j"$JOBS" --output-on-failure --timeout 600
# Rounding must not decide a test (issue 14): the solver, normal-matrix, TSQR,
# fit and regularisation tests again under an OpenBLAS kernel other than the
# environment's (a fresh machine may pick any of unset, Haswell, Zen,
# Sandybridge, Cooperlake). Always run, not only in CI.
ALT_CORETYPE=Sandybridge
[ "${OPENBLAS_CORETYPE:-}" = Sandybridge ] && ALT_CORETYPE=Zen
echo "fitter numerical tests under OPENBLAS_CORETYPE=$ALT_CORETYPE"
OPENBLAS_CORETYPE=$ALT_CORETYPE "$BUILD_DIR/tests/fitter_tests" --gtest_brief=1 \
  --gtest_filter='Solver.*:EverySolver*:NormalMatrix.*:Tsqr*:Fit.*:FitSums*:Regular*:CrossValidation.*:Penalty.*'
if [ "${CI:-}" = "true" ] || [ "${HSH_SANITIZE_TESTS:-}" = "1" ]; then
  cmake -S . -B "$BUILD_DIR-asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHSH_SANITIZE=ON \
    -DHSH_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build "$BUILD_DIR-asan" -j"$JOBS" --target fitter_tests cli_tests
  # cli_tests runs the sanitized hshfit of the same build (the bad-input sweep).
  for t in fitter_tests cli_tests; do
    ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp" UBSAN_OPTIONS=print_stacktrace=1 \
      "$BUILD_DIR-asan/tests/$t" --gtest_filter='*Corrupt*:*BadInput*:*Malformed*'
  done
fi
