# Thickening the cross's arms (paper, section 4.6): pulls straight out from the path, across
# the motion, alternating between a horizontal arm edge (pulled up) and a vertical arm edge
# (pulled right), drive the signed thickness agent up to its threshold: thickness grows by a
# step. Later, pushes straight in on the arm edges drive it the other way: a step thinner.
# Width, height and shape stay as they are.
description: cross thickened by alternating outward pulls, then thinned by pushes
start: {shape: cross, width: 0.30, height: 0.24, thickness: 0.06}
period: 10
duration: 40
seed: 3
noise: 0.3
impulses:
  - {label: f1, near: [0.09, 0.03], after: 1, force: [0, 15], duration: 0.3}
  - {label: f2, near: [0.03, 0.075], after: 2, force: [15, 0], duration: 0.3}
  - {label: f3, near: [-0.09, 0.03], after: 3, force: [0, 15], duration: 0.3}
  - {label: f4, near: [0.09, 0.035], after: 18, force: [0, -15], duration: 0.3}
  - {label: f5, near: [0.03, 0.075], after: 19, force: [-15, 0], duration: 0.3}
  - {label: f6, near: [-0.09, 0.035], after: 20, force: [0, -15], duration: 0.3}
