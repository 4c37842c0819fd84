# Paper Fig. 6 (rho = 2.0, eta = 1.2): the reactivity rho of Eq. (22); a
# larger rho deflects the flow earlier and more strongly. Uniform flow from
# left to right; the obstacle of Fig. 5 (not given in the paper: an ellipse
# with axes 1 and 1.5 at the origin).
version: 1
description: "Fig. 6: reactivity rho = 2.0, eta = 1.2"
dimension: 2
ds: {type: expression, expressions: ["1", "0"]}
obstacles:
  - name: ellipse
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 1.5], powers: [1, 1]}
    safety_factor: 1.2
    reactivity: 2.0
simulation:
  dt: 0.01
  duration: 30
  integrator: rk4
  starts: [[-6, -2], [-6, -1], [-6, -0.5], [-6, 0.2], [-6, 0.5], [-6, 1],
           [-6, 2]]
