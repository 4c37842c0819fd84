#!/usr/bin/env bash
# Installs the Debian packages dsavoid needs (only those missing) and
# configures build/ (Release). Sourced by run.sh and test.sh, which then call
# dsavoid_build with the targets they need (none: everything).
set -euo pipefail

DSAVOID_PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libmuparser-dev libtbb-dev
  libfmt-dev
  libpcl-dev libcgal-dev libceres-dev libopencv-dev libopencv-contrib-dev
  libembree-dev
  pybind11-dev python3-numpy python3-pytest
  clang libclang-rt-14-dev lld
)

dsavoid_install_packages() {
  local missing=()
  local p
  for p in "${DSAVOID_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
      missing+=("$p")
    fi
  done
  if ((${#missing[@]} == 0)); then
    return 0
  fi
  echo "setup: installing ${missing[*]}" >&2
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q \
    --no-install-recommends "${missing[@]}"
}

DSAVOID_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

dsavoid_configure() {
  cmake -S "$DSAVOID_ROOT" -B "$DSAVOID_ROOT/build" \
    -DCMAKE_BUILD_TYPE=Release >/dev/null
}

# dsavoid_build [target...]: builds the given targets (default: all).
dsavoid_build() {
  local targets=()
  local t
  for t in "$@"; do targets+=(--target "$t"); done
  cmake --build "$DSAVOID_ROOT/build" -j"$(nproc)" "${targets[@]}"
}

dsavoid_install_packages
# scripts/fuzz.sh needs the packages only.
if [ "${DSAVOID_SETUP_NO_CONFIGURE:-0}" != 1 ]; then
  dsavoid_configure
fi
