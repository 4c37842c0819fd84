#!/usr/bin/env bash
# The test command of the README: installs what is missing, builds (Release,
# in build/) and runs every test. Exits non-zero on any failure.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
dsavoid_build
cd "$root/build"
ctest --output-on-failure -j"$(nproc)" --timeout 600
