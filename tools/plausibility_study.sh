#!/usr/bin/env bash
# Issue 16's plausibility targets (docs/FITTER.md, "Plausible fits"):
# `hshfit fit --auto` on data/default.h5 and on 1e4 uniform Cook-Torrance
# samples with 1 % noise (skin means, seed 5; sharp lobe rho_s 0.458,
# m 0.125, seed 6), each model then checked by tools/plausibility_check.py
# on its own independent pairs (min f / max f) and albedo quadrature.
# With OLD=<another hshfit>, the same fits by that binary too (e.g. a build
# from before the change), side by side.
#
# Usage: tools/plausibility_study.sh      (BUILD_DIR, default <repo>/build; WORK, default /tmp/hshfit-plausibility)
# Output: the markdown table on stdout; the fits' held-out errors below it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
build="${BUILD_DIR:-$repo/build}"
work="${WORK:-/tmp/hshfit-plausibility}"
mkdir -p "$work"
H="$build/fitter/hshfit"
# shellcheck source=/dev/null
source "$here/plausibility_data.sh"
make_plausibility_data "$H" "$work" "$repo"
models=()
for d in default skin sharp; do
  for v in new old; do
    bin="$H"
    if [ "$v" = old ]; then
      [ -n "${OLD:-}" ] || continue
      bin="$OLD"
    fi
    "$bin" fit "$work/$d.h5" -o "$work/$d-$v.h5" --auto -q --json >"$work/$d-$v.json"
    models+=("$work/$d-$v.h5")
  done
done
PYTHONPATH="$build/python" /usr/bin/python3 "$here/plausibility_check.py" "${models[@]}"
echo
for m in "${models[@]}"; do
  /usr/bin/python3 - "${m%.h5}.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
a = j.get("auto", {}).get("chosen", {})
v = j.get("validation") or {}
print(f"{sys.argv[1].rsplit('/', 1)[-1][:-5]}: {a.get('basis')} order {a.get('order')} {a.get('target')}"
      f" warp {a.get('theta_h_warp', 1)} link {a.get('link', 'identity')}, {j.get('n_coefficients')} coefficients,"
      f" held-out rel_rms {v.get('rel_rms')}, time {j.get('time_s')} s")
PY
done
