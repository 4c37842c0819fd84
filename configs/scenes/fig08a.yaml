# Paper Fig. 8a: a cross of five discs, passages 0.23 wide
# The paper does not list the obstacles' positions; this arrangement is
# ours, built to the caption (five convex obstacles with narrow passages,
# symmetric about xi2 = 0). Uniform flow from left to right; the start on
# the symmetry line is the paper's thick streamline.
version: 1
description: "Fig. 8a: five obstacles, cross"
dimension: 2
ds: {type: expression, expressions: ["1", "0"]}
obstacles:
  - name: o1
    center: [0, 0]
    shape: {type: sphere, radius: 1.3}
  - name: o2
    center: [-2, 2]
    shape: {type: sphere, radius: 1.3}
  - name: o3
    center: [-2, -2]
    shape: {type: sphere, radius: 1.3}
  - name: o4
    center: [2, 2]
    shape: {type: sphere, radius: 1.3}
  - name: o5
    center: [2, -2]
    shape: {type: sphere, radius: 1.3}
simulation:
  dt: 0.01
  duration: 16
  integrator: rk4
  starts: [[-7, 0], [-7, 0.7], [-7, -0.7], [-7, 1.5], [-7, -1.5], [-7, 2.5],
           [-7, -2.5], [-7, 3.5], [-7, -3.5]]
