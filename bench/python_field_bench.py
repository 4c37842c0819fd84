#!/usr/bin/env python3
"""Scene.field against a pure NumPy implementation of the same formulas
(paper Table 1, Eqs. 21-27, for ellipsoids), same process, same points:
K = 10 ellipsoids in 3-D (bench/field_scene.py), N = 100,000 points.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_field_bench.py
"""
import argparse
import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import field_scene  # noqa: E402

import dsavoid  # noqa: E402


def rotation(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def numpy_field(points, ellipsoids, target):
    """Modulated velocity (N, 3) at free points: f = -(x - target);
    Gamma_k = sum_i (x~_i / (eta a_i))^2, x~ = R^T (x - c); n_k = grad
    Gamma_k in W; omega_k of Eq. (25); lambda_1 = 1 - omega / Gamma^(1/rho),
    lambda_t = 1 + omega / Gamma^(1/rho) (Eq. 22);
    M_k = lambda_t I + (lambda_1 - lambda_t) n n^T / n^T n, applied in order
    (Eq. 27)."""
    f = -(points - target)
    gammas, normals = [], []
    for center, q, axes, eta, _ in ellipsoids:
        R = rotation(q)
        local = (points - center) @ R
        scaled = local / (eta * np.asarray(axes))
        gammas.append(np.sum(scaled * scaled, axis=1))
        normals.append((2.0 * scaled / (eta * np.asarray(axes))) @ R.T)
    gap = np.stack(gammas) - 1.0  # (K, N)
    v = f
    for k, (_, _, _, _, rho) in enumerate(ellipsoids):
        others = np.delete(gap, k, axis=0)
        omega = np.prod(others / (gap[k] + others), axis=0)
        s = omega / gammas[k] ** (1.0 / rho)
        lambda_1, lambda_t = 1.0 - s, 1.0 + s
        n = normals[k]
        nv = np.sum(n * v, axis=1) / np.sum(n * n, axis=1)
        v = lambda_t[:, None] * v + ((lambda_1 - lambda_t) * nv)[:, None] * n
    return v, np.min(np.stack(gammas), axis=0)


def best_time(function, repeat):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", type=int, default=100000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "ellipsoids10.yaml")
        with open(path, "w") as f:
            f.write(field_scene.scene_yaml())
        scene = dsavoid.load_scene(path)
    ellipsoids = field_scene.ellipsoids()
    target = np.array([8.0, 0.0, 0.0])
    points = np.random.default_rng(11).uniform(-6, 6, size=(args.n, 3))

    v_numpy, gamma = numpy_field(points, ellipsoids, target)
    v_dsavoid = scene.field(points)
    free = gamma > 1.0 + 1e-6
    difference = np.max(np.abs(v_numpy[free] - v_dsavoid[free]) /
                        (1.0 + np.abs(v_dsavoid[free])))
    t_numpy = best_time(lambda: numpy_field(points, ellipsoids, target),
                        args.repeat)
    results = [("NumPy (Table 1, vectorised)", t_numpy)]
    for threads in (1, 0):
        t = best_time(lambda: scene.field(points, threads=threads),
                      args.repeat)
        results.append(("Scene.field, threads=%s" % (threads or "all"), t))
    print("N = %d points, K = 10 ellipsoids, 3-D; best of %d" % (
        args.n, args.repeat))
    print("max relative difference at the %d free points: %.1e" % (
        free.sum(), difference))
    for name, t in results:
        print("%-30s %8.1f ms  %6.3f us/point  %5.1fx NumPy" % (
            name, t * 1e3, t / args.n * 1e6, t_numpy / t))


if __name__ == "__main__":
    main()
