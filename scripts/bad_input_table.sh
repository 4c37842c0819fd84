#!/usr/bin/env bash
# Regenerates the table of bad-input cases and their messages in
# docs/reliability.md (between the bad-input-table markers) by running the
# CLI test tests/cli/bad_input_test.cc, which writes the table when
# DSAVOID_BAD_INPUT_TABLE is set:
#
#   scripts/bad_input_table.sh [BUILD_DIR]   (default: build)
#
# Needs BUILD_DIR/bin/{dsavoid,dsavoid-full,bad_input_test} built. Exit 1
# if the test fails (the table is still written), 2 on bad usage.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -le 1 ] || { echo "usage: scripts/bad_input_table.sh [BUILD_DIR]" >&2; exit 2; }
build="$(cd "${1:-$root/build}" && pwd)"
doc="$root/docs/reliability.md"
for f in "$build/bin/dsavoid" "$build/bin/bad_input_test"; do
  [ -x "$f" ] || { echo "bad_input_table.sh: $f not built" >&2; exit 2; }
done
table="$(mktemp)"
trap 'rm -f "$table" "$table.doc"' EXIT
status=0
DSAVOID_BIN="$build/bin/dsavoid" DSAVOID_BAD_INPUT_TABLE="$table" \
  "$build/bin/bad_input_test" > /dev/null || status=1
[ -s "$table" ] || { echo "bad_input_table.sh: the test wrote no table" >&2; exit 1; }
begin='<!-- bad-input-table:begin -->'
end='<!-- bad-input-table:end -->'
grep -qF "$begin" "$doc" && grep -qF "$end" "$doc" ||
  { echo "bad_input_table.sh: markers missing in $doc" >&2; exit 2; }
awk -v begin="$begin" -v end="$end" -v table="$table" '
  $0 == begin { print; while ((getline line < table) > 0) print line; skip = 1; next }
  $0 == end { skip = 0 }
  !skip { print }' "$doc" > "$table.doc"
mv "$table.doc" "$doc"
echo "bad_input_table.sh: $(($(wc -l < "$table") - 2)) cases written to docs/reliability.md" >&2
exit "$status"
