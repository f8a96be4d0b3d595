#!/usr/bin/env bash
# Builds and runs basis_bench (tools/bench/basis_bench.cpp), keeps the JSON in
# tools/bench/results/basis-<hostname>-<date>.json and prints a Markdown table
# (medians of the repetitions) for the README.
#
# Usage: tools/bench/run_basis_bench.sh [extra Google Benchmark flags]
# Environment: BUILD_DIR (default <repo>/build-bench), REPETITIONS (default 3).
# Single-threaded; the machine is shared and noisy, so compare medians and
# rerun before drawing conclusions from small differences.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$repo/build-bench}"
reps="${REPETITIONS:-3}"

cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHSH_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" --target basis_bench -j "$(nproc)" >/dev/null

mkdir -p "$here/results"
out="$here/results/basis-$(hostname -s)-$(date +%Y-%m-%d).json"
echo "load average before the run: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
"$build/tools/bench/basis_bench" \
  --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
  --benchmark_out="$out" --benchmark_out_format=json "$@" >&2
echo "results: $out" >&2

python3 - "$out" "$reps" <<'EOF'
import json, sys

data = json.load(open(sys.argv[1]))
median = {b["run_name"]: b for b in data["benchmarks"] if b.get("aggregate_name") == "median"}

def rate(name):
    b = median.get(name)
    return b["items_per_second"] if b else None

def fmt(x):
    if x is None:
        return "-"
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if x >= scale:
            return f"{x / scale:.3g} {unit}"
    return f"{x:.3g}"

ctx = data["context"]
print(f"basis_bench on {ctx.get('host_name', '?')}, {ctx.get('date', '?')}, "
      f"{ctx.get('num_cpus', '?')} CPUs; medians of {sys.argv[2]} repetitions, "
      "per CPU second, single thread.\n")
print("| order | HshBatch directions/s | HshReference directions/s | speedup | "
      "isotropic-hsh rows/s | helmholtz-hsh rows/s |")
print("| ---: | ---: | ---: | ---: | ---: | ---: |")
for order in (4, 8, 16):
    fast, ref = rate(f"BM_HshBatch/order:{order}"), rate(f"BM_HshReference/order:{order}")
    iso = rate(f"BM_BasisEvaluate/family:1/order:{order}")
    aniso = rate(f"BM_BasisEvaluate/family:0/order:{order}")
    speedup = f"{fast / ref:.0f}x" if fast and ref else "-"
    print(f"| {order} | {fmt(fast)} | {fmt(ref)} | {speedup} | {fmt(iso)} | {fmt(aniso)} |")
EOF
