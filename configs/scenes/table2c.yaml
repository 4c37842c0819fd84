# Paper Table 2 (c): xdot = y, ydot = -x + 0.9 y (1 - x^2), a stable limit
# cycle (a Van der Pol oscillator) around an unstable focus at the origin.
# The obstacle is ours: a disc of radius 0.5 on the cycle at (2, 0).
version: 1
description: "Table 2c: Van der Pol oscillator, with one obstacle on the cycle"
dimension: 2
ds: {type: expression, expressions: ["x2", "-x1 + 0.9*x2*(1 - x1^2)"]}
obstacles:
  - name: disc
    center: [2, 0]
    shape: {type: sphere, radius: 0.5}
simulation:
  dt: 0.01
  duration: 25
  integrator: rk4
  starts: [[0.1, 0.1], [-3.5, 3.5], [3.5, -3.5]]
