# Fig. 16: the target moves between t = 0 and 6 s (first along -y, then
# along +y) and the box moves between t = 0 and 2 s (quasi-static).
description: "Fig. 16: moving box and target"
camera: {position: [1.1, -0.6, 0.9], look_at: [-0.1, -0.6, 0.1],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01, flying_pixels: 0.2}}
objects:
  - {name: table, primitive: box, size: [1.2, 1.4, 0.02],
     position: [0, -0.6, -0.01]}
  - name: box
    primitive: box
    size: [0.12, 0.36, 0.24]
    motion:
      waypoints:
        - {t: 0, position: [0.0, -0.55, 0.12]}
        - {t: 2, position: [-0.1, -0.65, 0.12],
           orientation: [0.9914448613738104, 0, 0, 0.13052619222005157]}
robot:
  start: [0.25, -0.5, 0.3]
  target_waypoints:
    - {t: 0, position: [-0.35, -0.6, 0.1]}
    - {t: 2, position: [-0.35, -0.75, 0.1]}
    - {t: 4, position: [-0.35, -0.5, 0.1]}
    - {t: 6, position: [-0.35, -0.6, 0.1]}
  ds: {type: linear, gain: [1, 1, 1]}
  rate: 500
  max_speed: 0.5
duration: 9
seed: 16
