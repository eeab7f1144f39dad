# The paper's Figure 6 trial (Voyles & Khosla 1994, section 5), replayed.
# Phase 1: the robot traces a right triangle. Two pulls straight out on the hypotenuse
# (f1, f2), asking for the missing corner, make the rectangle agent win: the path becomes a
# rectangle. Phase 2: a push along the intended hypotenuse (f3) and a push in at the
# rectangle's upper right corner, collapsing it (f4), bring the triangle back.
description: triangle -> rectangle -> triangle, as in the paper's Figure 6
start: {shape: triangle, width: 0.30, height: 0.20, thickness: 0.06}
period: 8
duration: 48
seed: 1
noise: 0.3
impulses:
  # hypotenuse from (-0.15, 0.10) to (0.15, -0.10); its outward normal points up and right
  - {label: f1, near: [0.05, -0.033], after: 2, force: [9, 13], duration: 0.3}
  - {label: f2, near: [-0.05, 0.033], after: 4, force: [9, 13], duration: 0.3}
  # Phase 2: a push along the intended hypotenuse, inward, at its upper left end (f3), then a
  # push in at the rectangle's upper right corner, collapsing it (f4), bring the triangle back;
  # f5, along the hypotenuse at its lower right end, confirms it.
  - {label: f3, near: [-0.15, 0.10], after: 28, force: [12, -8], duration: 0.3}
  - {label: f4, near: [0.15, 0.10], after: 30, force: [-11, -8], duration: 0.3}
  - {label: f5, near: [0.15, -0.10], after: 34, within: 0.04, force: [-12, 8], duration: 0.3}
