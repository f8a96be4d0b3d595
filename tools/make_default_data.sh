#!/usr/bin/env bash
# Generates data/default.h5, the measurement file of the README's first
# command: Cook-Torrance with the paper's skin means (m 0.3032, rho_s 0.3753,
# rho_d 0.6247, n_ior 1.4433) on a gonioreflectometer grid (theta_i 0, 15,
# ..., 75 degrees x 18 theta_o x 36 phi_o = 3888 pairs), 1 % relative noise
# with per-sample sigma, seed 1. Deterministic: the same bits of values on
# every platform (see fitter/include/hshfit/sampling.h).
#
# Usage: [HSHFIT=BINARY] tools/make_default_data.sh [BINARY [OUTPUT]]
#   binary: the argument, else $HSHFIT, else build/fitter/hshfit in the repo;
#   output: data/default.h5 in the repo.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
hshfit="${1:-${HSHFIT:-$root/build/fitter/hshfit}}"
out="${2:-$root/data/default.h5}"
if [ ! -x "$hshfit" ]; then
  echo "make_default_data: no hshfit binary at $hshfit (build first, or pass its path)" >&2
  exit 1
fi
mkdir -p "$(dirname "$out")"
"$hshfit" synth -o "$out" --model cook-torrance \
  --m 0.3032 --rho-s 0.3753 --rho-d 0.6247 --n-ior 1.4433 \
  --sampling gonio --theta-i-deg 0,15,30,45,60,75 --n-theta-o 18 --n-phi-o 36 \
  --noise 0.01 --with-sigma --seed 1
