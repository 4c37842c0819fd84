#!/usr/bin/env bash
# Runs the modulation benchmark and regenerates docs/performance.md's table
# and docs/figures/modulation_scaling.svg. Usage: scripts/bench.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
dsavoid_build modulation_bench
command -v python3 >/dev/null || { apt-get update -q && apt-get install -y -q python3; }
json="$root/build/modulation_bench.json"
"$root/build/bin/modulation_bench" --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_min_time=0.2 \
  --benchmark_out="$json" --benchmark_out_format=json >/dev/null
python3 "$root/scripts/bench_report.py" "$json" \
  "$root/docs/figures/modulation_scaling.svg" > "$root/build/modulation_table.md"
cat "$root/build/modulation_table.md"
