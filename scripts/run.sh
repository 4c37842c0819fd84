#!/usr/bin/env bash
# The main job of the README on the built-in default scene: installs what is
# missing, builds, then evaluates the modulated field of the default scene.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
out="${DSAVOID_OUT:-$root/out}"
mkdir -p "$out"
"$root/build/bin/dsavoid" field --scene "$root/configs/scenes/default.yaml" \
  --points "$root/data/default_points.csv" --out "$out/field.csv"
echo "run: modulated field of configs/scenes/default.yaml -> $out/field.csv"
