# Thickening the cross's arms (paper, section 4.6): two pulls straight out from the path,
# across the motion, on an arm's horizontal edge (pulled up) and then on a vertical one
# (pulled right), drive the signed thickness agent up to its threshold: thickness grows by a
# step. Later, two pushes straight in on the arm edges drive it the other way: a step
# thinner. Width, height and shape stay as they are.
description: cross thickened by two outward pulls, then thinned by two pushes
start: {shape: cross, width: 0.30, height: 0.24, thickness: 0.06}
period: 10
duration: 40
seed: 3
noise: 0.3
impulses:
  - {label: f1, near: [0.09, 0.03], after: 1, force: [0, 15], duration: 0.3}
  - {label: f2, near: [0.03, 0.075], after: 2, force: [15, 0], duration: 0.3}
  - {label: f3, near: [0.09, 0.03], after: 18, force: [0, -15], duration: 0.3}
  - {label: f4, near: [0.03, 0.075], after: 19, force: [-15, 0], duration: 0.3}
