# The box of the Cartesian reaching experiment, Khansari-Zadeh & Billard
# 2012, Sec. 8.3.1 (Fig. 14): 0.24 m high, 0.36 m long, 0.12 m wide, modelled
# with reference point on the table (z_o = 0, the box bottom) as
#   ((x - x_o)/0.092)^4 + ((y - y_o)/0.23)^4 + ((z - z_o)/0.27)^4 = 1,
# i.e. a superellipsoid with axes (0.092, 0.23, 0.27) and powers (2, 2, 2)
# centred at the reference point, the origin of O. The frame O is the
# paper's: origin at the centre of the box's bottom face, z up. Its lower
# half lies below the table on purpose: "the dynamic modulation matrix of
# the box always deforms trajectories towards its upper part" (no local
# minimum at the box-table contact, Fig. 8(d)). The safety factors are the
# paper's: eta_x = 2.5, eta_y = 1.5, eta_z = 1.2 "to account for the large
# differences between the box height, length, and width". rho and the tail
# effect are not given (defaults).
name: box
source: "Khansari-Zadeh & Billard 2012, Sec. 8.3.1 / Fig. 14: box 0.24 x 0.36 x 0.12 m, Gamma = (x/0.092)^4 + (y/0.23)^4 + (z/0.27)^4 about the bottom centre, eta = (2.5, 1.5, 1.2)"
envelope:
  center: [0, 0, 0]
  shape: {type: superellipsoid, axes: [0.092, 0.23, 0.27], powers: [2, 2, 2]}
preferences:
  safety_factor: [2.5, 1.5, 1.2]
descriptor: {from: envelope, samples: 2000}
