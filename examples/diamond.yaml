# A shape beyond the paper, from its rule file alone (rules/diamond.nudge): the diamond.
# f1 pulls straight out (up) at the middle of the top side; alone it could be the start of
# the height agent's gesture. f2 pulls straight out (left) at the middle of the left side,
# next to it: pulls on adjacent sides' middles ask for the corners to move there, and the
# rectangle becomes a diamond. f3 then pulls out diagonally at the middle of the diamond's upper
# right side, toward the corner the rectangle would have there, and the path is a rectangle
# again.
description: rectangle to diamond by pulling out adjacent sides' middles, and back
start: {shape: rectangle, width: 0.30, height: 0.20}
period: 8
duration: 30
seed: 5
noise: 0.3
impulses:
  - {label: f1, near: [0.0, 0.10], after: 1, force: [0, 15], duration: 0.3}
  - {label: f2, near: [-0.15, 0.0], after: 5.5, force: [-15, 0], duration: 0.3}
  - {label: f3, near: [0.075, 0.05], after: 16, force: [11, 11], duration: 0.3}
