#!/usr/bin/env bash
# Regenerates docs/HALFDIFF_AUTO.md: issue 17's targets measured exactly as
# the issue states them, now that `fit --auto` chooses the theta_h warp and
# the link and the degree caps (model_selection.h, "Basis variants" and "The
# link").
#
#   BUILD_DIR=build tools/halfdiff_auto_targets.sh     # default BUILD_DIR=build
#
# For the sharp lobe (rho_s 0.458, m 0.125) and the skin means (rho_s 0.3753,
# m 0.3032): 30 000 uniform training pairs with 1 % noise (seed 1), `fit
# --auto --max-coefficients 120`, scored as rel_rms of f against the analytic
# truth at fresh noise-free uniform pairs (seed 2) with theta_i, theta_o <= 80
# degrees (the default command: identity link, degree caps scored); the same
# with `--no-plausible` (an unconstrained final fit), with `--degree-caps
# none` (the uncapped family alone, the selection before the caps) and with `--links identity,log` (what the log link adds, and what
# it costs: CPU seconds from /usr/bin/time, the machine is shared); then the
# rel_rms against size of the variant the default command chose (its warp,
# caps and link, lambda 0), to show what size a target needs; and that
# variant with target brdf-coscos and brdf-coscos-soft, unconstrained and
# plausible (what the constraints cost each). Needs jq, awk and python3
# with numpy and the hshfit module (build/python). Takes ~15 minutes of CPU.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-build}
case $BUILD_DIR in /*) ;; *) BUILD_DIR=$ROOT/$BUILD_DIR ;; esac
HSHFIT=$BUILD_DIR/fitter/hshfit
OUT=${OUT:-$ROOT/docs/HALFDIFF_AUTO.md}
PY=${PYTHON:-/usr/bin/python3}
[ -x "$HSHFIT" ] || { echo "no $HSHFIT (build it, or set BUILD_DIR)" >&2; exit 1; }
command -v jq >/dev/null || { echo "jq is needed" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

pct() { awk -v x="$1" 'BEGIN { printf "%.3g %%", 100 * x }'; }

# score MODEL TEST: rel_rms of f over the samples with theta_i, theta_o <= 80
# degrees (eval's CSV columns value_pred and value_measured, found by name:
# models with a covariance add value_se, value_lo and value_hi between them).
score() {
  "$HSHFIT" eval "$1" "$2" --max-theta-deg 80 -o "$work/pred.csv" >/dev/null
  awk -F, 'NR == 1 { for (k = 1; k <= NF; k++) { if ($k == "value_pred") p = k; if ($k == "value_measured") m = k }
                     if (!p || !m) { print "no value_pred/value_measured column" > "/dev/stderr"; exit 1 } next }
           $m > 0 { r = ($p - $m) / $m; a += r * r; n++ } END { if (n) printf "%.6g\n", sqrt(a / n) }' \
    "$work/pred.csv"
}

# timed OUT.json ARGS...: hshfit ARGS --json -q > OUT.json; prints "cpu_s wall_s rss_MB".
timed() {
  local out=$1
  shift
  /usr/bin/time -f "%U %S %e %M" -o "$work/time.txt" "$HSHFIT" "$@" --json -q >"$out"
  awk '{ printf "%.1f %.1f %d\n", $1 + $2, $3, $4 / 1024 }' "$work/time.txt"
}

# target NAME TARGET SYNTH_ARGS...: the section of one BRDF.
target() {
  local name=$1 goal=$2
  shift 2
  "$HSHFIT" synth -o "$work/$name.train.h5" --samples 30000 --seed 1 --noise 0.01 "$@" >/dev/null
  "$HSHFIT" synth -o "$work/$name.test.h5" --samples 29400 --seed 2 "$@" >/dev/null
  echo "| --auto run | chosen | coefficients | CV rel_rms (<= 85 deg) | fresh rel_rms (<= 80 deg) | target | CPU s (selection + fit) | of which log-link CV s (wall) | peak MB |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  local run cpu wall rss j args
  for run in default no-plausible caps-none identity-log; do
    case $run in
      default) args=() ;;
      no-plausible) args=(--no-plausible) ;;
      caps-none) args=(--degree-caps none) ;;
      identity-log) args=(--links identity,log) ;;
    esac
    read -r cpu wall rss < <(timed "$work/$name.$run.json" fit "$work/$name.train.h5" -o "$work/$name.$run.h5" \
      --auto --max-coefficients 120 "${args[@]}")
    j=$work/$name.$run.json
    local e
    e=$(score "$work/$name.$run.h5" "$work/$name.test.h5")
    echo "| \`--auto --max-coefficients 120${args[*]:+ ${args[*]}}\` |" \
      "$(jq -r '.auto.chosen | "\(.basis) order \(.order), warp \(.theta_h_warp), caps \(if .theta_d_order < 0 and .phi_d_order < 0 then "none" else "\(.theta_d_order):\(.phi_d_order)" end), \(.link) link, \(.target)"' "$j")" \
      "| $(jq -r .auto.chosen.n_kept "$j") | $(pct "$(jq -r .auto.chosen.cv_rel_rms "$j")") | $(pct "$e") | $goal" \
      "| $cpu | $(jq -r '.auto.log_link.time_s' "$j" | awk '{ printf "%.1f", $1 }') | $rss |"
  done
  echo
  echo "The unwarped, uncapped identity-linked candidate of the same order scored $(jq -r --arg o \
    "$(jq -r .auto.chosen.order "$work/$name.default.json")" \
    '[.auto.candidates[] | select(.basis == "halfdiff-hsh" and .theta_h_warp == 1 and .theta_d_order == -1 and .phi_d_order == -1 and .link == "identity" and (.order | tostring) == $o and .target == "brdf-coscos")][0].cv_rel_rms // "n/a"' \
    "$work/$name.default.json" | awk '{ if ($1 == "n/a") print $1; else printf "%.3g %%", 100 * $1 }') CV rel_rms in the default run."
  echo
  # The chosen variant at other sizes (explicit options, lambda 0).
  local fam gamma link tgt pd qd order
  j=$work/$name.default.json
  fam=$(jq -r .auto.chosen.basis "$j")
  gamma=$(jq -r .auto.chosen.theta_h_warp "$j")
  link=$(jq -r .auto.chosen.link "$j")
  tgt=$(jq -r .auto.chosen.target "$j")
  pd=$(jq -r .auto.chosen.theta_d_order "$j")
  qd=$(jq -r .auto.chosen.phi_d_order "$j")
  order=$(jq -r .auto.chosen.order "$j")
  echo "The default run's variant ($fam, warp $gamma, theta_d order $pd, phi_d order $qd (-1: none), $link link, $tgt, lambda 0) against size, same data:"
  echo
  echo "| order | coefficients | fresh rel_rms (<= 80 deg) | CPU s |"
  echo "| --- | --- | --- | --- |"
  local n orders
  if [ "$pd" = -1 ] && [ "$qd" = -1 ]; then orders="6 7 8 9"; else orders="$((order - 2)) $order $((order + 3)) $((order + 6))"; fi
  for n in $orders; do
    read -r cpu wall rss < <(timed "$work/fit.json" fit "$work/$name.train.h5" -o "$work/m.h5" --basis "$fam" \
      --order "$n" --theta-h-warp "$gamma" --theta-d-order "$pd" --phi-d-order "$qd" --link "$link" --target "$tgt" \
      --no-complement --no-checks)
    echo "| $n | $(jq -r .n_coefficients "$work/fit.json") | $(pct "$(score "$work/m.h5" "$work/$name.test.h5")") | $cpu |"
  done
  # The same variant with brdf-coscos and brdf-coscos-soft (model.h),
  # unconstrained and plausible: what the constraints cost each target.
  echo
  echo "The same variant at order $order with either cosine target, unconstrained and \`--plausible\` (docs/FITTER.md, \"The soft cosine target\"); albedo at the horizon by tools/model_albedo.py (48 x 96 rule graded toward the forward direction, phi_i = 0):"
  echo
  echo "| target | fit | fresh rel_rms (<= 80 deg) | active constraints (f >= 0, albedo) | report: min f / albedo max (<= 89 deg) | albedo at 89.9 / 90 deg | CPU s |"
  echo "| --- | --- | --- | --- | --- | --- | --- |"
  local t pl
  for t in brdf-coscos brdf-coscos-soft; do
    for pl in "" --plausible; do
      read -r cpu wall rss < <(timed "$work/fit.json" fit "$work/$name.train.h5" -o "$work/m.h5" --basis "$fam" \
        --order "$order" --theta-h-warp "$gamma" --theta-d-order "$pd" --phi-d-order "$qd" --target "$t" \
        --no-complement ${pl:+"$pl"})
      j=$work/fit.json
      echo "| $t | ${pl:-unconstrained} | $(pct "$(score "$work/m.h5" "$work/$name.test.h5")")" \
        "| $(jq -r 'if .plausible then "\(.plausible.active_nonnegative), \(.plausible.active_albedo)" else "-" end' "$j")" \
        "| $(jq -r '"\(.checks.min_value) \(.checks.albedo_max)"' "$j" | awk '{ printf "%.3g / %.3g", $1, $2 }')" \
        "| $(PYTHONPATH=$BUILD_DIR/python "$PY" "$ROOT/tools/model_albedo.py" "$work/m.h5" 89.9 90) | $cpu |"
    done
  done
}

{
  cat <<EOF
# Issue 17 targets with \`fit --auto\` (warp, degree caps and link chosen)

Generated by \`tools/halfdiff_auto_targets.sh\` (do not edit by hand; rerun
it) on $(date -u +%Y-%m-%d) ($(nproc) cores, shared: CPU seconds are the
cost measure, wall time depends on the load). The targets (issue 17):
\`fit --auto --max-coefficients 120\` on 30 000 uniform samples with 1 %
noise, scored on fresh noise-free samples with theta_i, theta_o <= 80
degrees against the analytic truth. \`--auto\` scores the half/difference
families at theta_h warps 1, 0.5 and 0.35, each uncapped and with the
degree caps P:Q = 4:2, 5:2 and 6:4 (functions with p <= P in theta_d and
|q| <= Q in phi_d only, the order N bounding theta_h; basis.h), with the
identity link; \`--no-plausible\` fits the choice unconstrained,
\`--degree-caps none\` scores the uncapped family alone (the
selection before the caps), \`--links identity,log\` adds the log link for
the best identity candidate (model_selection.h). The final fit is the
default plausible (constrained) one. "CV rel_rms" is the selection's own
score (5 random folds, theta <= 85 degrees); "coefficients" those the final model keeps.

## Sharp lobe (rho_s 0.458, m 0.125)

EOF
  target sharp "<= 2 %" --model cook-torrance --rho-s 0.458 --m 0.125
  cat <<'EOF'

## Skin means (rho_s 0.3753, m 0.3032)

EOF
  target skin "<= 0.4 %" --model cook-torrance
} >"$work/out.md"
if [ -f "$OUT" ] && grep -q '^## Discussion' "$OUT"; then
  { echo; sed -n '/^## Discussion/,$p' "$OUT"; } >>"$work/out.md"
fi
mv "$work/out.md" "$OUT"
echo "wrote $OUT"
