# Paper Table 2 (a): xdot = -x, ydot = -x cos(x) - y, globally asymptotically
# stable at the origin and strongly nonlinear through the cosine. The paper
# shows this DS without obstacles (Fig. 12); the obstacle is ours: a disc of
# radius 1 at (2.5, -1.5) in the way of the runs from the right.
version: 1
description: "Table 2a: xdot = -x, ydot = -x cos x - y, with one obstacle"
dimension: 2
ds: {type: expression, expressions: ["-x1", "-x1*cos(x1) - x2"], target: [0, 0]}
obstacles:
  - name: disc
    center: [2.5, -1.5]
    shape: {type: sphere, radius: 1}
simulation:
  dt: 0.01
  duration: 15
  integrator: rk4
  starts: [[6, 0], [6, -3], [6, 3], [-6, 3], [-6, -3], [4, -5], [0, 5], [0, -5]]
