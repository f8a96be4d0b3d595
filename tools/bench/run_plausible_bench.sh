#!/usr/bin/env bash
# The cost of plausible (constrained) fits, issue 16's solver against
# issue 15's budget (docs/FITTER.md, "Plausible fits"): for this build and,
# with OLD=<another hshfit>, that binary too, back to back in one run:
#  1. `fit --plausible --validate` (a constrained final fit and its 5
#     constrained folds) of halfdiff-hsh 10 / 11, warp 0.5, brdf-coscos, on
#     1e4 Cook-Torrance samples (skin means, seed 5; sharp lobe rho_s 0.458,
#     m 0.125, seed 6), with the same fit unconstrained for scale;
#  2. `fit --auto` on data/default.h5 and the two sets.
# Wall and CPU seconds and peak RSS from /usr/bin/time; on a shared machine
# compare CPU seconds and ratios from one run. The load average is printed.
#
# Usage: tools/bench/run_plausible_bench.sh   (BUILD_DIR, default <repo>/build;
#        OLD, optional; WORK, default /tmp/hshfit-plausible-bench)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${BUILD_DIR:-$repo/build}"
work="${WORK:-/tmp/hshfit-plausible-bench}"
mkdir -p "$work"
H="$build/fitter/hshfit"
# shellcheck source=/dev/null
source "$repo/tools/plausibility_data.sh"
make_plausibility_data "$H" "$work" "$repo"
bins=("new:$H")
[ -n "${OLD:-}" ] && bins+=("old:$OLD")
echo "machine: $(nproc) CPUs; OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE-<unset>}; load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| binary | command | data | wall s | CPU s | peak MB | rounds (final fit) | held-out rel_rms | chosen |"
echo "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- |"
row() {  # label data json time-file command...
  python3 - "$@" <<'PY'
import json, sys
label, data, js, tf, cmd = sys.argv[1:6]
w, u, s, rss = open(tf).read().split()[-4:]
j = json.load(open(js))
v = j.get("validation") or {}
a = j.get("auto", {}).get("chosen", {})
chosen = f"{a.get('basis')} {a.get('order')} warp {a.get('theta_h_warp', 1)} {a.get('target')}, {j.get('n_coefficients')}" if a else ""
rel = f"{v['rel_rms']:.4g}" if "rel_rms" in v else ""
print(f"| {label} | `{cmd}` | {data} | {float(w):.1f} | {float(u) + float(s):.1f} | {int(rss) // 1024} | "
      f"{j.get('plausible', {}).get('rounds', '')} | {rel} | {chosen} |")
PY
}
run() {  # label binary data args...
  local label="$1" bin="$2" d="$3"
  shift 3
  /usr/bin/time -f "%e %U %S %M" -o "$work/time.txt" "$bin" fit "$work/$d.h5" -o "$work/out.h5" "$@" --json -q \
    >"$work/out.json"
  row "$label" "$d" "$work/out.json" "$work/time.txt" "fit $*"
}
for b in "${bins[@]}"; do
  label="${b%%:*}" bin="${b#*:}"
  for case in "skin 10" "sharp 11"; do
    read -r d order <<<"$case"
    common=(--basis halfdiff-hsh --order "$order" --theta-h-warp 0.5 --target brdf-coscos --regulariser smoothness
      --lambda 1e-9 --validate)
    run "$label" "$bin" "$d" "${common[@]}"
    run "$label" "$bin" "$d" "${common[@]}" --plausible
  done
  for d in default skin sharp; do run "$label" "$bin" "$d" --auto; done
done
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
