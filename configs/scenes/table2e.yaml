# Paper Table 2 (e): the 3-D non-autonomous DS xdot = |x|/2 + 1, ydot = 0,
# zdot = |y| cos(t). The obstacle is ours: a sphere of radius 1 at
# (0, 1, 0), in the plane y = 1 of the runs.
version: 1
description: "Table 2e: 3-D non-autonomous DS, with one obstacle"
dimension: 3
ds: {type: expression, expressions: ["abs(x1)/2 + 1", "0", "abs(x2)*cos(t)"]}
obstacles:
  - name: sphere
    center: [0, 1, 0]
    shape: {type: sphere, radius: 1}
simulation:
  dt: 0.01
  duration: 5
  integrator: rk4
  starts: [[-5, 1, -1], [-5, 1, -0.5], [-5, 1, 0], [-5, 1, 0.5], [-5, 1, -1.5],
           [-5, 1.3, -0.5]]
