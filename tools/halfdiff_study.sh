#!/usr/bin/env bash
# Regenerates docs/HALFDIFF.md: the half/difference family halfdiff-hsh
# against the standard isotropic families (issue 9, items 4 and 5), and its
# anisotropic variant halfdiff-hsh-aniso against helmholtz-hsh, zernike-aniso
# and halfdiff-hsh on anisotropic Cook-Torrance (item 2), through the hshfit
# command line only.
#
#   BUILD_DIR=build-hd tools/halfdiff_study.sh      # default BUILD_DIR=build
#
# Cook-Torrance (skin means; a sharp lobe; anisotropic, m_x 0.2, m_y 0.4):
# 30 000 uniform training pairs
# (seed 1), plain least squares (qr, lambda 0) on --target brdf-coscos,
# scored as rel_rms of f at fresh uniform pairs (seed 2; 29 400 drawn, about
# 20 000 with theta_i, theta_o <= 80 degrees), split into non-grazing
# (theta_i <= 70 degrees) and grazing incidence. Measured data
# (../shared/data, or HSH_SHARED_DATA): NIST PTFE at 532 nm and the ALTA
# retro-reflective tape, train and held-out (--validate --fold-kind
# incidence) rel_rms, plain and with --regulariser smoothness --lambda-rule
# cv; skipped when the data is absent. Issue 17: warped (--theta-h-warp) and
# log-linked (--link log) half/difference rows, a sharper lobe (m 0.05), and
# the issue's targets with 1 % training noise. Needs jq and awk. Takes ~15
# minutes on the shared 2-core machine.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-build}
case $BUILD_DIR in /*) ;; *) BUILD_DIR=$ROOT/$BUILD_DIR ;; esac
HSHFIT=$BUILD_DIR/fitter/hshfit
DATA=${HSH_SHARED_DATA:-$ROOT/../shared/data}
OUT=${OUT:-$ROOT/docs/HALFDIFF.md}
[ -x "$HSHFIT" ] || { echo "no $HSHFIT (build it, or set BUILD_DIR)" >&2; exit 1; }
command -v jq >/dev/null || { echo "jq is needed" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Families and orders swept for the analytic BRDFs: "family=o1,o2,..."
# words, the first family being the one the equal-size table compares.
# "family:gamma[:log]=..." is the family with --theta-h-warp gamma (and
# --link log): a variant row of the first table (issue 17), not counted in
# the equal-size table.
ISOTROPIC_SWEEP="halfdiff-hsh=2,3,4,5,6,7,8 isotropic-hsh=4,5,6,7,8,9,10 zernike-iso=6,8,10,12,14,16"
# The warped and log-linked half/difference rows (issue 17).
WARP_SWEEP="halfdiff-hsh:0.5=4,6,8 halfdiff-hsh:0.35=4,6,8 halfdiff-hsh:0.5:log=4,6 halfdiff-hsh:0.35:log=6 halfdiff-hsh:1:log=6"
# Issue 17's targets at <= 120 coefficients (with 1 % noise in training).
TARGET_SWEEP="halfdiff-hsh=6 halfdiff-hsh:0.5=6 halfdiff-hsh:0.35=6 halfdiff-hsh:1:log=6 halfdiff-hsh:0.5:log=6 halfdiff-hsh:0.35:log=6"
# The sharper lobe (m 0.05): half/difference rows and the best standard ones.
SHARPER_SWEEP="halfdiff-hsh=4,6,8 isotropic-hsh=8 zernike-iso=12,16 $WARP_SWEEP halfdiff-hsh:0.25=6,8"
# Comparable sizes: halfdiff-hsh-aniso 45/128/325/648, helmholtz-hsh
# 45/136/325/666, zernike-aniso 55/120/231/406/666, halfdiff-hsh
# 45/112/225/396/637 coefficients.
ANISOTROPIC_SWEEP="halfdiff-hsh-aniso=2,3,4,5 helmholtz-hsh=2,3,4,5 zernike-aniso=3,4,5,6,7 halfdiff-hsh=4,6,8,10,12 halfdiff-hsh-aniso:0.5=3,4 halfdiff-hsh:0.5=6,8,10 halfdiff-hsh:0.5:log=6"

# pct X: X as a percentage with 3 significant digits.
pct() { awk -v x="$1" 'BEGIN { printf "%.3g %%", 100 * x }'; }

# score MODEL TEST: "all non_grazing grazing" rel_rms of f over the samples
# with theta_i, theta_o <= 80 degrees (eval's CSV columns theta_i (1),
# value_pred and value_measured, found by name: _se, _lo, _hi come between
# them when the model has a covariance).
score() {
  "$HSHFIT" eval "$1" "$2" --max-theta-deg 80 -o "$work/pred.csv" >/dev/null
  awk -F, 'NR == 1 { for (k = 1; k <= NF; ++k) { if ($k == "value_pred") p = k; if ($k == "value_measured") v = k } next }
    $v > 0 {
      r = ($p - $v) / $v; a += r * r; na++
      if ($1 > 7 * 3.14159265358979 / 18) { g += r * r; ng++ } else { n += r * r; nn++ }
    } END { printf "%.6g %.6g %.6g %d\n", sqrt(a / na), sqrt(n / nn), sqrt(g / ng), na }' "$work/pred.csv"
}

# analytic NAME SWEEP SYNTH_ARGS...: the sweep table, and rows "family order
# K all" in $work/NAME.rows. $TRAIN_ARGS (e.g. "--noise 0.01") go to the
# training synth only: the scores are always against the exact values.
analytic() {
  local name=$1 sweep=$2
  shift 2
  # shellcheck disable=SC2086
  "$HSHFIT" synth -o "$work/$name.train.h5" --samples 30000 --seed 1 "$@" ${TRAIN_ARGS:-} >/dev/null
  "$HSHFIT" synth -o "$work/$name.test.h5" --samples 29400 --seed 2 "$@" >/dev/null
  : >"$work/$name.rows"
  echo "| family | order | coefficients | condition | rel_rms, theta <= 80 deg | non-grazing | grazing (theta_i > 70 deg) |"
  echo "| --- | --- | --- | --- | --- | --- | --- |"
  local spec fam n variant gamma link label
  for spec in $sweep; do
    variant=${spec%%=*}
    IFS=: read -r fam gamma link <<<"$variant"
    gamma=${gamma:-1}
    [ "$link" = log ] || link=identity
    label=$fam
    [ "$gamma" = 1 ] || label="$label, warp $gamma"
    [ "$link" = identity ] || label="$label, log link"
    for n in $(tr , ' ' <<<"${spec#*=}"); do
      local fit
      fit=$("$HSHFIT" fit "$work/$name.train.h5" -o "$work/m.h5" --basis "$fam" --order "$n" \
        --theta-h-warp "$gamma" --link "$link" --target brdf-coscos --solver qr --json -q)
      local k cond
      k=$(jq -r .n_coefficients <<<"$fit")
      cond=$(jq -r '.condition' <<<"$fit" | awk '{ printf "%.2g", $1 }')
      read -r all ng gr count < <(score "$work/m.h5" "$work/$name.test.h5")
      if [ "$variant" = "$fam" ]; then echo "$fam $n $k $all" >>"$work/$name.rows"; fi
      echo "| $label | $n | $k | $cond | $(pct "$all") | $(pct "$ng") | $(pct "$gr") |"
    done
  done
  echo
  echo "Scored at $count fresh samples."
}

# equal_size NAME FAMILY [OTHERS]: for each FAMILY order, the other model
# (other family, any tested order) nearest in size, and the best one with at
# most as many coefficients, with the ratios of their errors to FAMILY's.
equal_size() {
  local ref=$2 others=${3:-standard}
  echo "| $ref order (K) | rel_rms | nearest-size $others model | its rel_rms | ratio | best $others with <= K | its rel_rms | ratio |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
  awk -v ref="$ref" '$1 == ref { hk[++n] = $3; he[n] = $4; ho[n] = $2 }
       $1 != ref { fam[++m] = $1; o[m] = $2; k[m] = $3; e[m] = $4 }
       function d(x) { return x < 0 ? -x : x }
       END {
         for (i = 1; i <= n; i++) {
           near = 1; best = -1
           for (j = 1; j <= m; j++) {
             if (d(k[j] - hk[i]) < d(k[near] - hk[i])) near = j
             if (k[j] <= hk[i] && (best < 0 || e[j] < e[best])) best = j
           }
           printf "| %d (%d) | %.3g %% | %s %d (%d) | %.3g %% | %.1fx |", ho[i], hk[i], 100 * he[i],
                  fam[near], o[near], k[near], 100 * e[near], e[near] / he[i]
           if (best < 0) printf " none tested | | |\n"
           else printf " %s %d (%d) | %.3g %% | %.1fx |\n", fam[best], o[best], k[best], 100 * e[best], e[best] / he[i]
         }
       }' "$work/$1.rows"
}

# measured FILE CHANNEL_ARGS: train and held-out rel_rms per family/order.
measured() {
  local file=$1
  shift
  echo "| family | order | K | train rel_rms | train nrmse | held-out rel_rms | held-out nrmse | smoothness cv: lambda | train rel_rms | held-out rel_rms | held-out nrmse |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  local fam n
  for spec in "halfdiff-hsh 2" "halfdiff-hsh 4" "halfdiff-hsh 6" "isotropic-hsh 2" "isotropic-hsh 4" \
    "isotropic-hsh 6" "zernike-iso 4" "zernike-iso 8" "zernike-iso 12"; do
    read -r fam n <<<"$spec"
    local plain reg
    plain=$("$HSHFIT" fit "$file" -o "$work/m.h5" "$@" --basis "$fam" --order "$n" \
      --validate --fold-kind incidence --json -q)
    reg=$("$HSHFIT" fit "$file" -o "$work/m.h5" "$@" --basis "$fam" --order "$n" \
      --validate --fold-kind incidence --regulariser smoothness --lambda-rule cv --json -q)
    echo "| $fam | $n | $(jq -r .n_coefficients <<<"$plain") | $(pct "$(jq -r .train.rel_rms <<<"$plain")")" \
      "| $(pct "$(jq -r .train.nrmse <<<"$plain")")" \
      "| $(pct "$(jq -r .validation.rel_rms <<<"$plain")") | $(pct "$(jq -r .validation.nrmse <<<"$plain")")" \
      "| $(jq -r .lambda <<<"$reg" | awk '{ printf "%.2g", $1 }')" \
      "| $(pct "$(jq -r .train.rel_rms <<<"$reg")") | $(pct "$(jq -r .validation.rel_rms <<<"$reg")")" \
      "| $(pct "$(jq -r .validation.nrmse <<<"$reg")") |"
  done
  echo
  echo "Folds: $(jq -r .validation.folds <<<"$plain")."
}

# measured_data SOURCE TITLE FIT_ARGS...: a section for one measured file,
# converted first; skipped with a note when the file is absent.
measured_data() {
  local source=$1 title=$2
  shift 2
  if [ ! -f "$source" ]; then
    echo "$title: skipped ($source absent)."
    return
  fi
  "$HSHFIT" convert "$source" -o "$work/data.h5" >/dev/null 2>&1
  echo "### $title"
  echo
  measured "$work/data.h5" "$@"
}

{
  cat <<'EOF'
# Half/difference reciprocal HSH (halfdiff-hsh, halfdiff-hsh-aniso): measurements

Generated by `tools/halfdiff_study.sh` (do not edit by hand; rerun it).
The family, its coordinates and its numerics are described in
`libhsh/include/hsh/halfdiff.h` and `libhsh/include/hsh/basis.h`
(CONVENTIONS.md section 3). The discussion below the tables was written from
the numbers of the run that produced them.

Set-up (issue 9, item 4): 30 000 uniform training pairs, plain least squares
(`--solver qr --lambda 0`) on `--target brdf-coscos`, scored as rel_rms of f
at fresh uniform pairs with theta_i, theta_o <= 80 degrees, also split into
non-grazing and grazing incidence (theta_i above 70 degrees). "condition" is
the 2-norm condition of the design matrix: halfdiff-hsh is orthonormal on its
(theta_h, d) domain, not on Omega x Omega, and its condition grows quickly
with the order, so fit it with qr/cod/svd (the normal-equation solvers llt
and ldlt square it) or regularise.

Issue 17 rows: "warp G" is `--theta-h-warp G` (theta_h enters the basis as
(pi/2) (theta_h / (pi/2))^G, basis.h), "log link" is `--link log` (the
fitted f cos theta_i cos theta_o = exp(B c), Levenberg-Marquardt from the
log-space fit; "condition" is then that of its Jacobian at the solution).
They are not counted in the equal-size tables.

## Cook-Torrance at the paper's skin means (rho_s 0.3753, m 0.3032, n 1.4433)

EOF
  analytic skin "$ISOTROPIC_SWEEP $WARP_SWEEP" --model cook-torrance
  echo
  equal_size skin halfdiff-hsh
  cat <<'EOF'

## Sharp lobe (rho_s 0.458, m 0.125)

EOF
  analytic sharp "$ISOTROPIC_SWEEP $WARP_SWEEP" --model cook-torrance --rho-s 0.458 --m 0.125
  echo
  equal_size sharp halfdiff-hsh
  cat <<'EOF'

## Sharper lobe (rho_s 0.458, m 0.05)

EOF
  analytic sharper "$SHARPER_SWEEP" --model cook-torrance --rho-s 0.458 --m 0.05
  cat <<'EOF'

## Issue 17 targets: 1 % noise, <= 120 coefficients

The same set-up with `--noise 0.01` in the 30 000 training samples (scored
against the exact values at the fresh pairs), halfdiff-hsh order 6 (112
coefficients) with explicit options: the issue's targets are rel_rms
<= 2 % (sharp lobe) and <= 0.4 % (skin means) for `fit --auto
--max-coefficients 120`; what `--auto` chooses (warp and link included) and
scores is in docs/HALFDIFF_AUTO.md (tools/halfdiff_auto_targets.sh).

### Sharp lobe (rho_s 0.458, m 0.125), 1 % noise

EOF
  TRAIN_ARGS="--noise 0.01" analytic sharp_noisy "$TARGET_SWEEP" --model cook-torrance --rho-s 0.458 --m 0.125
  cat <<'EOF'

### Skin means, 1 % noise

EOF
  TRAIN_ARGS="--noise 0.01" analytic skin_noisy "$TARGET_SWEEP" --model cook-torrance
  cat <<'EOF'

## Anisotropic Cook-Torrance (m_x 0.2, m_y 0.4, phi_a 0; skin rho_s, n)

The defaults of `hshfit synth --model cook-torrance-aniso`. halfdiff-hsh-aniso
(full HSH products in h and d, basis.h) against the anisotropic standard
families and the isotropic halfdiff-hsh at comparable sizes; "other" in the
second table means any other family in the sweep, halfdiff-hsh included.

EOF
  analytic aniso "$ANISOTROPIC_SWEEP" --model cook-torrance-aniso
  echo
  equal_size aniso halfdiff-hsh-aniso other
  echo
  echo "## Measured data"
  echo
  measured_data "$DATA/ptfe-nist/PTFE.data.csv" \
    "NIST PTFE, 532 nm (1824 samples, 6 incidences 0-75 degrees; --target brdf)" --channel 532nm
  echo
  measured_data "$DATA/alta-retro/retro-3M-jaune.dat" \
    "Retro-reflective 3M tape (ALTA, 7311 samples, incidences 15, 30, 60 degrees; --target brdf)"
} >"$work/out.md"

# Keep the hand-written discussion (everything from "## Discussion" on).
if [ -f "$OUT" ] && grep -q '^## Discussion' "$OUT"; then
  { echo; sed -n '/^## Discussion/,$p' "$OUT"; } >>"$work/out.md"
fi
mkdir -p "$(dirname "$OUT")"
mv "$work/out.md" "$OUT"
echo "wrote $OUT"
