#!/usr/bin/env bash
# The default path against the project's fast path (issue 15, docs/PERFORMANCE.md):
#  1. `hshfit fit` with no solver flags (solver auto, checks and complement on)
#     against the bare Gram path `--solver llt --no-checks --no-complement`,
#     and against `--solver qr` (the old default), on one Oren-Nayar file per
#     S, isotropic-hsh order 12 (455 coefficients): wall time and peak RSS
#     (/usr/bin/time), the solver that ran, and the nrmse of each;
#  2. `fit --auto` against one default fit of the model it chose (the chosen
#     basis, order and lambda, same flags otherwise) on Cook-Torrance files;
#     with OLD=<another hshfit>, that binary's `fit --auto` too, right before
#     this build's (before/after in one run: CPU and wall seconds, peak MB).
# Ratios are what to compare: both sides run back to back in one run; the
# load average and the FMA check (when fit_bench is built) are printed.
#
# Usage: tools/bench/run_default_bench.sh [S ...]   (default: 1e4 1e5 1e6)
#        AUTO_S="1e4 1e5" selects the --auto sizes (default: 1e4 1e5);
#        AUTO_S=" " skips part 2, and "-" as the only S skips part 1.
# Environment: BUILD_DIR (default <repo>/build), WORK (default
# /tmp/hshfit-default-bench), OLD (optional), LOG (default below). OPENBLAS_CORETYPE is left as
# set and printed.
# Output: a markdown table on stdout and tools/bench/results/default-<host>-<date>.log.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$repo/build}"
work="${WORK:-/tmp/hshfit-default-bench}"
hshfit="$build/fitter/hshfit"
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1e4 1e5 1e6)
[ "${sizes[*]}" = "-" ] && sizes=()
read -r -a auto_sizes <<<"${AUTO_S:-1e4 1e5}"
mkdir -p "$work" "$here/results"
log="${LOG:-$here/results/default-$(hostname -s)-$(date +%Y-%m-%d).log}"
: >"$log"
say() { echo "$*" | tee -a "$log"; }
count() { python3 -c "print(int(float('$1')))"; }

say "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
say "OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE-<unset>}; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
if [ -x "$build/tools/bench/fit_bench" ]; then
  say "FMA check (GFLOP/s, 1 and 2 threads): $("$build/tools/bench/fit_bench" --benchmark_filter=BM_FmaPeak 2>/dev/null |
    awk '/BM_FmaPeak/ {print $1, $NF}' | tr '\n' ' ')"
fi

# "wall_s rss_MB solver nrmse order basis lambda target warp caps caps
# plausible max_albedo cpu_s pruned_to" of one `hshfit fit ... --json`
# (BIN, default this build's hshfit, runs it)
run() {
  /usr/bin/time -f "%e %U %S %M" -o "$work/time.txt" "${BIN:-$hshfit}" fit "$@" --json -q >"$work/out.json" \
    2>"$work/err.txt" || { cat "$work/err.txt" >&2; return 1; }
  python3 - "$work/time.txt" "$work/out.json" <<'PY'
import json, sys
t, u, s, rss = open(sys.argv[1]).read().split()[-4:]
j = json.load(open(sys.argv[2]))
p = j.get("plausible", {})
a = j.get("auto", {})
print(t, round(int(rss) / 1024), j["solver"], repr(j["train"]["nrmse"]), j.get("order", ""), j.get("basis", ""),
      j.get("lambda", ""), j.get("target", "brdf"), j.get("theta_h_warp", 1), j.get("theta_d_order", -1),
      j.get("phi_d_order", -1), int("plausible" in j), p.get("max_albedo", 1), f"{float(u) + float(s):.2f}",
      a.get("chosen", {}).get("n_kept", j.get("n_coefficients", "")))
PY
}

say ""
say "| S | P | command | wall s | peak MB | solver | train nrmse | / bare |"
say "| ---: | ---: | --- | ---: | ---: | --- | ---: | ---: |"
for S in "${sizes[@]}"; do
  f="$work/on-$S.h5"
  [ -s "$f" ] || "$hshfit" synth --model oren-nayar --samples "$(count "$S")" --noise 0.01 --seed 1 -o "$f" --json >/dev/null
  read -r tb mb sb nb _ < <(run "$f" -o "$work/m.h5" --basis isotropic-hsh --order 12 --solver llt --no-checks --no-complement)
  for flags in "" "--solver llt" "--solver qr"; do
    # shellcheck disable=SC2086
    read -r t m s n _ < <(run "$f" -o "$work/m.h5" --basis isotropic-hsh --order 12 $flags)
    say "| $S | 455 | fit ${flags:-(defaults)} | $t | $m | $s | $n | $(python3 -c "print(f'{$t / $tb:.2f}x')") |"
  done
  say "| $S | 455 | fit --solver llt --no-checks --no-complement (bare) | $tb | $mb | $sb | $nb | 1.00x |"
done

say ""
say "| S | command | wall s | CPU s | peak MB | chosen | / one fit |"
say "| ---: | --- | ---: | ---: | ---: | --- | ---: |"
for S in "${auto_sizes[@]}"; do
  f="$work/ct-$S.h5"
  [ -s "$f" ] || "$hshfit" synth --model cook-torrance --samples "$(count "$S")" --noise 0.01 --seed 1 -o "$f" --json >/dev/null
  if [ -n "${OLD:-}" ]; then
    say "load average before OLD --auto: $(cut -d' ' -f1-3 /proc/loadavg)"
    read -r to mo so no oo bo lo tgo wo _ _ _ _ co ko < <(BIN="$OLD" run "$f" -o "$work/auto-old.h5" --auto)
    say "| $S | OLD fit --auto | $to | $co | $mo | $bo $oo, warp $wo, $tgo, lambda $lo ($so), $ko kept | |"
  fi
  say "load average before --auto: $(cut -d' ' -f1-3 /proc/loadavg)"
  read -r ta ma sa na order basis lambda target warp tdo pdo plaus albedo ca ka < <(run "$f" -o "$work/auto.h5" --auto)
  # One fit of the model --auto chose: its basis, order, lambda, target, warp
  # and degree caps (not its pruning: all functions of the order), without
  # and with its plausibility constraints.
  one=(--basis "$basis" --order "$order" --lambda "$lambda" --regulariser smoothness --target "$target")
  [ "$basis" = halfdiff-hsh ] || [ "$basis" = halfdiff-hsh-aniso ] && one+=(--theta-h-warp "$warp")
  [ "$tdo" -ge 0 ] && one+=(--theta-d-order "$tdo")
  [ "$pdo" -ge 0 ] && one+=(--phi-d-order "$pdo")
  read -r t1 m1 s1 n1 _ _ _ _ _ _ _ _ _ c1 _ < <(run "$f" -o "$work/one.h5" "${one[@]}")
  say "| $S | fit --auto | $ta | $ca | $ma | $basis $order, warp $warp, caps $tdo:$pdo, $target, lambda $lambda ($sa), $ka kept, plausible $plaus | $(python3 -c "print(f'{$ta / $t1:.1f}x')") |"
  say "| $S | fit ${one[*]} | $t1 | $c1 | $m1 | $s1 | 1.0x |"
  if [ "$plaus" = 1 ]; then
    read -r tp mp sp np _ _ _ _ _ _ _ _ _ cp _ < <(run "$f" -o "$work/one.h5" "${one[@]}" --plausible --max-albedo "$albedo")
    say "| $S | the same --plausible --max-albedo $albedo | $tp | $cp | $mp | $sp | auto $(python3 -c "print(f'{$ta / $tp:.1f}x')") this |"
  fi
done
say "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
