# Paper Fig. 7: tail effect removed (kappa = 0, Eq. 23): lambda_1 = 1 when
# moving away. Uniform flow from left to right; the obstacle of Fig. 5 (an
# ellipse with axes 1 and 1.5 at the origin, not given in the paper).
version: 1
description: "Fig. 7: tail effect false"
dimension: 2
ds: {type: expression, expressions: ["1", "0"]}
obstacles:
  - name: ellipse
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 1.5], powers: [1, 1]}
    tail_effect: false
simulation:
  dt: 0.01
  duration: 12
  integrator: rk4
  starts: [[-6, -2], [-6, -1], [-6, -0.5], [-6, 0.2], [-6, 0.5], [-6, 1],
           [-6, 2]]
