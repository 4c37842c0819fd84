# Fig. 18 of Khansari-Zadeh & Billard 2012, the cluttered desk, as a depth
# scene (the default scene of `dsavoid stream` and `dsavoid demo`): the
# robot puts a glass on the desk in front of the person while avoiding a
# desk lamp, a pile of books, a toy (Wall-E in the paper), a pencil
# sharpener, an open book and a red glass that the person moves across the
# robot's path (trial 1: along -y, between t = 1 and 4 s). Every object is
# one of the project's primitives (no external files). Metres, the robot
# frame; the desk top is z = 0.
description: "Fig. 18: cluttered desk"
camera: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5,
         rate: 30, position: [0.75, -0.7, 0.95], look_at: [-0.2, -0.72, 0.05],
         up: [0, 0, 1], range: [0.3, 4.0], latency: 0.03,
         noise: {model: kinect, dropout: 0.01, flying_pixels: 0.2}}
objects:
  - {name: desk, primitive: box, size: [1.4, 1.0, 0.04],
     position: [-0.2, -0.7, -0.02]}
  - {name: lamp, primitive: lamp, position: [-0.05, -1.05, 0],
     orientation: [0.7071067811865476, 0, 0, 0.7071067811865476]}
  - {name: book_bottom, primitive: box, size: [0.24, 0.17, 0.04],
     position: [0.15, -1.0, 0.02]}
  - {name: book_middle, primitive: box, size: [0.22, 0.16, 0.035],
     position: [0.15, -1.0, 0.0575],
     orientation: [0.9961946980917455, 0, 0, 0.08715574274765817]}
  - {name: book_top, primitive: box, size: [0.2, 0.15, 0.03],
     position: [0.15, -1.0, 0.09],
     orientation: [0.9961946980917455, 0, 0, -0.08715574274765817]}
  - {name: toy_body, primitive: box, size: [0.08, 0.07, 0.07],
     position: [-0.5, -1.0, 0.035]}
  - {name: toy_head, primitive: sphere, radius: 0.03,
     position: [-0.5, -1.0, 0.1]}
  - {name: sharpener, primitive: box, size: [0.04, 0.03, 0.025],
     position: [0.05, -0.55, 0.0125]}
  - {name: open_book_left, primitive: box, size: [0.15, 0.21, 0.015],
     position: [-0.7, -0.55, 0.012],
     orientation: [0.9975640502598242, 0, -0.0697564737441253, 0]}
  - {name: open_book_right, primitive: box, size: [0.15, 0.21, 0.015],
     position: [-0.55, -0.55, 0.012],
     orientation: [0.9975640502598242, 0, 0.0697564737441253, 0]}
  - name: red_glass
    primitive: mug
    handle: false
    radius: 0.035
    height: 0.12
    wall: 0.003
    motion:
      waypoints:
        - {t: 0, position: [-0.3, -0.45, 0.1]}
        - {t: 1, position: [-0.3, -0.45, 0.1]}
        - {t: 4, position: [-0.3, -0.9, 0.1]}
robot: {start: [0.25, -0.55, 0.3], target: [-0.55, -0.75, 0.08],
        ds: {type: linear, gain: [1, 1, 1]}, rate: 500, max_speed: 0.5}
duration: 8
seed: 18
