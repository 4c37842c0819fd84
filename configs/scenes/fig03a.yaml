# Paper Fig. 3a: 2-D autonomous flow xdot1 = log((xi1 + 3)^2 + 2),
# xdot2 = sin(xi1), obstacle at the origin. The paper does not give the
# obstacle's shape: we use an ellipse (axes 1 and 2) turned by 0.5 rad.
version: 1
description: "Fig. 3a: 2-D autonomous flow around an ellipse at the origin"
dimension: 2
ds: {type: expression, expressions: ["log((x1+3)^2+2)", "sin(x1)"]}
obstacles:
  - name: ellipse
    center: [0, 0]
    orientation: 0.5
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1]}
simulation:
  dt: 0.01
  duration: 8
  integrator: rk4
  starts: [[-6, -3], [-6, -2], [-6, -1], [-6, 0], [-6, 1], [-6, 2], [-6, 3]]
