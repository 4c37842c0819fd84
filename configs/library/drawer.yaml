# The drawer of Khansari-Zadeh & Billard 2012, Fig. 9:
#   Gamma(xi~) = (xi1/0.4)^4 + (xi2/0.4)^8 + (xi3/0.6)^4 = 1.
# The core's superellipsoid is Gamma = sum_i (|x_i| / a_i)^(2 p_i)
# (include/dsavoid/core/superellipsoid.h), so a = (0.4, 0.4, 0.6) and
# p = (2, 4, 2) give exactly these terms. Units: metres (the paper gives
# none; read as metres, a drawer 0.8 x 0.8 x 1.2 m). No preferences: the
# paper gives none for it.
name: drawer
source: "Khansari-Zadeh & Billard 2012, Fig. 9 (drawer): (xi1/0.4)^4 + (xi2/0.4)^8 + (xi3/0.6)^4 = 1"
envelope:
  center: [0, 0, 0]
  shape: {type: superellipsoid, axes: [0.4, 0.4, 0.6], powers: [2, 4, 2]}
descriptor: {from: envelope, samples: 2000}
