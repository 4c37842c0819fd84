# Paper Fig. 20: two 7-D spherical obstacles in joint space around a cyclic
# motion in the theta1-theta2 plane. The paper writes everything in
# degrees: obstacles of radius 5 deg at
#   theta_o,1 = [-100, 45, 1, 61, 1, -29, 1] deg,
#   theta_o,2 = [-80, 45, -1, 59, -1, -31, -1] deg, eta = 1.2,
# and the motion thetadot1 = theta2, thetadot2 = -theta1 + theta2 (1 -
# (theta1 / 5)^2), thetadot_i = 0 for i = 3..7.
# Units, as we chose them: this scene is in radians (the state of a robot's
# joints), every degree value converted with pi / 180. The cyclic DS only
# makes sense in degrees relative to a centre theta_c: its "5" sets a cycle
# of amplitude 10 deg in theta1, which is the theta1 span of Fig. 20a
# (-100..-80 deg). We take theta_c = [-90, 45, 0, 60, 0, -30, 0] deg
# (theta1 mid-span; theta2 at the obstacles' 45 deg, so that the original
# cycle runs through both obstacles, as the paper says it does; theta3..7 at
# the values of footnote 9), u = theta - theta_c, and in radians
#   udot1 = u2, udot2 = -u1 + u2 (1 - (u1 / (pi / 36))^2),
# pi / 36 rad = 5 deg: the same motion, converted exactly (the formulas use
# muParser's _pi; theta_c = [-pi/2, pi/4, ...]).
# The caption says radius 10 deg, the text 5 deg: we follow the text.
version: 1
description: "Fig. 20: two 7-D spheres (r = 5 deg) around a cyclic joint motion"
dimension: 7
ds:
  type: expression
  target: [-1.570796327, 0.7853981634, 0, 1.047197551, 0, -0.5235987756, 0]
  expressions:
    - "x2 - _pi/4"
    - "-(x1 + _pi/2) + (x2 - _pi/4)*(1 - ((x1 + _pi/2)/(_pi/36))^2)"
    - "0"
    - "0"
    - "0"
    - "0"
    - "0"
obstacles:
  - name: sphere1
    center: [-1.745329252, 0.7853981634, 0.01745329252, 1.064650844,
             0.01745329252, -0.5061454831, 0.01745329252]
    shape: {type: sphere, radius: 0.0872664626}
    safety_factor: 1.2
  - name: sphere2
    center: [-1.396263402, 0.7853981634, -0.01745329252, 1.029744259,
             -0.01745329252, -0.5410520681, -0.01745329252]
    shape: {type: sphere, radius: 0.0872664626}
    safety_factor: 1.2
simulation:
  dt: 0.01
  duration: 90
  integrator: rk4
  starts: [[-1.570796327, 1.012290966, 0, 1.047197551, 0, -0.5235987756, 0]]
