# Paper Fig. 4b: the obstacle of Fig. 4a with xdot2 = -3 xi2: the point
# (-3, 0) becomes a local minimum (saddles at (-2.6757, +-1.2120)), which
# Algorithm 1 leaves by contouring the boundary.
version: 1
description: "Fig. 4b: asymmetric obstacle, local minimum at (-3, 0)"
dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 3]}
obstacles:
  - name: asymmetric
    center: [0, 0]
    shape: {type: superellipsoid, axes: [1, 2], powers: [1, 1],
            axes_negative: [3, 2], powers_negative: [2, 1]}
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[-6, 0], [-6, 2.5], [-6, -2.5]]
  escape: {enabled: true, alpha: 0.5}
