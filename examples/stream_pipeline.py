#!/usr/bin/env python3
"""The loop's pieces from Python: render depth frames of a stream scene,
feed them to an ObjectPipeline (segmentation, tracking, refit cache, world
model), ask the world model for the modulated velocity of a robot point,
then run the whole closed loop as `dsavoid stream` does.

    PYTHONPATH=build/python /usr/bin/python3 examples/stream_pipeline.py
"""
import os

import numpy as np

import dsavoid

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
scene = dsavoid.load_stream_scene(
    os.path.join(ROOT, "configs", "streams", "fig14_table_box.yaml"))
camera = scene.camera
print("scene: %s, %d x %d camera at %g Hz, objects %s" % (
    os.path.basename(scene.path), camera["width"], camera["height"],
    camera["rate"], ", ".join(scene.objects)))

pipeline = dsavoid.ObjectPipeline(camera_pose=camera["pose"])
for k in range(5):
    t = k / camera["rate"]
    depth = dsavoid.render_depth(scene, t)   # (H, W) float32, metres
    frame = pipeline.process(depth, t, intrinsics=scene.intrinsics)
    print("frame %d: %s" % (k, ", ".join(
        "track %d %s (%s)" % (o["track_id"], o["source"], o["refit_reason"])
        for o in frame["objects"])))
world = frame["world"]
for i, track in enumerate(world["ids"]):
    print("track %d at %s, eta %s" % (
        track, np.round(world["position"][i], 3),
        np.round(world["safety_factor"][i], 2)))

# A robot point above the box, heading down towards it.
x = np.array([[0.0, -0.65, 0.45]])
f = np.array([[0.0, 0.0, -0.3]])
step = pipeline.velocity(x, f, time=0.2)
print("nominal %s -> modulated %s, Gamma_min %.2f" % (
    f[0], np.round(step["velocity"][0], 3), step["gamma_min"][0]))

run = dsavoid.stream(scene, frames=15)
print("stream: %d frames, %d control steps, min clearance %.3f m, "
      "penetrations %d" % (run["frames"], run["control_steps"],
                           run["min_clearance_m"], run["penetrations"]))
