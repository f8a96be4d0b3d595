#!/usr/bin/env bash
# MPI scale-out on this machine (docs/PERFORMANCE.md, section "MPI"): the
# Gram path (streamed normal equations, solver llt) of one fit, three ways:
#   1p x 1t  hshfit fit, HSHFIT_THREADS=1
#   1p x 2t  hshfit fit, HSHFIT_THREADS=2 (row blocks split between threads)
#   2r x 1t  mpirun -np 2 hshfit-mpi fit (each rank reads and accumulates half)
# for S = 1e6 and 4e6 samples, isotropic-hsh order 12 (455 coefficients) and
# helmholtz-hsh order 6 (1225). Reported: Gram-path seconds (time_build_s:
# basis rows + dsyrk, plus the reduction for MPI), rows/s from it, and the
# wall-clock seconds of the whole command (read, build, solve, residual
# pass, write). The two-thread FMA check runs right before each pair of
# two-core runs (both vCPUs can share one core: ../shared/PERF-NOTES.md).
#
# Then the batch over texels (below).
#
# Usage: tools/bench/run_mpi_bench.sh [quick|full|texels]
#   quick: S = 1e6 only; full (default): S = 1e6 and 4e6 (~15 min);
#   texels: only the texel batch.
# Environment: BUILD_DIR (default <repo>/build-mpi), WORK (scratch, default
# /tmp/hshfit-mpi-bench), REPEATS (default 1), TEXELS (default 2000). OPENBLAS_CORETYPE is left as set
# and printed; all three configurations run under the same setting.
# Results: tools/bench/results/mpi-<host>-<date>.log.
set -euo pipefail

mode="${1:-full}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$repo/build-mpi}"
work="${WORK:-/tmp/hshfit-mpi-bench}"
repeats="${REPEATS:-1}"
mkdir -p "$work" "$here/results"
log="$here/results/mpi-$(hostname -s)-$(date +%Y-%m-%d).log"
: >"$log"
say() { echo "$*" | tee -a "$log"; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHSH_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" --target hshfit hshfit-mpi fit_bench -j 2 >/dev/null
hshfit="$build/fitter/hshfit"
hshfit_mpi="$build/fitter/mpi/hshfit-mpi"
bench="$build/tools/bench/fit_bench"

say "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
say "$(mpirun --version | head -1)"
say "OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE-<unset>} OPENBLAS_L2_SIZE=${OPENBLAS_L2_SIZE-<unset>}"
say "command: tools/bench/run_mpi_bench.sh $mode (REPEATS=$repeats)"
fma() { "$bench" --benchmark_filter='BM_FmaPeak' 2>/dev/null | awk '/BM_FmaPeak/ {print $1, $NF}' | tr '\n' ' '; }

sizes="1000000 4000000"
[ "$mode" = quick ] && sizes="1000000"
[ "$mode" = texels ] && sizes=""
opts="--solver llt --no-checks --no-complement --no-covariance --quiet --json"
field() { /usr/bin/python3 -c "import json,sys; print(json.loads(sys.stdin.read())['$1'])"; }

# One configuration: prints "<gram s> <wall s>".
run_one() {
  local cfg="$1" data="$2" basis="$3" order="$4" out="$work/model.h5" t0 t1 json
  t0=$(date +%s.%N)
  case "$cfg" in
    1p1t) json=$(HSHFIT_THREADS=1 "$hshfit" fit "$data" -o "$out" --basis "$basis" --order "$order" $opts) ;;
    1p2t) json=$(HSHFIT_THREADS=2 "$hshfit" fit "$data" -o "$out" --basis "$basis" --order "$order" $opts) ;;
    2r1t) json=$(mpirun --oversubscribe -np 2 "$hshfit_mpi" fit "$data" -o "$out" --basis "$basis" \
                   --order "$order" --threads 1 $opts) ;;
  esac
  t1=$(date +%s.%N)
  echo "$(echo "$json" | field time_build_s) $(echo "$t1 - $t0" | bc -l)"
}

[ -n "$sizes" ] && say ""
[ -n "$sizes" ] && say "S        basis          P     config  gram_s   rows/s      wall_s  | FMA GFLOP/s before | load avg"
for S in $sizes; do
  data="$work/ct-$S.h5"
  [ -f "$data" ] || "$hshfit" synth --model cook-torrance --samples "$S" --seed 1 -o "$data" >/dev/null
  for spec in "isotropic-hsh 12 455" "helmholtz-hsh 6 1225"; do
    set -- $spec
    basis=$1 order=$2 P=$3
    for rep in $(seq "$repeats"); do
      for cfg in 1p1t 1p2t 2r1t; do
        check=""
        [ "$cfg" != 1p1t ] && check="$(fma)"
        read -r gram wall < <(run_one "$cfg" "$data" "$basis" "$order")
        say "$(printf '%-8s %-14s %-5s %-7s %-8.3f %-11.4g %-7.2f | %s | %s' "$S" "$basis" "$P" "$cfg" "$gram" \
               "$(echo "$S / $gram" | bc -l)" "$wall" "$check" "$(cut -d' ' -f1-3 /proc/loadavg)")"
      done
    done
  done
done
# Batch over texels (hshfit-mpi texels): TEXELS texels x 500 samples of a
# CT roughness ramp, isotropic-hsh order 6 (84 coefficients), 1 rank against
# 2 ranks, with the default checks and without them. Reported: the command's
# wall seconds and texels per second over the whole command (time_s: layout,
# fits, gather, write; MPI start-up excluded).
texels="${TEXELS:-2000}"
tex="$work/texels-$texels.h5"
[ -f "$tex" ] || "$hshfit" synth --texels "$texels" --samples 500 --vary m=0.5 --noise 0.01 --with-sigma --seed 1 \
  -o "$tex" >/dev/null
say ""
say "texels: $texels x 500 samples, isotropic-hsh order 6 (84 coefficients), hshfit-mpi texels --solver llt"
say "options                      ranks  time_s   texels/s   wall_s  | FMA GFLOP/s before | load avg"
for topts in "" "--no-checks --no-complement"; do
  for rep in $(seq "$repeats"); do
    for np in 1 2; do
      check=""
      [ "$np" = 2 ] && check="$(fma)"
      t0=$(date +%s.%N)
      json=$(mpirun --oversubscribe -np "$np" "$hshfit_mpi" texels "$tex" -o "$work/texels.models.h5" \
               --basis isotropic-hsh --order 6 --solver llt --threads 1 --quiet --json $topts)
      t1=$(date +%s.%N)
      say "$(printf '%-28s %-6s %-8.2f %-10.1f %-7.2f | %s | %s' "${topts:-default checks}" "$np" \
             "$(echo "$json" | field time_s)" "$(echo "$json" | field texels_per_s)" "$(echo "$t1 - $t0" | bc -l)" \
             "$check" "$(cut -d' ' -f1-3 /proc/loadavg)")"
    done
  done
done

say ""
say "ratios are only comparable within this run (shared machine); load average printed per line"
rm -f "$work/model.h5" "$work/texels.models.h5"
