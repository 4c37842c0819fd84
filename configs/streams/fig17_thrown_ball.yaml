# Fig. 17: a ball of radius 5 cm crosses the robot's path. The paper
# displaces it by hand for 30 s; here it is thrown across the path: a
# ballistic arc (vy = -2.2 m/s, vz = 1.5 m/s at t = 1 s, g = 9.81 m/s^2)
# sampled every 50 ms, gone when it lands (t = 1.45 s). The target moves
# a little, as in the paper.
description: "Fig. 17: a 5 cm ball thrown across the path"
camera: {position: [1.1, -0.5, 0.9], look_at: [0.0, -0.5, 0.15],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01, flying_pixels: 0.2}}
objects:
  - {name: table, primitive: box, size: [1.2, 1.4, 0.02],
     position: [0, -0.6, -0.01]}
  - name: ball
    primitive: sphere
    radius: 0.05
    appear: 1.0
    disappear: 1.45
    motion:
      waypoints:
        - {t: 1.00, position: [0.0, 0.000, 0.3500]}
        - {t: 1.05, position: [0.0, -0.110, 0.4127]}
        - {t: 1.10, position: [0.0, -0.220, 0.4509]}
        - {t: 1.15, position: [0.0, -0.330, 0.4646]}
        - {t: 1.20, position: [0.0, -0.440, 0.4538]}
        - {t: 1.25, position: [0.0, -0.550, 0.4184]}
        - {t: 1.30, position: [0.0, -0.660, 0.3585]}
        - {t: 1.35, position: [0.0, -0.770, 0.2741]}
        - {t: 1.40, position: [0.0, -0.880, 0.1652]}
        - {t: 1.45, position: [0.0, -0.990, 0.0317]}
robot:
  start: [0.3, -0.45, 0.3]
  target_waypoints:
    - {t: 0, position: [-0.3, -0.6, 0.2]}
    - {t: 3, position: [-0.3, -0.7, 0.25]}
  ds: {type: linear, gain: [1, 1, 1]}
  rate: 500
  max_speed: 0.5
duration: 6
seed: 17
