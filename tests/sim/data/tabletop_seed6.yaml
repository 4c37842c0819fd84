# Regression fixture (our own generated data): configs/templates/tabletop_perceived.yaml
# around the envelopes that `dsavoid fit` made of the cloud of
# `dsavoid sample --seed 6` (scripts/run.sh flags), saved in
# tabletop_seed6_obstacles.yaml. The cylinder's superquadric has eps1 ~ 0.1
# (Gamma ~ r^20). Used by tests/sim/simulator_test.cc.
version: 1
description: "Tabletop, perceived from the seed-6 cloud"
dimension: 3
ds: {type: linear, target: [0.45, 0.05, 0.08], gain: [1, 1, 1]}
obstacles_file: tabletop_seed6_obstacles.yaml
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[-0.5, 0.0, 0.08], [-0.5, 0.1, 0.12], [-0.5, -0.08, 0.06],
           [-0.45, 0.2, 0.1]]
  tolerance: 0.005
  escape: {enabled: true, alpha: 0.1}
