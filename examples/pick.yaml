# From the rectangle to pick-and-place (paper, section 6): pick-and-place is the rectangle
# without its bottom side, so the operator lifts the bottom side out of the path, pushing it up
# in its middle, once and firmly (a briefer push would need a second). Pushing in is strongly
# against the rectangle; lifting the bottom is for pick; the token passes and the robot runs
# up, across, down, dwells, and back.
description: rectangle to pick-and-place by lifting the bottom side
start: {shape: rectangle, width: 0.30, height: 0.20}
period: 8
duration: 30
seed: 4
noise: 0.3
impulses:
  - {label: f1, near: [0.0, -0.10], after: 1, force: [0, 15], duration: 0.3}
