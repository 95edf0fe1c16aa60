#!/usr/bin/env bash
# Installs every Debian package langground needs. Idempotent: when everything is already there it
# does nothing (no apt-get update). Only Debian's own repositories are used.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config ccache
  # simulator, images, scenario files
  libeigen3-dev libopencv-dev nlohmann-json3-dev
  # DDS (type support generated at build time by fastddsgen) and the Cyclone interop check
  libfastrtps-dev fastddsgen fastdds-tools default-jre-headless cyclonedds-dev cyclonedds-tools
  # headless rendering: EGL + desktop GL (Mesa llvmpipe on CPU machines)
  libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  # art
  freedoom
  # trainer: LibTorch; OpenBLAS-openmp, without which LibTorch falls back to reference BLAS (16-27x slower)
  libtorch-dev libdnnl-dev libopenblas0-openmp libblas-dev
  # tests
  libgtest-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
