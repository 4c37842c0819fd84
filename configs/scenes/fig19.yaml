# Paper Fig. 19: a joint-limit obstacle in the 7-D joint space of the WAM
# arm keeps the second joint below -1.2 rad:
#   Gamma(theta) = sum_i ((theta_i - theta_o,i) / a_i)^4,
#   a = [10, 0.1, 10, 10, 10, 10, 10], theta_o = [0, -1.1, 0, 0, 0, 0, 0],
#   eta = 1.2 (so the inflated boundary is theta2 = -1.22 near the path).
# The paper's DS is learned with SEDS from demonstrations we do not have;
# ours is a stable linear DS f = -A (theta - target) whose coupling term
# A[2][1] = 1.2 makes the unmodulated motion rise above -1.2 rad in theta2
# on its way (as the paper's original trajectory does) before settling at
# the target. Start and target are read off Fig. 19a. Units: radians.
version: 1
description: "Fig. 19: 7-D joint-limit obstacle (theta2 < -1.2 rad)"
dimension: 7
ds:
  type: linear
  target: [1.5, -1.45, -2.4, 1.6, -0.4, -0.6, -1.25]
  matrix: [
           [1, 0, 0, 0, 0, 0, 0],
           [1.2, 1, 0, 0, 0, 0, 0],
           [0, 0, 1, 0, 0, 0, 0],
           [0, 0, 0, 1, 0, 0, 0],
           [0, 0, 0, 0, 1, 0, 0],
           [0, 0, 0, 0, 0, 1, 0],
           [0, 0, 0, 0, 0, 0, 1]]
obstacles:
  - name: joint2_limit
    center: [0, -1.1, 0, 0, 0, 0, 0]
    shape: {type: superellipsoid, axes: [10, 0.1, 10, 10, 10, 10, 10],
            powers: [2, 2, 2, 2, 2, 2, 2]}
    safety_factor: 1.2
simulation:
  dt: 0.01
  duration: 12
  integrator: rk4
  starts: [[0.5, -1.55, -2, 1.4, -0.3, -0.5, -1.15]]
  tolerance: 0.001
