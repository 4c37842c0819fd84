#!/usr/bin/env python3
"""End-to-end time of `dsavoid field` (file in, file out): K = 10 ellipsoids
in 3-D, N points with 17-digit coordinates, best of --repeat runs.

    bench/field_cli_bench.py [--n 200000] [--repeat 3] BIN [BIN ...]

Writes the scene and the points to --dir (default /tmp/dsavoid_field_bench)
and prints one line per binary: seconds, microseconds per point. Standard
library only. bench/field_scene.py makes the same scene (seed 7)."""
import argparse
import os
import random
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import field_scene  # noqa: E402


def read_csv(path):
    with open(path) as f:
        next(f)
        return [[float(v) for v in line.split(",")] for line in f]


def write_npy(path, rows):
    """(N, 3) float64 C-order .npy, version 1.0."""
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, %d), }" % (
        len(rows), len(rows[0]))
    header += " " * ((-(10 + len(header) + 1)) % 64) + "\n"
    with open(path, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)))
        f.write(header.encode())
        f.write(struct.pack("<%dd" % (len(rows) * len(rows[0])),
                            *[v for row in rows for v in row]))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("binaries", nargs="+")
    parser.add_argument("--n", type=int, default=200000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--dir", default="/tmp/dsavoid_field_bench")
    parser.add_argument("--format", default="csv", choices=["csv", "npy"])
    args = parser.parse_args()
    os.makedirs(args.dir, exist_ok=True)
    scene = os.path.join(args.dir, "ellipsoids10.yaml")
    with open(scene, "w") as f:
        f.write(field_scene.scene_yaml())
    rng = random.Random(11)
    points = os.path.join(args.dir, "points.csv")
    with open(points, "w") as f:
        f.write("x1,x2,x3\n")
        for _ in range(args.n):
            f.write("%.17g,%.17g,%.17g\n" % tuple(
                rng.uniform(-6.0, 6.0) for _ in range(3)))
    for binary in args.binaries:
        out = os.path.join(args.dir, "out." + args.format)
        command = [binary, "field", "--scene", scene, "--points", points,
                   "--out", out]
        if args.format == "npy":
            npy_points = os.path.join(args.dir, "points.npy")
            write_npy(npy_points, read_csv(points))
            command = [binary, "field", "--scene", scene, "--points",
                       npy_points, "--out", out, "--format", "npy"]
        best = float("inf")
        for _ in range(args.repeat):
            start = time.perf_counter()
            subprocess.run(command, check=True)
            best = min(best, time.perf_counter() - start)
        print("%s: %.3f s, %.2f us per point (N = %d, best of %d)" %
              (binary, best, best / args.n * 1e6, args.n, args.repeat))


if __name__ == "__main__":
    main()
