#!/usr/bin/env bash
# Regenerates the tables of docs/RECIPROCITY.md with the built hshfit binary:
#   BUILD_DIR=build tools/reciprocity_study.sh --write
# replaces the block between the BEGIN/END reciprocity_study markers of
# docs/RECIPROCITY.md; without --write the tables go to stdout.
# (BUILD_DIR defaults to build; SEEDS and CAL_SEEDS set the seed counts.) Synthetic studies always run; the real-data
# part reads ../shared/data (never copied into the repository) and is skipped
# with a message when it is absent. Output: markdown on stdout.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-build}"
case "$BUILD_DIR" in /*) ;; *) BUILD_DIR="$ROOT/$BUILD_DIR" ;; esac
HSHFIT="$BUILD_DIR/fitter/hshfit"
DATA="${HSH_SHARED_DATA:-$ROOT/../shared/data}"  # override to test the skip
[ -x "$HSHFIT" ] || { echo "reciprocity_study: no hshfit at $HSHFIT (build it, or set BUILD_DIR)" >&2; exit 1; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
if [ "${1:-}" = "--write" ]; then
  "$0" > "$TMP/tables.md"
  python3 - "$ROOT/docs/RECIPROCITY.md" "$TMP/tables.md" <<'PY'
import re, sys
doc, tables = sys.argv[1], open(sys.argv[2]).read()
text = open(doc).read()
begin, end = "<!-- BEGIN reciprocity_study -->", "<!-- END reciprocity_study -->"
i, k = text.index(begin) + len(begin), text.index(end)
open(doc, "w").write(text[:i] + "\n" + tables + text[k:])
PY
  echo "reciprocity_study: tables written to docs/RECIPROCITY.md" >&2
  exit 0
fi

# json FILE EXPR: a python expression over j (the parsed JSON).
json() { python3 -c "import json,sys; j=json.load(open('$1')); print($2)"; }
SEEDS="${SEEDS:-10}"    # seeds per synthetic cell
CAL_SEEDS="${CAL_SEEDS:-100}"

echo "## Synthetic: Cook-Torrance (skin means), 4000 pairs, 1 % relative noise"
echo
echo "Injected with \`hshfit synth --nonreciprocal EPS\` (EPS measured in the BRDF norm, corruption.h),"
echo "$SEEDS seeds per row; measured violation_l2 as mean [min, max]; rejections = fraction with p_value < 0.05;"
echo "model test valid = fraction judged valid (reciprocity.h section 5: fit nrmse with the complement <= 10 % without sigmas)."
echo
echo "| sampling | target | injected | violation_l2 mean [min, max] | rejections at 0.05 | model test valid |"
echo "| --- | --- | --- | --- | --- | --- |"
for sampling in uniform cosine; do
  for target in brdf-coscos brdf; do
    [ "$sampling" = uniform ] && [ "$target" = brdf ] && continue
    for eps in 0 0.01 0.05 0.2; do
      vals=""; rej=0; valid=0
      for seed in $(seq 1 "$SEEDS"); do
        "$HSHFIT" synth -o "$TMP/s.h5" --sampling "$sampling" --samples 4000 --noise 0.01 \
          --nonreciprocal "$eps" --seed "$seed" > /dev/null
        "$HSHFIT" reciprocity "$TMP/s.h5" --target "$target" --no-diagnosis --json > "$TMP/r.json"
        vals="$vals $(json "$TMP/r.json" "j['violation_l2']")"
        rej=$((rej + $(json "$TMP/r.json" "int(j['p_value'] < 0.05)")))
        valid=$((valid + $(json "$TMP/r.json" "int(j['model_test_valid'])")))
      done
      python3 - "$sampling" "$target" "$eps" "$rej" "$SEEDS" "$valid" $vals <<'PY'
import sys
s, t, e, rej, n, valid = sys.argv[1:7]
v = [float(x) for x in sys.argv[7:]]
print(f"| {s} | {t} | {float(e):.2f} | {sum(v)/len(v):.4f} [{min(v):.4f}, {max(v):.4f}] | {int(rej)/int(n):.2f} | {int(valid)/int(n):.2f} |")
PY
    done
  done
done
echo

echo "## Synthetic: calibration of the p-value (no injection)"
echo
echo "$CAL_SEEDS seeds of 500 uniform pairs, 1 % relative noise, order 3; false-positive rate = fraction with p_value < 0.05"
echo "(binomial standard error at 5 %: $(python3 -c "print(f'{(0.05*0.95/$CAL_SEEDS)**0.5:.3f}')"))."
echo
echo "| data | exactly representable | false-positive rate |"
echo "| --- | --- | --- |"
for spec in "oren-nayar --sigma 0|yes (Lambert)" "oren-nayar --sigma 0.5|no" "cook-torrance|no"; do
  model="${spec%%|*}"; exact="${spec##*|}"; rej=0
  for seed in $(seq 1 "$CAL_SEEDS"); do
    # shellcheck disable=SC2086
    "$HSHFIT" synth -o "$TMP/c.h5" --model $model --samples 500 --noise 0.01 --seed "$seed" > /dev/null
    "$HSHFIT" reciprocity "$TMP/c.h5" --order 3 --no-diagnosis --json > "$TMP/r.json"
    rej=$((rej + $(json "$TMP/r.json" "int(j['p_value'] < 0.05)")))
  done
  echo "| $model | $exact | $(python3 -c "print(f'{$rej/$CAL_SEEDS:.3f}')") |"
done
echo

echo "## Synthetic: diagnosis and pair test"
echo
"$HSHFIT" synth -o "$TMP/m.h5" --samples 4000 --noise 0.01 --cosine-mixup --seed 1 > /dev/null
"$HSHFIT" reciprocity "$TMP/m.h5" --json > "$TMP/r.json"
echo "- cosine mix-up (f cos theta_o labelled brdf): violation_l2 $(json "$TMP/r.json" "f\"{j['violation_l2']:.4f}\""),"
echo "  model test valid: $(json "$TMP/r.json" "j['model_test_valid']"), diagnosis decided by: $(json "$TMP/r.json" "j['diagnosis']['evidence']"),"
echo "  verdict: \"$(json "$TMP/r.json" "j['diagnosis']['verdict']")\""
"$HSHFIT" synth -o "$TMP/g.h5" --sampling gonio --noise 0.01 --nonreciprocal 0.1 --seed 1 > /dev/null
"$HSHFIT" reciprocity "$TMP/g.h5" --order 5 --json > "$TMP/r.json"
echo "- gonio grid (theta_i 0..75 by 15, theta_o midpoints), 10 % injected, order 5: n_pairs $(json "$TMP/r.json" "j['n_pairs']"),"
echo "  violation_l2 $(json "$TMP/r.json" "f\"{j['violation_l2']:.4f}\""), p_value $(json "$TMP/r.json" "j['p_value']"), model test valid: $(json "$TMP/r.json" "j['model_test_valid']"),"
echo "  verdict: \"$(json "$TMP/r.json" "j['verdict']")\""
echo

echo "## Real data"
echo
if [ ! -d "$DATA/ptfe-nist" ] || [ ! -d "$DATA/alta-retro" ]; then
  echo "_skipped: $DATA (ptfe-nist, alta-retro) is absent_"
  echo "reciprocity_study: $DATA absent, real-data part skipped" >&2
  exit 0
fi
"$HSHFIT" convert "$DATA/ptfe-nist/PTFE.data.csv" -o "$TMP/ptfe.h5" > /dev/null
"$HSHFIT" convert "$DATA/alta-retro/retro-3M-jaune.dat" -o "$TMP/retro.h5" > /dev/null 2>&1
# The tape relabelled as if its stored f cos theta_o were f (the cosine not
# removed on import): the ALTA header's output unit edited in a copy.
sed 's/INV_STERADIAN_COSINE_FACTOR/INV_STERADIAN/' "$DATA/alta-retro/retro-3M-jaune.dat" > "$TMP/relabelled.dat"
"$HSHFIT" convert "$TMP/relabelled.dat" -o "$TMP/relabelled.h5" > /dev/null 2>&1
row() {  # file label args...
  local f="$1" label="$2"; shift 2
  "$HSHFIT" reciprocity "$f" "$@" --json > "$TMP/r.json"
  json "$TMP/r.json" "f\"| $label | {j['n_samples']} | {j['rank_full']}/{j['n_reciprocal']+j['n_complement']} | {j['violation_l2']:.4f} | {list(j['channels'].values())[0]['violation_l2_complement']:.3g} | {j['f_statistic']:.3g} | {j['p_value']:.3g} | {list(j['channels'].values())[0]['nrmse_reciprocal']:.4f} | {'yes' if j['model_test_valid'] else 'no'} | {j['n_pairs']} | {j['pair_rel_diff_median'] if j['pair_rel_diff_median'] is None else round(j['pair_rel_diff_median'],4)} | {j['pair_rel_diff_p95'] if j['pair_rel_diff_p95'] is None else round(j['pair_rel_diff_p95'],4)} | {'n/a' if j['pair_mean_oriented_diff'] is None else round(j['pair_mean_oriented_diff'],4)} | {'n/a' if j['pair_p_value'] is None else format(j['pair_p_value'],'.2g')} | {j['verdict_from']}: {'n/a' if j['non_reciprocal'] is None else ('non-reciprocal' if j['non_reciprocal'] else 'not significant')} |\""
}
echo "Model test valid: reciprocity.h section 5. Pair mean / pair p: the mean oriented pair difference (theta_i < theta_o minus"
echo "theta_i > theta_o, relative) and its t-test p-value. Verdict: which test decides, and what it says at alpha 0.05."
echo
echo "| data | S | rank | violation_l2 | complement split | F | p_value | fit nrmse (reciprocal) | model test valid | n_pairs | pair median | pair p95 | pair mean | pair p | verdict |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for ch in 351nm 532nm 633nm 1064nm; do
  for order in 4 6; do row "$TMP/ptfe.h5" "PTFE $ch, order $order" --channel "$ch" --order "$order"; done
done
for basis in isotropic-hsh halfdiff-hsh; do
  for order in 2 4 6; do row "$TMP/retro.h5" "3M retro tape, $basis $order" --basis "$basis" --order "$order"; done
done
for basis in isotropic-hsh halfdiff-hsh; do
  row "$TMP/relabelled.h5" "3M tape relabelled (f cos theta_o as f), $basis 6" --basis "$basis"
done
echo
echo "### 3M retro tape: the cosine diagnosis as given and relabelled"
echo
echo "violation_l2 (model) and median pair_rel_diff (pairs) of each transform, order 6; the verdict is decided by the"
echo "evidence named (the pairs when the model test is not valid)."
echo
echo "| data | basis | variant | violation_l2 | pair median | evidence | best | mix-up found |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
for spec in "retro|as given" "relabelled|relabelled"; do
  f="${spec%%|*}"; label="${spec##*|}"
  for basis in isotropic-hsh halfdiff-hsh; do
    "$HSHFIT" reciprocity "$TMP/$f.h5" --basis "$basis" --json > "$TMP/r.json"
    python3 - "$TMP/r.json" "$label" "$basis" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); d = j["diagnosis"]
for v in d["variants"]:
    med = v["pair_rel_diff_median"]
    print(f"| {sys.argv[2]} | {sys.argv[3]} | {v['name']} | {v['violation_l2']:.4f} | {'n/a' if med is None else round(med, 4)} "
          f"| {d['evidence']} | {d['best']} | {'yes' if d['mixup_found'] else 'no'} |")
PY
  done
done
echo
echo "### PTFE 532 nm, order 6: where"
echo
echo '```'
"$HSHFIT" reciprocity "$TMP/ptfe.h5" --channel 532nm | sed -n '/where:/,$p'
echo '```'
echo
echo "### 3M retro-reflective tape, order 6: the whole report"
echo
echo '```'
"$HSHFIT" reciprocity "$TMP/retro.h5" | sed "s|$TMP/||"
echo '```'
echo
echo "### 3M tape relabelled, order 6: the whole report"
echo
echo '```'
"$HSHFIT" reciprocity "$TMP/relabelled.h5" | sed "s|$TMP/||"
echo '```'
