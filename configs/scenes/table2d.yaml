# Paper Table 2 (d): xdot = y - x (x^2 + y sin(x) - 1),
# ydot = -x - y (x^2 + y sin(x) - 1): a stable limit cycle that reaches
# y = +-6 near x = 0 (and runs away from starts outside it, e.g. (2, -2)).
# The obstacle is ours: a disc of radius 0.3 on the cycle at (1, 0).
version: 1
description: "Table 2d: limit cycle with x^2 + y sin x - 1, with one obstacle"
dimension: 2
ds: {type: expression,
     expressions: ["x2 - x1*(x1^2 + x2*sin(x1) - 1)",
                   "-x1 - x2*(x1^2 + x2*sin(x1) - 1)"]}
obstacles:
  - name: disc
    center: [1, 0]
    shape: {type: sphere, radius: 0.3}
simulation:
  dt: 0.01
  duration: 25
  integrator: rk4
  starts: [[0.1, 0.1], [-0.5, 0.5], [1.5, 1.5]]
