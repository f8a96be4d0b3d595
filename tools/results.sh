#!/usr/bin/env bash
# Regenerates every study behind docs/RESULTS.md (issue 7) in one go: builds
# hshfit and the study programs, then runs each report generator, which
# rewrites its own page and figures in docs/. Each generator can also be run
# alone (the command is in docs/RESULTS.md next to its section).
#
#   tools/results.sh [BUILD_DIR]        # default: build; ~45 min on 2 cores
#
# Needs tools/setup.sh's packages (python3-matplotlib, -h5py, -scipy, jq).
# The measured data (../shared/data) is used where present and skipped with
# a message where absent.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-build}
case $build in /*) ;; *) build=$root/$build ;; esac
py=/usr/bin/python3

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$(nproc)" --target hshfit stability_study paper_study >/dev/null
cd "$root"
step() { echo "== $* ($(date +%H:%M:%S), load $(cut -d' ' -f1 /proc/loadavg))" >&2; "$@"; }
step "$py" tools/speed_accuracy_study.py --hshfit "$build/fitter/hshfit"   # docs/SPEED_ACCURACY.md
step "$py" tools/stability_study.py --build "$build"                        # docs/STABILITY.md
step "$py" tools/paper_study.py --build "$build"                            # docs/PAPER.md
step "$py" tools/plot_model.py --docs --hshfit "$build/fitter/hshfit"       # docs/PICTURES.md
step env BUILD_DIR="$build" tools/halfdiff_study.sh                         # docs/HALFDIFF.md
echo "results: docs/SPEED_ACCURACY.md docs/STABILITY.md docs/PAPER.md docs/PICTURES.md docs/HALFDIFF.md" >&2
