# Paper Fig. 4a: the asymmetric obstacle (xi1/1)^2 + (xi2/2)^2 for xi1 > 0,
# (xi1/3)^4 + (xi2/2)^2 elsewhere; DS xdot1 = -xi1 + 3, xdot2 = -xi2 (linear,
# target (3, 0)). The run along the axis from the left stops at the saddle
# point (-3, 0) without Algorithm 1 and reaches the target with it.
version: 1
description: "Fig. 4a: asymmetric obstacle, saddle point at (-3, 0)"
dimension: 2
ds: {type: linear, target: [3, 0], gain: [1, 1]}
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
