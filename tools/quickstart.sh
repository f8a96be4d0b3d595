#!/usr/bin/env bash
# README command 1: install the Debian packages hshfit needs (if missing),
# build it, and run the main job on the embedded default data:
# model selection and a reciprocal fit of gonioreflectometer samples of
# Cook-Torrance (the seed paper's skin means, 1 % noise), with held-out
# validation, physical checks and a reciprocity report.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target hshfit
HSHFIT="$BUILD_DIR/fitter/hshfit" tools/make_default_data.sh
H="$BUILD_DIR/fitter/hshfit"
echo "== the data"
"$H" info data/default.h5
echo "== fit --auto: family, fitted quantity, order and smoothness chosen by leave-one-incidence-out CV"
"$H" fit data/default.h5 -o "$BUILD_DIR/default-model.h5" --auto
echo "== how reciprocal is the data?"
"$H" reciprocity data/default.h5 || true
echo "== the model"
"$H" info "$BUILD_DIR/default-model.h5"
