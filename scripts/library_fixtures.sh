#!/usr/bin/env bash
# The procedural meshes of data/meshes/ and the library entries fitted from
# them (configs/library/can.yaml, carton.yaml). Deterministic: rerun after
# changing the fit and commit the result.
#   DSAVOID_BIN=build/bin/dsavoid bash scripts/library_fixtures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${DSAVOID_BIN:-build/bin/dsavoid}
mkdir -p data/meshes

# A closed cylinder (radius r, height h, centred at the origin, axis z) with
# n segments, triangles counter-clockwise seen from outside (OFF).
cylinder() {
  awk -v r="$1" -v h="$2" -v n="$3" 'BEGIN {
    pi = atan2(0, -1)
    printf "OFF\n%d %d 0\n", 2 * n + 2, 4 * n
    for (k = 0; k < n; ++k) printf "%.6f %.6f %.6f\n", r * cos(2 * pi * k / n), r * sin(2 * pi * k / n), -h / 2
    for (k = 0; k < n; ++k) printf "%.6f %.6f %.6f\n", r * cos(2 * pi * k / n), r * sin(2 * pi * k / n), h / 2
    printf "0 0 %.6f\n0 0 %.6f\n", -h / 2, h / 2
    for (k = 0; k < n; ++k) {
      j = (k + 1) % n
      printf "3 %d %d %d\n3 %d %d %d\n", k, j, n + j, k, n + j, n + k
      printf "3 %d %d %d\n3 %d %d %d\n", 2 * n, j, k, 2 * n + 1, n + k, n + j
    }
  }'
}

# An axis-aligned box of half sizes (a, b, c) centred at the origin (OFF).
box() {
  awk -v a="$1" -v b="$2" -v c="$3" 'BEGIN {
    printf "OFF\n8 12 0\n"
    for (k = 0; k < 8; ++k) printf "%.6f %.6f %.6f\n", (k % 2 ? a : -a), (int(k / 2) % 2 ? b : -b), (k >= 4 ? c : -c)
    print "3 0 2 1\n3 1 2 3\n3 4 5 6\n3 5 7 6"   # z = -c, z = +c
    print "3 0 1 4\n3 1 5 4\n3 2 6 3\n3 3 6 7"   # y = -b, y = +b
    print "3 0 4 2\n3 2 4 6\n3 1 3 5\n3 3 7 5"   # x = -a, x = +a
  }'
}

# A soup can (YCB-like: radius 3.4 cm, height 10.2 cm) and a milk carton
# (7 x 7 x 19.5 cm).
cylinder 0.034 0.102 48 > data/meshes/can.off
box 0.035 0.035 0.0975 > data/meshes/carton.off

"$bin" library add --name can --mesh data/meshes/can.off --force \
  --source "procedural mesh data/meshes/can.off (scripts/library_fixtures.sh: cylinder r 0.034 m, h 0.102 m), dsavoid library add --mesh, 2000 samples" >/dev/null
"$bin" library add --name carton --mesh data/meshes/carton.off --force \
  --source "procedural mesh data/meshes/carton.off (scripts/library_fixtures.sh: box 0.07 x 0.07 x 0.195 m), dsavoid library add --mesh, 2000 samples" >/dev/null
echo "wrote data/meshes/{can,carton}.off and configs/library/{can,carton}{.yaml,_points.csv}"
