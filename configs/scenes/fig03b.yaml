# Paper Fig. 3b: 3-D autonomous flow xdot1 = log((xi1 + 3)^2 + 2),
# xdot2 = 0, xdot3 = sin(xi1), obstacle at the origin (shape not given in
# the paper: an ellipsoid with axes 1.5, 1.5, 2).
version: 1
description: "Fig. 3b: 3-D autonomous flow around an ellipsoid at the origin"
dimension: 3
ds: {type: expression, expressions: ["log((x1+3)^2+2)", "0", "sin(x1)"]}
obstacles:
  - name: ellipsoid
    center: [0, 0, 0]
    shape: {type: superellipsoid, axes: [1.5, 1.5, 2], powers: [1, 1, 1]}
simulation:
  dt: 0.01
  duration: 8
  integrator: rk4
  starts: [[-6, 0, -3], [-6, 0, -2], [-6, 0, -1], [-6, 0, 0], [-6, 0, 1],
           [-6, 0, 2], [-6, 0, 3], [-6, 0.7, 0], [-6, -0.7, 0]]
