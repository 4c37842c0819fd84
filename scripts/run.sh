#!/usr/bin/env bash
# The main job of the README on the built-in default scene
# (configs/scenes/default.yaml): installs what is missing, builds, then
# simulates the scene's trajectories around its obstacles and evaluates the
# modulated field on a grid of points; then the whole mission on the 3-D
# tabletop scene (configs/scenes/tabletop.yaml), without external data:
# sample the cloud a sensor sees -> fit envelopes -> simulate the reaching
# motion around them -> check it against the true obstacles. Outputs go to
# out/ (or $DSAVOID_OUT).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/scripts/setup.sh"
# Only the tool: the tests and benchmarks are built by scripts/test.sh.
dsavoid_build dsavoid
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

# The tabletop mission. The flags are those of the chain test in
# tests/cli/sample_command_test.cc.
truth="$root/configs/scenes/tabletop.yaml"
"$bin" sample --scene "$truth" --out "$out/tabletop.pcd" \
  --table -0.6,-0.4,0.6,0.4 --viewpoint 0,-1,1 --noise 0.001 \
  --outliers 0.01 --seed 1 --summary "$out/tabletop_sample.json"
echo "run: tabletop sampled -> $out/tabletop.pcd" \
  "($(grep -m1 '"points"' "$out/tabletop_sample.json" | tr -dc 0-9) points)"
"$bin" fit --cloud "$out/tabletop.pcd" --out "$out/tabletop_obstacles.yaml" \
  --report "$out/tabletop_fit.json" --plot "$out/tabletop_fit.png"
echo "run: tabletop fitted -> $out/tabletop_obstacles.yaml" \
  "($(grep -c 'name:' "$out/tabletop_obstacles.yaml") envelopes)," \
  "$out/tabletop_fit.json, $out/tabletop_fit.png"
# The perceived scene resolves obstacles_file next to itself.
cp "$root/configs/templates/tabletop_perceived.yaml" "$out/"
"$bin" simulate --scene "$out/tabletop_perceived.yaml" \
  --out "$out/tabletop_trajectories.csv" \
  --summary "$out/tabletop_summary.json" --plot "$out/tabletop.png"
total=$(grep -o '"reached": *[a-z]*' "$out/tabletop_summary.json" | wc -l)
reached=$(grep -o '"reached": *true' "$out/tabletop_summary.json" | wc -l)
fitted_gamma=$(grep -o '"gamma_min": *[0-9.e+-]*' \
  "$out/tabletop_summary.json" | awk -F: 'NR == 1 || $2 + 0 < g { g = $2 + 0 }
  END { print g }')
echo "run: tabletop simulated around the fitted envelopes ->" \
  "$out/tabletop_trajectories.csv, $out/tabletop.png ($reached/$total" \
  "reached, min Gamma $fitted_gamma)"
# Every state against the TRUE obstacles (Gamma >= 1) and table (z > 0).
awk -F, 'NR == 1 { print "x1,x2,x3"; next } { print $3 "," $4 "," $5 }' \
  "$out/tabletop_trajectories.csv" >"$out/tabletop_states.csv"
"$bin" field --scene "$truth" --points "$out/tabletop_states.csv" \
  --out "$out/tabletop_true_field.csv"
read -r true_gamma min_z < <(awk -F, 'NR == FNR { if (FNR > 1 && (g == "" ||
  $NF + 0 < g)) g = $NF + 0; next } FNR > 1 && (z == "" || $3 + 0 < z) {
  z = $3 + 0 } END { print g, z }' "$out/tabletop_true_field.csv" \
  "$out/tabletop_states.csv")
echo "run: tabletop checked against the true scene: min Gamma $true_gamma" \
  "(>= 1: outside every true obstacle), lowest z $min_z m (table top: 0)"
if [ "$reached" -ne "$total" ] || ! awk -v f="$fitted_gamma" \
  -v g="$true_gamma" -v z="$min_z" 'BEGIN { exit !(f >= 1 && g >= 1 && z > 0) }'; then
  echo "run: tabletop FAILED: a trajectory missed the target or entered an" \
    "envelope or a true obstacle" >&2
  exit 1
fi

# The closed loop on the default stream scene (configs/streams/default.yaml,
# the Fig. 18 desk): depth camera -> perception -> tracking -> world model
# -> 500 Hz modulated DS, checked against the true meshes (docs/stream.md).
"$bin" demo --out "$out/demo"
summary="$out/demo/summary.json"
field() { grep -o "\"$1\": *[^,}]*" "$summary" | head -1 | sed 's/.*: *//'; }
echo "run: demo (closed loop, $(field frames) frames) -> $out/demo:" \
  "reached $(field reached), min clearance $(field min_clearance_m) m," \
  "penetrations $(field penetrations), perception $(field perception_hz) Hz"
if [ "$(field penetrations)" != "0" ]; then
  echo "run: demo FAILED: the robot entered a true object" >&2
  exit 1
fi
