# The mug of Khansari-Zadeh & Billard 2012, Fig. 9, a piecewise Gamma:
#   (xi1/0.05)^4 + (xi2/0.05)^8 + (xi3/0.05)^4 = 1  when xi2 > 0,
#   (xi1/0.05)^4 + (xi2/0.08)^2 + (xi3/0.05)^4 = 1  elsewhere.
# The two pieces differ only in the xi2 term, so this is the core's
# asymmetric superellipsoid (Gamma = sum_i (|x_i| / a_i(x_i))^(2 p_i(x_i)),
# the _negative values where x_i < 0): axes (0.05, 0.05, 0.05) with powers
# (2, 4, 2) on the positive side, axes_negative (0.05, 0.08, 0.05) with
# powers_negative (2, 1, 2). At xi2 = 0 both pieces agree (the xi2 term is
# 0), the equation's own boundary case. Metres.
name: mug
source: "Khansari-Zadeh & Billard 2012, Fig. 9 (mug): (xi1/0.05)^4 + (xi2/0.05)^8 + (xi3/0.05)^4 = 1 for xi2 > 0, (xi1/0.05)^4 + (xi2/0.08)^2 + (xi3/0.05)^4 = 1 elsewhere"
envelope:
  center: [0, 0, 0]
  shape: {type: superellipsoid, axes: [0.05, 0.05, 0.05], powers: [2, 4, 2],
          axes_negative: [0.05, 0.08, 0.05], powers_negative: [2, 1, 2]}
descriptor: {from: envelope, samples: 2000}
