#!/usr/bin/env python3
"""Recognition accuracy of `dsavoid fit --library` on sampled scenes.

A library object (the paper's mug, or the shipped can) stands on a table at
5 yaws x 3 noise seeds next to an unknown 8 x 8 x 20 cm box; each scene is
sampled with `dsavoid sample` (1 mm depth noise) and fitted with
`fit --library configs/library`. Prints per scene what was recognised, the
position error and the axis agreement, and the totals (docs/library.md,
"Measurements").

  python3 scripts/library_sweep.py mug|can [DSAVOID_BIN]
"""
import json
import math
import os
import subprocess
import sys
import tempfile

OBJECTS = {
    # name: (shape YAML, centre, the symmetry axis of O compared)
    "mug": ("{type: superellipsoid, axes: [0.05, 0.05, 0.05], powers: [2, 4, 2], "
            "axes_negative: [0.05, 0.08, 0.05], powers_negative: [2, 1, 2]}",
            [0.1, 0.05, 0.08], 1),
    "can": ("{type: superquadric, axes: [0.034, 0.034, 0.051], eps: [0.1, 1]}",
            [0.1, 0.05, 0.051], 2),
}


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def column(q, j):
    w, x, y, z = q
    R = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
         [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
         [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return [R[i][j] for i in range(3)]


def main():
    name = sys.argv[1]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    binary = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
        root, "build", "bin", "dsavoid")
    shape, center, axis = OBJECTS[name]
    correct = wrong = refused = box_refused = scenes = 0
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for yaw in [0.0, 0.3, 0.6, 0.9, 1.2]:
            for seed in [1, 2, 3]:
                q = [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
                if name == "mug":  # O's y (the asymmetric axis) up
                    q = qmul(q, [math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0])
                scene = os.path.join(tmp, "scene.yaml")
                with open(scene, "w") as out:
                    out.write(
                        "dimension: 3\nds: {type: linear, target: [0.4, 0, 0.1], gain: 1}\n"
                        "obstacles:\n"
                        f"  - {{name: {name}, center: {center}, orientation: {q}, shape: {shape}}}\n"
                        "  - {name: box, center: [-0.15, -0.05, 0.1], shape: "
                        "{type: superellipsoid, axes: [0.04, 0.04, 0.1], powers: [4, 4, 4]}}\n")
                run = lambda *args: subprocess.run([binary, *args], check=True,
                                                   stdout=subprocess.DEVNULL,
                                                   stderr=subprocess.DEVNULL)
                cloud = os.path.join(tmp, "scene.pcd")
                report = os.path.join(tmp, "report.json")
                run("sample", "--scene", scene, "--out", cloud, "--viewpoint", "0,-0.8,0.6",
                    "--points", "3000", "--table", "-0.4,-0.3,0.4,0.3", "--table-points",
                    "15000", "--noise", "0.001", "--seed", str(seed), "--summary",
                    os.path.join(tmp, "sample.json"))
                run("fit", "--cloud", cloud, "--library", os.path.join(root, "configs", "library"),
                    "--report", report, "--out", os.path.join(tmp, "obstacles.yaml"))
                scenes += 1
                objects = json.load(open(report))["objects"]
                line = []
                for o in objects:
                    times.append(o["recognition"]["time_ms"])
                    near = math.dist(o["center"][:2], center[:2]) < 0.05
                    if not near:  # the box
                        box_refused += o["recognised"] is None
                        line.append(f"box: {o['recognised']} ({o['recognition']['fitness']:.3f})")
                        continue
                    if o["recognised"] != name:
                        refused += 1
                        line.append(f"{name}: {o['recognised']} {o['recognition']['status']}")
                        continue
                    error = math.dist(o["pose"]["position"], center)
                    agree = abs(sum(a * b for a, b in zip(column(o["pose"]["orientation"], axis),
                                                          column(q, axis))))
                    ok = error < 0.01 and agree > math.cos(math.radians(10))
                    correct += ok
                    wrong += not ok
                    line.append(f"{name}: error {error * 1000:.1f} mm, axis cos {agree:.3f}, "
                                f"fitness {o['recognition']['fitness']:.3f} {'ok' if ok else 'WRONG'}")
                print(f"yaw {yaw} seed {seed}: " + "; ".join(line))
    times.sort()
    print(f"{name}: {correct} of {scenes} at the right pose, {wrong} at a wrong pose, "
          f"{refused} refused; box refused in {box_refused} of {scenes}; recognition "
          f"per cluster median {times[len(times) // 2]:.0f} ms, max {times[-1]:.0f} ms")


if __name__ == "__main__":
    main()
