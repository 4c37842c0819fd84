# Paper Fig. 8c: a stack of flat ellipses, channels 0.3 wide
# The paper does not list the obstacles' positions; this arrangement is
# ours, built to the caption (five convex obstacles with narrow passages,
# symmetric about xi2 = 0). Uniform flow from left to right; the start on
# the symmetry line is the paper's thick streamline.
version: 1
description: "Fig. 8c: five obstacles, stack"
dimension: 2
ds: {type: expression, expressions: ["1", "0"]}
obstacles:
  - name: o1
    center: [0, 0]
    shape: {type: superellipsoid, axes: [2, 0.6], powers: [1, 1]}
  - name: o2
    center: [0, 1.5]
    shape: {type: superellipsoid, axes: [2, 0.6], powers: [1, 1]}
  - name: o3
    center: [0, -1.5]
    shape: {type: superellipsoid, axes: [2, 0.6], powers: [1, 1]}
  - name: o4
    center: [0.8, 3]
    shape: {type: superellipsoid, axes: [2, 0.6], powers: [1, 1]}
  - name: o5
    center: [0.8, -3]
    shape: {type: superellipsoid, axes: [2, 0.6], powers: [1, 1]}
simulation:
  dt: 0.01
  duration: 16
  integrator: rk4
  starts: [[-7, 0], [-7, 0.7], [-7, -0.7], [-7, 1.5], [-7, -1.5], [-7, 2.5],
           [-7, -2.5], [-7, 3.5], [-7, -3.5]]
