# Paper Fig. 5 (eta1 = eta2 = 1.3): the safety factor inflates the obstacle
# along each of its axes (Eq. 21); the dashed line is the inflated boundary
# Gamma(x~ ./ eta) = 1. Uniform flow from left to right. The paper does not give
# the obstacle: an ellipse with axes 1 and 1.5 at the origin.
version: 1
description: "Fig. 5: safety factor eta1 = eta2 = 1.3"
dimension: 2
ds: {type: expression, expressions: ["1", "0"]}
obstacles:
  - name: ellipse
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 1.5], powers: [1, 1]}
    safety_factor: 1.3
simulation:
  dt: 0.01
  duration: 12
  integrator: rk4
  starts: [[-6, -2], [-6, -1], [-6, -0.5], [-6, 0.2], [-6, 0.5], [-6, 1],
           [-6, 2]]
