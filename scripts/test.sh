#!/usr/bin/env bash
# The test command of the README: installs what is missing, builds (Release,
# in build/) and runs every test, then the fuzzers briefly (clang, in
# build-fuzz/). Exits non-zero on any failure.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
dsavoid_build
cd "$root/build"
ctest --output-on-failure -j"$(nproc)" --timeout 600
# The fuzzers of the readers, a few seconds each on a corpus grown from the
# seeds (docs/reliability.md; scripts/fuzz.sh TARGET SECONDS for more).
"$root/scripts/fuzz.sh" all "${DSAVOID_FUZZ_SECONDS:-4}"
