#!/usr/bin/env bash
# The test command of the README: installs what is missing, builds (Release,
# in build/) and runs every test, then the fuzzers briefly (clang, in
# build-fuzz/). The tests include the sanitized slice: the tests of the
# core, geometry, io and sim stages run a second time against ASan + UBSan
# builds of those stages (asan/<Suite>.<Case>; docs/reliability.md says what
# it leaves out and why). Exits non-zero on any failure.
#
#   scripts/test.sh              # what CI runs (.ci/run)
#   scripts/test.sh --sanitize   # the whole suite under ASan + UBSan only
#                                # (build-asan/, about 2x the Release build)
#
# DSAVOID_FUZZ_SECONDS (default 4) is each fuzz target's time.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

sanitize_only=0
case "${1:-}" in
  "") ;;
  --sanitize) sanitize_only=1 ;;
  *)
    echo "test.sh: unknown argument '$1' (usage: scripts/test.sh [--sanitize])" >&2
    exit 2
    ;;
esac

if [ "$sanitize_only" = 1 ]; then
  DSAVOID_SETUP_NO_CONFIGURE=1 source "$root/scripts/setup.sh"
  build="$root/build-asan"
  # -O1 -g1 come from DSAVOID_SANITIZE (CMakeLists.txt); no benchmarks, no
  # Python module (an ASan runtime cannot be loaded into a plain python3).
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Sanitize \
    -DDSAVOID_SANITIZE=ON -DDSAVOID_BUILD_BENCH=OFF \
    -DDSAVOID_BUILD_PYTHON=OFF >/dev/null
  cmake --build "$build" -j"$(nproc)"
  # Leaks, heap errors and undefined behaviour all fail the test. ASan
  # makes the slowest tests (the recognition accuracy over random poses)
  # run past 900 s on a shared machine (2668 s at nice 19 beside other
  # work, 2026-12-24): 5400 s each.
  cd "$build"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j"$(nproc)" --timeout 5400
  exit 0
fi

source "$root/scripts/setup.sh"
dsavoid_build
cd "$root/build"
ctest --output-on-failure -j"$(nproc)" --timeout 600
# The fuzzers of the readers, a few seconds each on a corpus grown from the
# seeds (docs/reliability.md; scripts/fuzz.sh TARGET SECONDS for more).
"$root/scripts/fuzz.sh" all "${DSAVOID_FUZZ_SECONDS:-4}"
