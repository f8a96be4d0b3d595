# The data sets of issue 16's plausibility targets, shared by
# tools/plausibility_study.sh and tools/bench/run_plausible_bench.sh (sourced):
# 1e4 uniform Cook-Torrance samples with 1 % noise (skin means, seed 5; sharp
# lobe rho_s 0.458, m 0.125, seed 6) and data/default.h5, into $2.
# Usage: make_plausibility_data HSHFIT WORK REPO
make_plausibility_data() {
  local hshfit="$1" work="$2" repo="$3"
  "$hshfit" synth -o "$work/skin.h5" --samples 10000 --noise 0.01 --seed 5 >/dev/null
  "$hshfit" synth -o "$work/sharp.h5" --samples 10000 --noise 0.01 --seed 6 --rho-s 0.458 --m 0.125 >/dev/null
  cp "$repo/data/default.h5" "$work/default.h5"
}
