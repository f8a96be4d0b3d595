#!/usr/bin/env bash
# Fitter performance in one run (docs/PERFORMANCE.md): the two-thread FMA
# sanity check, fit_bench (Gram vs DGEMM of the same OpenBLAS, basis rows,
# TSQR, end-to-end fits), then end-to-end `hshfit fit` against the numpy/scipy
# baseline (tools/numpy_baseline.py) on the same files, the large streaming
# fits with peak RSS, and a GCV sweep vs a single fit.
#
# Usage: tools/bench/run_fit_bench.sh [quick|full]
#   quick (default): S = 1e5 comparisons and S = 1e6 at 455 coefficients.
#   full: also S = 1e7 at 1225 coefficients (several minutes, ~0.5 GB file).
# Environment: BUILD_DIR (default <repo>/build-bench), WORK (scratch directory,
# default /tmp/hshfit-fit-bench). OPENBLAS_CORETYPE is left as set: the run
# prints it, and numpy uses the same OpenBLAS under the same setting.
# Results: tools/bench/results/fit-<host>-<date>.{json,log}.
set -euo pipefail

mode="${1:-quick}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$repo/build-bench}"
work="${WORK:-/tmp/hshfit-fit-bench}"
py=/usr/bin/python3  # Debian's, with python3-numpy/scipy/h5py (tools/setup.sh)
mkdir -p "$work" "$here/results"
stem="$here/results/fit-$(hostname -s)-$(date +%Y-%m-%d)"
log="$stem.log"
: >"$log"
say() { echo "$*" | tee -a "$log"; }

cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHSH_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" --target hshfit fit_bench fit_stages -j "$(nproc)" >/dev/null
hshfit="$build/fitter/hshfit"
bench="$build/tools/bench/fit_bench"

say "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
say "OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE-<unset>} OPENBLAS_L2_SIZE=${OPENBLAS_L2_SIZE-<unset>}"
say "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
fma() { "$bench" --benchmark_filter='BM_FmaPeak' 2>/dev/null | awk '/BM_FmaPeak/ {print $1, $NF}' | tr '\n' ' '; }
say "FMA check (GFLOP/s, 1 and 2 threads; two threads ~2x one unless both vCPUs share a core): $(fma)"

"$bench" --benchmark_filter='Dgemm|Gram|RankUpdate|BasisRows|Accumulate|Tsqr' \
  --benchmark_out="$stem.json" --benchmark_out_format=json 2>&1 | tee -a "$log" >&2
say "FMA check after fit_bench: $(fma)"

# seconds and peak RSS (MB) of a command: "wall rss"
timed() { /usr/bin/time -f "%e %M" -o "$work/time.txt" "$@" >"$work/out.txt" 2>"$work/err.txt" || {
  cat "$work/err.txt" >&2; return 1; }; awk '{printf "%s %.0f", $1, $2 / 1024}' "$work/time.txt"; }

synth() {  # FILE SAMPLES MODEL
  [ -s "$1" ] || "$hshfit" synth --model "$3" --samples "$2" --noise 0.01 --seed 1 -o "$1" --json >/dev/null
}
synth "$work/iso-1e5.h5" 100000 cook-torrance
synth "$work/aniso-1e5.h5" 100000 cook-torrance-aniso

say ""
say "| case | hshfit solver | hshfit s | numpy lstsq s | numpy A.T@A+cho s | lstsq / hshfit | normal / hshfit | coef rel diff (lstsq) | peak RSS MB |"
say "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
for c in "iso-1e5 isotropic-hsh 12" "aniso-1e5 helmholtz-hsh 6"; do
  set -- $c
  file="$work/$1.h5"
  for solver in llt tsqr qr; do
    read -r t rss < <(timed "$hshfit" fit "$file" --basis "$2" --order "$3" --solver "$solver" --no-checks \
      --quiet -o "$work/model-$solver.h5" && echo)
    eval "t_$solver=$t rss_$solver=$rss"
  done
  # numpy on the llt model's columns; coefficients compared with it.
  "$py" "$repo/tools/numpy_baseline.py" "$file" "$work/model-llt.h5" --json >"$work/np.json"
  for solver in llt tsqr qr; do
    eval "t=\$t_$solver rss=\$rss_$solver"
    "$py" - "$work/np.json" "$1 order $3" "$solver" "$t" "$rss" <<'PY' | tee -a "$log"
import json, sys
d = json.load(open(sys.argv[1])); t = float(sys.argv[4])
print(f"| {sys.argv[2]} (P={d['P']}) | {sys.argv[3]} | {t:.2f} | {d['lstsq_total_s']:.2f} | {d['normal_total_s']:.2f} | "
      f"{d['lstsq_total_s'] / t:.1f}x | {d['normal_total_s'] / t:.1f}x | {d['lstsq_rel_diff_vs_hshfit']:.1e} | {sys.argv[5]} |")
PY
  done
done
say "FMA check after the S = 1e5 comparison: $(fma)"

say ""
say "stages (fit_stages, S = 1e5, default checks on):"
for c in "iso-1e5 isotropic-hsh 12" "aniso-1e5 helmholtz-hsh 6"; do
  set -- $c
  for solver in llt qr; do
    say "$1 order $3 solver $solver:"
    "$build/tools/bench/fit_stages" "$work/$1.h5" "$2" "$3" "$solver" | tee -a "$log"
  done
done

say ""
say "GCV sweep (53 lambdas, one generalised eigendecomposition) vs a single fit, iso order 12, llt, no checks:"
"$build/tools/bench/fit_stages" "$work/iso-1e5.h5" isotropic-hsh 12 llt --no-checks | tail -1 | tee -a "$log"
"$build/tools/bench/fit_stages" "$work/iso-1e5.h5" isotropic-hsh 12 llt --no-checks --gcv | tail -1 | tee -a "$log"
"$build/tools/bench/fit_stages" "$work/iso-1e5.h5" isotropic-hsh 12 llt --no-checks --gcv | grep "choosing" | tee -a "$log"

say ""
synth "$work/iso-1e6.h5" 1000000 cook-torrance
say "S = 1e6, isotropic-hsh order 12 (455), default checks: seconds, peak RSS MB"
for solver in llt qr; do
  say "  solver $solver: $(timed "$hshfit" fit "$work/iso-1e6.h5" --basis isotropic-hsh --order 12 --solver $solver --quiet -o "$work/m1e6.h5")"
done
if [ "$mode" = full ]; then
  synth "$work/aniso-1e7.h5" 10000000 cook-torrance-aniso
  say "S = 1e7, helmholtz-hsh order 6 (1225), llt, default checks: seconds, peak RSS MB"
  say "  $(timed "$hshfit" fit "$work/aniso-1e7.h5" --basis helmholtz-hsh --order 6 --solver llt --quiet -o "$work/m1e7.h5")"
  say "S = 1e7, helmholtz-hsh order 6 (1225), qr (runs as tsqr), no checks: seconds, peak RSS MB"
  say "  $(timed "$hshfit" fit "$work/aniso-1e7.h5" --basis helmholtz-hsh --order 6 --quiet --no-checks -o "$work/m1e7q.h5")"
fi
say "FMA check at the end: $(fma)"
say "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
say "log: $log"
