#!/usr/bin/env bash
# A dense image-based-style data set fitted with the default path (issue 17
# item 5, docs/PERFORMANCE.md "MERL-scale data"):
#  1. the set: Cook-Torrance at the skin means (30 000 uniform pairs, 1 %
#     noise) fitted with halfdiff-hsh order 6, theta_h warp 0.5, brdf-coscos,
#     exported on MERL's own grid (`hshfit export --format merl`: 90 theta_h x
#     90 theta_d x 180 phi_d cells, 3 channels) and imported back (`hshfit
#     convert`), which keeps the cells above the horizon: ~1.1 million pairs x
#     3 channels (R, G, B; equal values here, the cost is that of 3 channels);
#  2. `hshfit fit` of that file with the default path (no solver flags:
#     auto, physical checks, non-reciprocal complement) against the bare Gram
#     path of issue 15 (`--solver llt --no-checks --no-complement`) on the
#     same file, for isotropic-hsh order 12 (455 coefficients, issue 15's
#     benchmark model) and halfdiff-hsh order 6 warp 0.5 (112, the model such
#     data call for): wall and CPU seconds and peak RSS (/usr/bin/time -v
#     fields), the solver that ran, the train nrmse.
# The machine is shared: compare the ratios within one run (both sides back
# to back); the load average before and after is printed.
#
# Usage: tools/bench/run_merl_bench.sh
# Environment: BUILD_DIR (default <repo>/build), WORK (default
# /tmp/hshfit-merl-bench). OPENBLAS_CORETYPE is left as set and printed.
# Output: a markdown table on stdout and tools/bench/results/merl-<host>-<date>.log.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$repo/build}"
case $build in /*) ;; *) build=$repo/$build ;; esac
work="${WORK:-/tmp/hshfit-merl-bench}"
hshfit="$build/fitter/hshfit"
[ -x "$hshfit" ] || { echo "no $hshfit (build it, or set BUILD_DIR)" >&2; exit 1; }
command -v jq >/dev/null || { echo "jq is needed" >&2; exit 1; }
mkdir -p "$work" "$here/results"
log="$here/results/merl-$(hostname -s)-$(date +%Y-%m-%d).log"
: >"$log"
say() { echo "$*" | tee -a "$log"; }

say "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
say "OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE-<unset>}; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

data=$work/merl.h5
if [ ! -s "$data" ]; then
  "$hshfit" synth -o "$work/ct.h5" --model cook-torrance --samples 30000 --noise 0.01 --seed 1 >/dev/null
  "$hshfit" fit "$work/ct.h5" -o "$work/source.h5" --basis halfdiff-hsh --order 6 --theta-h-warp 0.5 \
    --target brdf-coscos -q >/dev/null
  "$hshfit" export "$work/source.h5" --format merl -o "$work/merl.binary" >/dev/null
  /usr/bin/time -f "%e %M" -o "$work/convert.txt" "$hshfit" convert "$work/merl.binary" -o "$data" >/dev/null
  read -r cs cm <"$work/convert.txt"
  say "convert of the MERL binary: ${cs} s, $((cm / 1024)) MB"
fi
say "data: $(jq -r '"\(.n_samples) pairs x \(.channels | length) channels (\(.channels | join(", ")))"' < <("$hshfit" info "$data" --json))"

# "wall_s cpu_s rss_MB solver nrmse" of one `hshfit fit ... --json`
run() {
  /usr/bin/time -v -o "$work/time.txt" "$hshfit" fit "$data" -o "$work/m.h5" "$@" --json -q >"$work/out.json"
  local wall cpu rss
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0; for (i = 1; i <= n; i++) s = 60 * s + t[i]; print s }' "$work/time.txt")
  cpu=$(awk -F': ' '/User time/ { u = $2 } /System time/ { s = $2 } END { printf "%.1f", u + s }' "$work/time.txt")
  rss=$(awk -F': ' '/Maximum resident set size/ { printf "%d", $2 / 1024 }' "$work/time.txt")
  echo "$wall $cpu $rss $(jq -r '"\(.solver) \(.train.nrmse)"' "$work/out.json")"
}

say ""
say "| model | command | wall s | CPU s | peak MB | solver | train nrmse | wall / bare |"
say "| --- | --- | ---: | ---: | ---: | --- | ---: | ---: |"
for model in "isotropic-hsh 12 1" "halfdiff-hsh 6 0.5"; do
  read -r fam n g <<<"$model"
  args=(--basis "$fam" --order "$n" --theta-h-warp "$g")
  read -r wb cb mb sb nb < <(run "${args[@]}" --solver llt --no-checks --no-complement)
  read -r wd cd md sd nd < <(run "${args[@]}")
  label="$fam $n$([ "$g" = 1 ] || echo ", warp $g")"
  say "| $label | \`fit\` (defaults: auto, checks, complement) | $wd | $cd | $md | $sd | $nd | $(awk -v a="$wd" -v b="$wb" 'BEGIN { printf "%.2fx", a / b }') |"
  say "| $label | \`fit --solver llt --no-checks --no-complement\` (bare Gram path) | $wb | $cb | $mb | $sb | $nb | 1.00x |"
done
say ""
say "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
