#!/usr/bin/env bash
# The main job of the README on the built-in default scene
# (configs/scenes/default.yaml): installs what is missing, builds, then
# simulates the scene's trajectories around its obstacles and evaluates the
# modulated field on a grid of points. Outputs go to out/ (or $DSAVOID_OUT).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
out="${DSAVOID_OUT:-$root/out}"
mkdir -p "$out"
bin="$root/build/bin/dsavoid"
scene="$root/configs/scenes/default.yaml"
"$bin" simulate --scene "$scene" --out "$out/trajectories.csv" \
  --summary "$out/summary.json"
"$bin" field --scene "$scene" --points "$root/data/default_points.csv" \
  --out "$out/field.csv"
echo "run: default scene simulated -> $out/trajectories.csv, $out/summary.json;" \
  "field -> $out/field.csv"
