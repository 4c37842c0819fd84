# The table of the Cartesian reaching experiment, Khansari-Zadeh & Billard
# 2012, Sec. 8.3.1 (Fig. 14): 0.02 m high, 3 x 3 m ("an extremely large
# value ... to limit all trajectories to the region above the table"),
#   ((x - x_o)/3)^6 + ((y - y_o)/3)^6 + ((z - z_o)/0.01)^4 = 1
# with z_o = -0.01 (the paper writes "-0.01cm"; with a 0.02 m thick top
# whose upper face is z = 0 it must be metres): a superellipsoid with axes
# (3, 3, 0.01) and powers (3, 3, 2). The frame O is centred in the table
# top, so its upper face is z_O = +0.01; placing the table at z_o = -0.01
# puts that face at z = 0 as in the paper. eta = 1.3 (the paper's).
name: table
source: "Khansari-Zadeh & Billard 2012, Sec. 8.3.1 / Fig. 14: table 0.02 x 3 x 3 m, Gamma = (x/3)^6 + (y/3)^6 + ((z + 0.01)/0.01)^4, eta = 1.3"
envelope:
  center: [0, 0, 0]
  shape: {type: superellipsoid, axes: [3, 3, 0.01], powers: [3, 3, 2]}
preferences:
  safety_factor: 1.3
descriptor: {from: envelope, samples: 2000}
