#!/usr/bin/env bash
# Installs what auvsim needs on Debian 12 (idempotent: only missing packages
# are installed) and builds it into build/. Used by run.sh, test.sh and CI.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git python3 python3-numpy
  libsdl2-dev libsdl2-ttf-dev libx11-dev libepoxy-dev libcglm-dev libhwloc-dev
  libgdal-dev libjson-c-dev libstb-dev libfontconfig-dev fonts-dejavu-core libcairo2-dev
  libegl-dev libegl-mesa0 libgl1-mesa-dri xvfb xauth parallel
  libproj-dev libpcap-dev tshark
  proj-data proj-bin
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "auvsim setup: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" != 0 ]; then
    if command -v sudo >/dev/null; then SUDO=sudo; else
      echo "auvsim setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
    fi
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

BUILD_DIR=${AUVSIM_BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo ${AUVSIM_CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
