# Paper Fig. 1a: a sphere of radius 2 at the origin deflects the 2-D flow
# xdot1 = 1, xdot2 = sin(xi1). No attractor: the flow leaves to the right.
version: 1
description: "Fig. 1a: sphere r = 2 at the origin, xdot = (1, sin(x1))"
dimension: 2
ds: {type: expression, expressions: ["1", "sin(x1)"]}
obstacles:
  - name: sphere
    center: [0, 0]
    shape: {type: sphere, radius: 2}
simulation:
  dt: 0.01
  duration: 16
  integrator: rk4
  starts: [[-8, -3], [-8, -1.5], [-8, 0], [-8, 1.5], [-8, 3]]
