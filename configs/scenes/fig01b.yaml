# Paper Fig. 1b: the same sphere (r = 2, at the origin) in the 3-D flow
# xdot1 = 1, xdot2 = -sin(xi2 / 4) sin(xi1), xdot3 = sin(xi1).
version: 1
description: "Fig. 1b: sphere r = 2 at the origin, 3-D flow"
dimension: 3
ds: {type: expression, expressions: ["1", "-sin(x2/4)*sin(x1)", "sin(x1)"]}
obstacles:
  - name: sphere
    center: [0, 0, 0]
    shape: {type: sphere, radius: 2}
simulation:
  dt: 0.01
  duration: 16
  integrator: rk4
  starts: [[-8, 0, -3], [-8, 0, -1.5], [-8, 0, 0], [-8, 0, 1.5], [-8, 0, 3],
           [-8, 0.8, 0], [-8, -0.8, 0]]
