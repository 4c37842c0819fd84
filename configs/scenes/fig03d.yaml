# Paper Fig. 3d: 3-D non-autonomous flow xdot1 = log((xi1 + 3)^2 / (t + 1) + 2),
# xdot2 = sin(5 t) - 0.1, xdot3 = 0.05 t cos(xi2), obstacle at the origin
# (shape not given in the paper: a sphere of radius 1.5).
version: 1
description: "Fig. 3d: 3-D non-autonomous flow around a sphere at the origin"
dimension: 3
ds: {type: expression,
     expressions: ["log((x1+3)^2/(t+1)+2)", "sin(5*t) - 0.1", "0.05*t*cos(x2)"]}
obstacles:
  - name: sphere
    center: [0, 0, 0]
    shape: {type: sphere, radius: 1.5}
simulation:
  dt: 0.01
  duration: 12
  integrator: rk4
  starts: [[-6, 0, -2], [-6, 0, -1.2], [-6, 0, -0.6], [-6, 0, 0], [-6, 0, 0.6],
           [-6, 0.3, -1]]
