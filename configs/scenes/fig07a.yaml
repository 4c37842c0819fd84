# Paper Fig. 7: tail effect kept (kappa = 1): trajectories follow the obstacle's
# shape after passing it. Uniform flow from left to right; the obstacle of Fig.
# 5 (an ellipse with axes 1 and 1.5 at the origin, not given in the paper).
version: 1
description: "Fig. 7: tail effect true"
dimension: 2
ds: {type: expression, expressions: ["1", "0"]}
obstacles:
  - name: ellipse
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 1.5], powers: [1, 1]}
    tail_effect: true
simulation:
  dt: 0.01
  duration: 12
  integrator: rk4
  starts: [[-6, -2], [-6, -1], [-6, -0.5], [-6, 0.2], [-6, 0.5], [-6, 1],
           [-6, 2]]
