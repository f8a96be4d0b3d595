#!/usr/bin/env bash
# Installs hshfit's build and run dependencies from Debian 12 packages only.
# Idempotent: installs only what is missing. Needs root or sudo for apt-get.
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libhdf5-dev libopenblas-dev
  libgtest-dev libgmock-dev libbenchmark-dev libboost-math-dev
  libcli11-dev nlohmann-json3-dev libnanoflann-dev libssl-dev
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py python3-pytest
  libopenmpi-dev openmpi-bin jq
  python3-dev python3-pybind11 pybind11-dev python3-pytest glslang-tools
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
