# A shape beyond the paper, from its rule file alone (rules/ellipse.nudge): the ellipse.
# f1 pushes across the rectangle's upper right corner, along the ellipse the path would
# become there (at right angles to the direction from the centre), as if to round it off:
# one firm push, and the rectangle becomes an ellipse. f2 then pulls out on the ellipse,
# toward the corner a rectangle would have there, and the path is a rectangle again: one
# pull is enough here because the rectangle agent's confidence, the floor it held as the
# token holder, has not decayed yet; from an ellipse that has run a while it takes two.
description: rectangle to ellipse by rounding corners off, and back
start: {shape: rectangle, width: 0.30, height: 0.20}
period: 8
duration: 30
seed: 6
noise: 0.3
impulses:
  - {label: f1, near: [0.15, 0.10], after: 1, force: [-9, 12], duration: 0.3}
  # on the ellipse, halfway along its upper right arc; pulled out toward the box's corner
  - {label: f2, near: [0.106, 0.071], after: 12, force: [11, 11], duration: 0.3}
