#!/usr/bin/env bash
# Installs every build and test dependency of imapsim from Debian 12 packages.
# Idempotent: packages already present are skipped, so a second run costs seconds.
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config git procps
  libeigen3-dev libfcl-dev libccd-dev libbox2d-dev
  libosmesa6-dev libglu1-mesa-dev
  libtorch-dev libgloo-dev libopenblas-dev libopenblas0-pthread
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev ffmpeg
  libpng-dev zlib1g-dev
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-torch
  python3-venv python3-pip python3-setuptools python3-wheel
  protobuf-compiler libprotobuf-dev libblosc-dev libexpat1-dev
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
