# Fig. 15: the target is moved while the robot approaches it, first along
# -y and then along +y, between t = 0 and 6 s (the paper tracks it with a
# stereo camera). Only the table is an obstacle.
description: "Fig. 15: moving target"
camera: {position: [1.1, -0.6, 0.9], look_at: [-0.1, -0.6, 0.1],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01, flying_pixels: 0.2}}
objects:
  - {name: table, primitive: box, size: [1.2, 1.4, 0.02],
     position: [0, -0.6, -0.01]}
robot:
  start: [0.2, -0.45, 0.3]
  target_waypoints:
    - {t: 0, position: [-0.3, -0.6, 0.1]}
    - {t: 2, position: [-0.3, -0.75, 0.1]}
    - {t: 4, position: [-0.3, -0.45, 0.1]}
    - {t: 6, position: [-0.3, -0.6, 0.1]}
  ds: {type: linear, gain: [1, 1, 1]}
  rate: 500
  max_speed: 0.5
duration: 8
seed: 15
