"""The benchmark scene of bench/field_cli_bench.py and
bench/python_field_bench.py: K = 10 ellipsoids in 3-D (random axes,
orientations, eta, rho; seed 7), linear DS to (8, 0, 0)."""
import math
import random


def ellipsoids(seed=7, count=10):
    """[(center, quaternion wxyz, axes, eta, rho)] of the scene."""
    rng = random.Random(seed)
    result = []
    for _ in range(count):
        center = [rng.uniform(-5.0, 5.0) for _ in range(3)]
        q = [rng.gauss(0.0, 1.0) for _ in range(4)]
        norm = math.sqrt(sum(v * v for v in q))
        q = [v / norm for v in q]
        axes = [rng.uniform(0.3, 1.2) for _ in range(3)]
        eta = rng.uniform(1.0, 1.3)
        rho = rng.uniform(0.8, 2.0)
        result.append((center, q, axes, eta, rho))
    return result


def scene_yaml(seed=7):
    lines = ["dimension: 3",
             "ds: {type: linear, target: [8, 0, 0], gain: 1}",
             "obstacles:"]
    for k, (c, q, a, eta, rho) in enumerate(ellipsoids(seed)):
        def fmt(values):
            return "[" + ", ".join("%.17g" % v for v in values) + "]"
        lines.append(
            "  - {name: e%d, center: %s, orientation: %s, shape: {type: "
            "superellipsoid, axes: %s, powers: [1, 1, 1]}, safety_factor: "
            "%.17g, reactivity: %.17g}" % (k, fmt(c), fmt(q), fmt(a), eta, rho))
    return "\n".join(lines) + "\n"
