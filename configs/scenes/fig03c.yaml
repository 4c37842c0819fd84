# Paper Fig. 3c: the stable limit cycle xdot1 = xi2 - xi1 (xi1^2 + xi2^2 - 1),
# xdot2 = -xi1 - xi2 (xi1^2 + xi2^2 - 1) (radius 1, clockwise: speed -1),
# with an obstacle at the origin that cuts the cycle (shape not given in the
# paper: an ellipse with axes 0.35 and 1.4).
version: 1
description: "Fig. 3c: stable limit cycle around an obstacle at the origin"
dimension: 2
ds: {type: limit_cycle, target: [0, 0], radius: 1, speed: -1}
obstacles:
  - name: ellipse
    center: [0, 0]
    shape: {type: superellipsoid, axes: [0.35, 1.4], powers: [1, 1]}
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[2, 2], [-2, -1.5], [0.6, 0], [-0.6, 0.3], [-2, 1.8]]
