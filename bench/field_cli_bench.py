#!/usr/bin/env python3
"""End-to-end time of `dsavoid field` (file in, file out): K = 10 ellipsoids
in 3-D, N points with 17-digit coordinates, best of --repeat runs.

    bench/field_cli_bench.py [--n 200000] [--repeat 3] [--format csv|npy]
                             [--fresh] BIN [BIN ...]

Writes the scene and the points to --dir (default /tmp/dsavoid_field_bench)
and prints one line per binary: wall seconds and microseconds per point
(best run), CPU seconds of the process (user + system, all threads, median
run), and how many times faster per point than the lab's Python library
(about 1.8 ms per evaluation of such a scene, issue 12). The binaries run
in turn within each repetition, so they share the machine's state. Standard
library only. bench/field_scene.py makes the same scene (seed 7).

By default each run writes over the previous run's output, as a user who
runs the command again; with --fresh the output is deleted before each run
(not timed), so the runs write a new file and do not pay for the deletion
of the old one (the rename over it frees its blocks: on a disk mounted with
`discard` and no journal, as this machine's, the kernel trims them there and
then, 12-30 ms for 37 MB)."""
import argparse
import os
import random
import resource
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
    parser.add_argument("--fresh", action="store_true",
                        help="delete the output before each run (not timed)")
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
    if args.format == "npy":
        npy_points = os.path.join(args.dir, "points.npy")
        write_npy(npy_points, read_csv(points))
        points = npy_points
    out = os.path.join(args.dir, "out." + args.format)
    walls = {binary: [] for binary in args.binaries}
    cpus = {binary: [] for binary in args.binaries}
    for _ in range(args.repeat):
        for binary in args.binaries:
            command = [binary, "field", "--scene", scene, "--points", points,
                       "--out", out, "--format", args.format]
            if args.fresh and os.path.exists(out):
                os.remove(out)
                os.sync()
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run(command, check=True)
            walls[binary].append(time.perf_counter() - start)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus[binary].append(after.ru_utime - before.ru_utime +
                                after.ru_stime - before.ru_stime)
    python_library_seconds = 1.8e-3  # per evaluation, issue 12
    for binary in args.binaries:
        best = min(walls[binary])
        cpu = sorted(cpus[binary])[len(cpus[binary]) // 2]
        print("%s (%s%s): wall %.3f s, %.2f us per point; CPU %.3f s, %.2f us "
              "per point; %.0fx the Python library per point (N = %d, best "
              "wall / median CPU of %d)" %
              (binary, args.format, ", fresh output" if args.fresh else "",
               best, best / args.n * 1e6, cpu,
               cpu / args.n * 1e6, python_library_seconds * args.n / best,
               args.n, args.repeat))


if __name__ == "__main__":
    main()
