# Paper Table 2 (b): xdot = cos(x), ydot = sin(y): infinitely many
# attractors (x = pi/2 + 2 k pi, y = pi + 2 k pi), saddles and unstable
# points. The obstacle is ours: an ellipse between the unstable point
# (-pi/2, 0) and the attractor (pi/2, pi). `target` is that attractor (for
# the reached test only: the formulas do not use it).
version: 1
description: "Table 2b: xdot = cos x, ydot = sin y, with one obstacle"
dimension: 2
ds: {type: expression, expressions: ["cos(x1)", "sin(x2)"],
     target: [1.5707963267948966, 3.141592653589793]}
obstacles:
  - name: ellipse
    center: [0.3, 1.7]
    orientation: 0.7
    shape: {type: superellipsoid, axes: [0.9, 0.45], powers: [1, 1]}
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[-1.2, 0.3], [-1.4, 0.8], [-1.0, 1.4], [-0.6, 0.2], [-1.5, 2.2],
           [3.0, 0.5], [0.2, 0.4]]
