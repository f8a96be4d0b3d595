#!/usr/bin/env bash
# Regenerates docs/HALFDIFF_SKIN.md: why issue 17's skin-means target
# (rel_rms <= 0.4 % with `fit --auto --max-coefficients 120`) is not met by
# today's selection, where the error of the 120-function models is, and what
# lowers it.
#
#   BUILD_DIR=build tools/halfdiff_skin_study.sh     # default BUILD_DIR=build
#
# Part 1 (tools/skin_bias_probe.py, numpy only): the error binned by angle,
# the same basis on variants of the truth (smooth shadowing, constant
# Fresnel), every cap shape within 120 functions (noise-free: the bias
# floor), theta_d warps, targets and weights, the size needed for 0.4 %, and
# the weighting of the pairs near the horizon with the issue's noise.
# Part 2 (hshfit): the issue's exact data (30 000 uniform pairs, 1 % noise,
# seed 1; fresh noise-free pairs seed 2, as tools/halfdiff_auto_targets.sh)
# through the real `fit --auto --max-coefficients 120` (plausible final fit),
# with the horizon weights emulated by a sigma column (tools/horizon_sigma.py).
# Needs jq, awk and /usr/bin/python3 with numpy and h5py. ~6 CPU minutes.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-build}
case $BUILD_DIR in /*) ;; *) BUILD_DIR=$ROOT/$BUILD_DIR ;; esac
HSHFIT=$BUILD_DIR/fitter/hshfit
OUT=${OUT:-$ROOT/docs/HALFDIFF_SKIN.md}
PY=${PYTHON:-/usr/bin/python3}
[ -x "$HSHFIT" ] || { echo "no $HSHFIT (build it, or set BUILD_DIR)" >&2; exit 1; }
command -v jq >/dev/null || { echo "jq is needed" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OPENBLAS_NUM_THREADS=1

pct() { awk -v x="$1" 'BEGIN { printf "%.3g %%", 100 * x }'; }

# band_scores MODEL TEST: "rel_rms(<= 80 deg) rel_rms(80 < max theta <= 89 deg)"
# of f at the test pairs (eval's CSV, columns found by name).
band_scores() {
  "$HSHFIT" eval "$1" "$2" -o "$work/pred.csv" >/dev/null
  awk -F, -v lo="$(awk 'BEGIN { print 80 * atan2(0, -1) / 180 }')" -v hi="$(awk 'BEGIN { print 89 * atan2(0, -1) / 180 }')" '
    NR == 1 { for (k = 1; k <= NF; k++) { if ($k == "value_pred") p = k; if ($k == "value_measured") m = k
                                          if ($k == "theta_i") ti = k; if ($k == "theta_o") to = k }
              if (!p || !m || !ti || !to) { print "eval CSV lacks a needed column" > "/dev/stderr"; exit 1 } next }
    $m > 0 { r = ($p - $m) / $m; t = $ti > $to ? $ti : $to
             if (t <= lo) { a += r * r; n++ } else if (t <= hi) { b += r * r; nb++ } }
    END { printf "%.6g %.6g\n", sqrt(a / n), sqrt(b / nb) }' "$work/pred.csv"
}

# weighted_auto NAME SYNTH_ARGS...: part 2's table rows of one BRDF.
weighted_auto() {
  local name=$1
  shift
  "$HSHFIT" synth -o "$work/$name.test.h5" --samples 29400 --seed 2 "$@" >/dev/null
  local wt seed in label local_chosen s80s bands cpu mins s80 sband w_out t_deg
  for wt in "none" "0.3 85" "0.1 85" "0.3 80" "0.1 80"; do
    local_chosen="" s80s="" bands="" cpu=0 mins=""
    for seed in 1 3 4; do
      "$HSHFIT" synth -o "$work/$name.train.$seed.h5" --samples 30000 --seed "$seed" --noise 0.01 "$@" >/dev/null
      if [ "$wt" = none ]; then
        in=$work/$name.train.$seed.h5
        label="none (today)"
      else
        read -r w_out t_deg <<<"$wt"
        in=$work/train.w.h5
        rm -f "$in"
        "$PY" "$ROOT/tools/horizon_sigma.py" "$work/$name.train.$seed.h5" "$in" "$w_out" "$t_deg"
        label="W = $w_out past T = $t_deg deg"
      fi
      /usr/bin/time -f "%U %S" -o "$work/time.txt" "$HSHFIT" fit "$in" -o "$work/m.h5" --auto \
        --max-coefficients 120 --json -q >"$work/fit.json"
      read -r s80 sband < <(band_scores "$work/m.h5" "$work/$name.test.h5")
      [ -n "$local_chosen" ] || local_chosen=$(jq -r '.auto.chosen | "\(.basis) order \(.order), warp \(.theta_h_warp), caps \(if .theta_d_order < 0 and .phi_d_order < 0 then "none" else "\(.theta_d_order):\(.phi_d_order)" end), \(.link) link, \(.target), \(.n_kept) coefficients"' "$work/fit.json")
      s80s="$s80s${s80s:+ / }$(pct "$s80")"
      bands="$bands${bands:+ / }$(pct "$sband")"
      mins="$mins${mins:+; }$(jq -r '"\(.checks.min_value) \(.checks.albedo_max)"' "$work/fit.json" | awk '{ printf "%.3g / %.3g", $1, $2 }')"
      cpu=$(awk -v c="$cpu" '{ printf "%.1f", c + $1 + $2 }' "$work/time.txt")
    done
    echo "| $name | $label | $local_chosen | $s80s | $bands | $mins | $(awk -v c="$cpu" 'BEGIN { printf "%.1f", c / 3 }') |"
  done
}

"$HSHFIT" synth -o "$work/train.h5" --samples 30000 --seed 1 --noise 0.01 --model cook-torrance >/dev/null
"$HSHFIT" synth -o "$work/test.h5" --samples 29400 --seed 2 --model cook-torrance >/dev/null

# The numpy family against hshfit's on the same data (today's skin choice, lambda 0).
"$HSHFIT" fit "$work/train.h5" -o "$work/m.h5" --basis halfdiff-hsh --order 7 --theta-h-warp 0.35 \
  --theta-d-order 6 --phi-d-order 4 --target brdf-coscos-soft --no-complement --no-checks -q >/dev/null
cpp=$(band_scores "$work/m.h5" "$work/test.h5" | awk '{ print $1 }')
np_=$("$PY" "$ROOT/tools/skin_bias_probe.py" --check "$work/train.h5" "$work/test.h5" 7 6 4 0.35)

{
  cat <<EOF
# Issue 17: the skin-means target at 120 coefficients

Generated by \`tools/halfdiff_skin_study.sh\` (do not edit by hand; rerun it)
on $(date -u +%Y-%m-%d). The target (issue 17): skin means (Cook-Torrance,
rho_s 0.3753, m 0.3032, n 1.4433, rho_d = 1 - rho_s), \`fit --auto
--max-coefficients 120\` on 30 000 uniform pairs with 1 % noise, rel_rms of f
at fresh noise-free pairs with theta_i, theta_o <= 80 degrees: **<= 0.4 %**.
docs/HALFDIFF_AUTO.md has today's selection at 0.67 %. Part 1 is an
independent numpy probe of the halfdiff-hsh family (theta_h warp, degree caps
P:Q; on the data of docs/HALFDIFF_AUTO.md, today's choice, halfdiff-hsh order 7,
warp 0.35, caps 6:4, brdf-coscos-soft, lambda 0, scores $(pct "$np_") in numpy
and $(pct "$cpp") with \`hshfit fit\`: the same family); part 2 runs the real
\`hshfit\`.

## Part 1: where the error is and what changes it (numpy probe)

EOF
  "$PY" "$ROOT/tools/skin_bias_probe.py"
  cat <<'EOF'
## Part 2: the real `fit --auto --max-coefficients 120` with horizon weights

The skin means and, to see what the weights do to the other target, the
sharp lobe (rho_s 0.458, m 0.125; issue 17's target <= 2 %, today 1.43 %,
docs/HALFDIFF_AUTO.md). The issue's data (tools/halfdiff_auto_targets.sh's: training seed 1, fresh
scoring pairs seed 2), and two more training draws (seeds 3 and 4): each cell
lists seeds 1 / 3 / 4, "chosen" is seed 1's. The row
weights of part 1, section 5 (row factor W for pairs with max(theta_i,
theta_o) > T, 1 inside) are emulated by a /samples/sigma column
(tools/horizon_sigma.py): the whole selection (CV of every family, warp and
cap, the one-SE rule, pruning, the plausible final fit) then sees them. "band"
is the rel_rms at the fresh pairs with 80 < max(theta_i, theta_o) <= 89
degrees, outside the score; min f and albedo max are the fit report's checks.

| BRDF | weights | chosen (seed 1) | fresh rel_rms (<= 80 deg) | band (80-89 deg) | report: min f / albedo max | CPU s (mean) |
| --- | --- | --- | --- | --- | --- | --- |
EOF
  weighted_auto skin --model cook-torrance
  weighted_auto sharp --model cook-torrance --rho-s 0.458 --m 0.125
} >"$work/out.md"
if [ -f "$OUT" ] && grep -q '^## Discussion' "$OUT"; then
  { echo; sed -n '/^## Discussion/,$p' "$OUT"; } >>"$work/out.md"
fi
mv "$work/out.md" "$OUT"
echo "wrote $OUT"
