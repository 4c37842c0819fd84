#!/usr/bin/env python3
"""dsavoid from Python: load a shipped scene, evaluate the modulated field
on a grid, plot it with matplotlib when it is installed.

    PYTHONPATH=build/python /usr/bin/python3 examples/quickstart.py [out.png]
"""
import os
import sys

import numpy as np

import dsavoid

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
scene = dsavoid.load_scene(os.path.join(ROOT, "configs", "scenes",
                                        "fig04a.yaml"))
print("scene: %d-D, %d obstacles, ds %s" % (
    scene.dimension, len(scene.obstacles), scene.ds_type))

# A 200 x 200 grid of points, one per row: (N, 2).
xs, ys = np.meshgrid(np.linspace(-6, 4, 200), np.linspace(-3, 3, 200))
points = np.column_stack([xs.ravel(), ys.ravel()])
velocity, nominal, gamma = scene.field(points, nominal=True, gamma=True)
print("field at %d points; Gamma_min from %.3g to %.3g" % (
    len(points), gamma.min(), gamma.max()))

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
    sys.exit(0)

u = velocity[:, 0].reshape(xs.shape)
v = velocity[:, 1].reshape(xs.shape)
inside = (gamma < 1).reshape(xs.shape)
u[inside] = np.nan
v[inside] = np.nan
fig, ax = plt.subplots(figsize=(8, 6))
ax.streamplot(xs, ys, u, v, density=1.5, color="tab:blue", linewidth=0.7)
ax.contourf(xs, ys, gamma.reshape(xs.shape), levels=[0, 1], colors="0.6")
ax.set_aspect("equal")
ax.set_title("modulated field (Table 1)")
out = sys.argv[1] if len(sys.argv) > 1 else "quickstart.png"
fig.savefig(out, dpi=100)
print("wrote", out)
