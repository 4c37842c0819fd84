# The 3-D tabletop scene of scripts/run.sh, in metres: three objects
# standing on a table whose top is the plane z = 0 (the rectangle
# [-0.6, 0.6] x [-0.4, 0.4]; not an obstacle of this file: `dsavoid sample
# --table -0.6,-0.4,0.6,0.4` samples it as the sensor sees it, and
# `dsavoid fit` turns it into the "table" envelope). A linear DS reaches
# over the table from the left (x < 0) to a target on the right, through
# the objects. Format: include/dsavoid/io/scene.h.
version: 1
description: "Tabletop: reaching over a box, a cylinder and a ball"
dimension: 3
ds: {type: linear, target: [0.45, 0.05, 0.08], gain: [1, 1, 1]}
obstacles:
  # A box 10 x 8 x 16 cm, yawed by 0.4 rad: a superellipsoid with powers 4
  # (Gamma = sum (x_i / a_i)^8).
  - name: box
    center: [-0.2, 0.02, 0.08]
    orientation: [0.98006657784124163, 0, 0, 0.19866933079506122]
    shape: {type: superellipsoid, axes: [0.05, 0.04, 0.08], powers: [4, 4, 4]}
  # A cylinder of radius 4 cm, 12 cm tall: a superquadric square along z
  # (eps1 = 0.2) and round in x-y (eps2 = 1).
  - name: cylinder
    center: [0.05, 0.08, 0.06]
    shape: {type: superquadric, axes: [0.04, 0.04, 0.06], eps: [0.2, 1]}
  # A ball of radius 5 cm resting on the table.
  - name: ball
    center: [0.25, -0.03, 0.05]
    shape: {type: sphere, radius: 0.05}
simulation:
  dt: 0.01
  duration: 20
  integrator: rk4
  starts: [[-0.5, 0.0, 0.08], [-0.5, 0.1, 0.12], [-0.5, -0.08, 0.06],
           [-0.45, 0.2, 0.1]]
  tolerance: 0.005
  escape: {enabled: true, alpha: 0.1}
