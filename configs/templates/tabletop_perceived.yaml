# The tabletop scene as perceived: the motion of tabletop.yaml (same ds and
# simulation keys) around the envelopes that `dsavoid fit` made of its
# sampled point cloud. scripts/run.sh copies this file next to the fitted
# obstacles (out/tabletop_obstacles.yaml), where obstacles_file resolves.
# Format: include/dsavoid/io/scene.h.
version: 1
description: "Tabletop, perceived: reaching around the fitted envelopes"
dimension: 3
ds: {type: linear, target: [0.45, 0.05, 0.08], gain: [1, 1, 1]}
obstacles_file: tabletop_obstacles.yaml
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[-0.5, 0.0, 0.08], [-0.5, 0.1, 0.12], [-0.5, -0.08, 0.06],
           [-0.45, 0.2, 0.1]]
  tolerance: 0.005
  escape: {enabled: true, alpha: 0.1}
