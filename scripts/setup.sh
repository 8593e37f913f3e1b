#!/usr/bin/env bash
# Installs every Debian package stowsim needs to build, test and run.
# Idempotent: packages already present are skipped by apt. Needs root or sudo.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libbullet-dev libbullet-extras-dev
  libassimp-dev
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libosmesa6-dev
  liburdfdom-dev
  libhdf5-dev
  libyaml-cpp-dev
  libtorch-dev libopenblas0-pthread libgloo-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libxxhash-dev
  python3-h5py python3-dev pybind11-dev python3-pytest python3-numpy python3-torch
  python3-pip python3-venv python3-setuptools python3-wheel
  clang-format
  chromium
  python3
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
