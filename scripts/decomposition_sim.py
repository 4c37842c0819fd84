#!/usr/bin/env python3
"""Reaching around an L-shaped block, with one envelope and with its convex
decomposition (docs/perception.md, "Convex decomposition").

Writes an L (two 0.3 x 0.1 x 0.1 m arms) sampled on its outer surface
(2533 points, fixed seed) as PLY, fits it with `dsavoid fit --single --view
full --max-parts N` for N = 1 and 4, simulates the same starts around each
with `dsavoid simulate`, and prints per start: status, time to the target,
gamma_min, Algorithm 1 escapes, boundary clips, and the states inside the
true L (penetration).

    python3 scripts/decomposition_sim.py [--bin build/bin/dsavoid] [--out DIR]
"""
import argparse
import csv
import json
import os
import random
import subprocess
import tempfile

BOXES = [((0, 0, 0), (0.3, 0.1, 0.1)), ((0, 0.1, 0), (0.1, 0.3, 0.1))]
STARTS = [[0.35, 0.35, 0.05], [0.36, 0.34, 0.05], [0.3, 0.4, 0.05],
          [0.45, 0.2, 0.05], [0.25, 0.25, 0.2], [0.2, 0.2, 0.05]]


def sample_l(path):
    rng = random.Random(1)
    points = []
    for k, (lo, hi) in enumerate(BOXES):
        s = [hi[i] - lo[i] for i in range(3)]
        area = 2 * (s[0] * s[1] + s[1] * s[2] + s[2] * s[0])
        faces = [s[1] * s[2], s[2] * s[0], s[0] * s[1]]
        for _ in range(int(3000 * area / 0.26)):
            axis = rng.choices([0, 1, 2], weights=faces)[0]
            p = [lo[i] + rng.random() * s[i] for i in range(3)]
            p[axis] = lo[axis] + (s[axis] if rng.random() < 0.5 else 0)
            # Faces shared with the other box are inside the L.
            if not any(j != k and all(o[0][i] - 1e-9 <= p[i] <= o[1][i] + 1e-9
                                      for i in range(3))
                       for j, o in enumerate(BOXES)):
                points.append(p)
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\nelement vertex %d\n" % len(points))
        f.write("property float x\nproperty float y\nproperty float z\n")
        f.write("end_header\n")
        for p in points:
            f.write("%g %g %g\n" % tuple(p))
    return len(points)


def inside_l(x):
    return any(all(lo[i] < x[i] < hi[i] for i in range(3)) for lo, hi in BOXES)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--bin", default="build/bin/dsavoid")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="decomposition-")
    os.makedirs(out, exist_ok=True)
    cloud = os.path.join(out, "l.ply")
    print("L cloud: %d points (%s)" % (sample_l(cloud), cloud))
    for n in (1, 4):
        obstacles = os.path.join(out, "l%d.yaml" % n)
        subprocess.run([args.bin, "fit", "--cloud", cloud, "--single",
                        "--view", "full", "--max-parts", str(n), "--out",
                        obstacles], check=True)
        scene = os.path.join(out, "scene%d.yaml" % n)
        with open(scene, "w") as f:
            f.write("version: 1\ndimension: 3\n"
                    "ds: {type: linear, target: [-0.15, -0.15, 0.05], "
                    "gain: [1, 1, 1]}\n"
                    "obstacles_file: l%d.yaml\n"
                    "simulation:\n  dt: 0.01\n  duration: 30\n"
                    "  integrator: rk4\n  starts: %s\n  tolerance: 0.005\n"
                    "  escape: {enabled: true, alpha: 0.1}\n"
                    % (n, json.dumps(STARTS)))
        traj = os.path.join(out, "traj%d.csv" % n)
        summary = os.path.join(out, "summary%d.json" % n)
        subprocess.run([args.bin, "simulate", "--scene", scene, "--out", traj,
                        "--summary", summary], check=True)
        inside = {}
        with open(traj) as f:
            rows = csv.reader(f)
            next(rows)
            for r in rows:
                k = int(r[0])
                inside[k] = inside.get(k, 0) + inside_l(
                    [float(v) for v in r[2:5]])
        with open(summary) as f:
            trajectories = json.load(f)["trajectories"]
        with open(obstacles) as f:
            count = f.read().count("- name:")
        print("\nmax_parts %d: %d obstacle(s)" % (n, count))
        print("start               status   time_s gamma_min escapes clips "
              "inside_L")
        for k, t in enumerate(trajectories):
            print("%-19s %-8s %6.2f %9.4f %7d %5d %8d" % (
                t["start"], t["status"], t["time"], t["gamma_min"],
                t["escapes"], t["clips"], inside.get(k, 0)))


if __name__ == "__main__":
    main()
