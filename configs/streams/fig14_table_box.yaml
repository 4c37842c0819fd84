# Fig. 14 of Khansari-Zadeh & Billard 2012 as a depth scene: reach over a
# box standing on a table. The paper's robot frame: the box (height 0.24,
# length 0.36, width 0.12 m) centred at (0, -0.65, 0.135); the table top at
# z = 0 (the paper's table is 3 x 3 m to keep trajectories above it; here
# it is the desk the camera sees).
description: "Fig. 14: table and box"
camera: {position: [1.1, -0.65, 0.9], look_at: [0.0, -0.65, 0.1],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01, flying_pixels: 0.2}}
objects:
  - {name: table, primitive: box, size: [1.2, 1.4, 0.02],
     position: [0, -0.6, -0.01]}
  - {name: box, primitive: box, size: [0.12, 0.36, 0.24],
     position: [0, -0.65, 0.12]}
robot: {start: [0.0, -0.3, 0.25], target: [0.0, -1.0, 0.06],
        ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5}
duration: 8
seed: 14
