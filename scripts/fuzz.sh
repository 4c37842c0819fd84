#!/usr/bin/env bash
# Fuzzes the readers with libFuzzer (clang, ASan + UBSan):
#
#   scripts/fuzz.sh TARGET SECONDS   one target (names: scripts/fuzz.sh list)
#   scripts/fuzz.sh all SECONDS      every target, SECONDS each
#   scripts/fuzz.sh list             the target names
#
# Builds tests/fuzz/ into build-fuzz/ (the readers only: no PCL/CGAL/OpenCV),
# seeds build-fuzz/corpus/<target> from the project's fixtures
# (scripts/fuzz_corpus.py) and from tests/fuzz/regressions/<target>/, and
# keeps the corpus between runs. A crash, sanitizer report, leak, timeout
# (10 s per input) or out-of-memory (2 GB) stops the run with exit code 1
# and leaves the input in build-fuzz/artifacts/<target>/; copy it to
# tests/fuzz/regressions/<target>/ once fixed (the regression test
# tests/library/fuzz_regression_test.cc replays every file there).
# Exit 2 on bad usage.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
targets=(pcd ply off obj scene stream library_entry field_csv field_npy
  classes perception_config)

usage() {
  echo "usage: scripts/fuzz.sh TARGET|all SECONDS | list" >&2
  echo "targets: ${targets[*]}" >&2
  exit 2
}

[ $# -ge 1 ] || usage
if [ "$1" = list ]; then
  printf '%s\n' "${targets[@]}"
  exit 0
fi
[ $# -eq 2 ] || usage
what="$1"
seconds="$2"
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz: SECONDS must be a positive integer, got '$seconds'" >&2
  exit 2
fi
if [ "$what" = all ]; then
  run=("${targets[@]}")
else
  found=0
  for t in "${targets[@]}"; do [ "$t" = "$what" ] && found=1; done
  if [ "$found" -eq 0 ]; then
    echo "fuzz: unknown target '$what'" >&2
    usage
  fi
  run=("$what")
fi

# Packages (clang and its libFuzzer runtime come with the project's list).
DSAVOID_SETUP_NO_CONFIGURE=1 source "$root/scripts/setup.sh"
build="$root/build-fuzz"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CXX=clang++ cmake -S "$root/tests/fuzz" -B "$build" \
    -DCMAKE_BUILD_TYPE=None >/dev/null
fi
fuzz_targets=()
for t in "${run[@]}"; do fuzz_targets+=(--target "${t}_fuzz"); done
cmake --build "$build" -j"$(nproc)" "${fuzz_targets[@]}" >/dev/null

python3 "$root/scripts/fuzz_corpus.py" "$build/seeds" >/dev/null
summary="$build/fuzz_summary.csv"
echo "target,seconds,runs,corpus,result" >"$summary"
status=0
for t in "${run[@]}"; do
  corpus="$build/corpus/$t"
  artifacts="$build/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  dirs=("$corpus" "$build/seeds/$t")
  if [ -d "$root/tests/fuzz/regressions/$t" ]; then
    dirs+=("$root/tests/fuzz/regressions/$t")
  fi
  log="$build/$t.log"
  result=ok
  if ! "$build/${t}_fuzz" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "${dirs[@]}" >"$log" 2>&1; then
    result=FAILED
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" |
    grep -o '[0-9]*$' || echo 0)
  size=$(find "$corpus" -type f | wc -l)
  echo "$t,$seconds,${runs:-0},$size,$result" >>"$summary"
  echo "fuzz: $t: $result, ${runs:-0} inputs in $seconds s, corpus $size" \
    "(log: $log)"
  if [ "$result" != ok ]; then
    grep -E 'ERROR|SUMMARY|terminate|Test unit written' "$log" | head -20 >&2
  fi
done
exit $status
