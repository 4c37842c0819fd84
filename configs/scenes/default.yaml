# The default scene of scripts/run.sh: a linear DS converging to (6, 0),
# deflected around three obstacles. Format: include/dsavoid/io/scene.h.
version: 1
description: "Default 2-D scene: linear DS to (6, 0), three obstacles"
dimension: 2
ds: {type: linear, target: [6, 0], gain: [1, 1]}   # f = -diag(gain)(x - target)
obstacles:
  # The asymmetric obstacle of the paper's Fig. 4, turned by 30 degrees and
  # inflated by 20 %.
  - name: blob
    center: [0, 0]
    orientation: 0.5235987755982988   # radians (pi / 6)
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
            axes_negative: [3, 2], powers_negative: [2, 1]}
    safety_factor: 1.2
    reactivity: 1.0
    tail_effect: true
  - name: disc
    center: [3.5, 2.5]
    shape: {type: sphere, radius: 1}
    reactivity: 2.0
  - name: ellipse
    center: [3, -3]
    orientation: -0.4
    shape: {type: superellipsoid, axes: [1.5, 0.75], powers: [1, 1]}
    safety_factor: [1.1, 1.3]
    tail_effect: false
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[-7, 0], [-7, 1.5], [-7, -1.5], [-6, 3.5], [-6, -4]]
  tolerance: 0.01
  escape: {enabled: true, alpha: 0.5}
