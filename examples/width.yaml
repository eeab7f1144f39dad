# Widening a rectangle, both ways the paper's width agent knows (section 4.5):
# f1 pushes along the motion on the top side (which runs right to left on a counter-clockwise
# lap): a reflex stretches the width at once, by more for a firmer push. Then f2 and f3 pull
# straight out on the left and right sides in turn: each alone is ambiguous, but pulls on
# opposite sides push the width agent's confidence over its threshold and it adds a step.
# The shape stays a rectangle and the height does not change.
description: rectangle widened by a reflex push and by alternate side pulls
start: {shape: rectangle, width: 0.24, height: 0.18}
period: 8
duration: 24
seed: 2
noise: 0.3
impulses:
  - {label: f1, near: [0.0, 0.09], after: 1, force: [-15, 0], duration: 0.3}
  - {label: f2, near: [-0.13, 0.0], after: 6, force: [-15, 0], duration: 0.3}
  - {label: f3, near: [0.13, 0.0], after: 9, force: [15, 0], duration: 0.3}
