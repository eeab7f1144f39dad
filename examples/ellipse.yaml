# A shape beyond the paper, from its rule file alone (rules/ellipse.nudge): the ellipse.
# f1 and f2 push across two corners of the rectangle, along the ellipse the path would
# become there (at right angles to the direction from the centre), as if to round them
# off: the rectangle becomes an ellipse. f3 then pulls out diagonally on the ellipse,
# toward a corner a rectangle would have, and the path is a rectangle again.
description: rectangle to ellipse by rounding corners off, and back
start: {shape: rectangle, width: 0.30, height: 0.20}
period: 8
duration: 30
seed: 6
noise: 0.3
impulses:
  - {label: f1, near: [0.15, 0.10], after: 1, force: [-9, 12], duration: 0.3}
  - {label: f2, near: [-0.15, 0.10], after: 5, force: [-9, -12], duration: 0.3}
  - {label: f3, near: [0.106, 0.071], after: 18, force: [11, 11], duration: 0.3}
