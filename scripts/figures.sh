#!/usr/bin/env bash
# Regenerates every figure of docs/paper.md into docs/figures/ from the
# paper's scenes in configs/scenes/ (one `dsavoid plot` per figure).
#
#   scripts/figures.sh            # installs what is missing, builds build/
#   DSAVOID_BIN=path/to/dsavoid scripts/figures.sh   # uses that binary
#   DSAVOID_FIGURES=/tmp/figs scripts/figures.sh     # writes elsewhere
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ -n "${DSAVOID_BIN:-}" ]; then
  bin="$DSAVOID_BIN"
else
  source "$root/scripts/setup.sh"
  dsavoid_build dsavoid
  bin="$root/build/bin/dsavoid"
fi
scenes="$root/configs/scenes"
out="${DSAVOID_FIGURES:-$root/docs/figures}"
mkdir -p "$out"

# plot NAME SCENE [dsavoid plot flags...]
plot() {
  local name="$1" scene="$2"
  shift 2
  "$bin" plot --scene "$scenes/$scene.yaml" --out "$out/$name.png" "$@"
  echo "figures: $name.png"
}

wide=(--size 1000,450)          # two panels side by side
joint=(--symbol theta --unit rad --nominal --size 800,900
       --axes "1,2;1,3;1,4;1,5;1,6;1,7")   # the paper's 6-panel layout

# Fig. 1: a sphere in 2-D and 3-D flows.
plot fig01a fig01a --range -8.5,8.5,-6,6
plot fig01b fig01b "${wide[@]}" --axes "1,3;1,2" --range -8.5,8.5,-6,6
# Fig. 3: four kinds of flows.
plot fig03a fig03a --range -6.5,4.5,-4,4
plot fig03b fig03b "${wide[@]}" --axes "1,3;1,2" --range -6.5,4.5,-4,4
plot fig03c fig03c --nominal --range -2.7,2.7,-2.2,2.2
plot fig03d fig03d "${wide[@]}" --axes "1,3;1,2" --range -6.5,4.5,-4,4 \
  --no-streamlines
# Fig. 4: Algorithm 1 at a saddle point (a) and a local minimum (b).
for s in fig04a fig04b; do
  plot "${s}_off" "$s" --range -6.5,3.5,-3,3 --size 800,520 --escape off \
    --equilibria
  plot "$s" "$s" --range -6.5,3.5,-3,3 --size 800,520 --equilibria
done
# Figs. 5-7: safety factor, reactivity, tail effect (uniform flow).
for s in fig05a fig05b fig05c fig06a fig06b fig06c fig07a fig07b; do
  plot "$s" "$s" --range -6.5,6.5,-4.5,4.5 --size 640,460
done
# Fig. 8: five obstacles with narrow passages; (d) connected.
for s in fig08a fig08b fig08c fig08d; do
  plot "$s" "$s" --range -8,8,-6,6 --size 640,480
done
# Table 2 (Fig. 12's DS), each with an obstacle.
plot table2a table2a --range -7,7,-6,6
plot table2b table2b --range -4.7,4.7,-1,6.5
plot table2c table2c --range -4.5,4.5,-4,4
plot table2d table2d --range -3,3,-7,7 --size 600,800
plot table2e table2e --axes 1,3 --slice 0,1,0 --range -5.5,4.5,-3,3 \
  --size 800,520 --no-streamlines
# Figs. 19 and 20: joint space (7-D), theta1 against each other joint.
plot fig19 fig19 "${joint[@]}"
plot fig20 fig20 "${joint[@]}" --no-target
plot fig20b fig20 --series gamma --nominal --size 800,400
