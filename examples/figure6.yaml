# The paper's Figure 6 trial (Voyles & Khosla 1994, section 5), replayed.
# Phase 1: the robot traces a right triangle. Two brief pulls straight out on the hypotenuse
# (f1, f2), asking for the missing corner, make the rectangle agent win: the path becomes a
# rectangle. Phase 2: a push in at the rectangle's upper right corner, collapsing it (f3),
# brings the triangle back. From a fresh rectangle that takes the same corner twice (a push
# in at one corner is also how a cross begins); here one is enough, because the triangle
# agent still holds some of the confidence it had as the path's holder half a minute ago.
# (The paper's operator also pushed along the intended hypotenuse at its ends; on a
# rectangle that is the same push as the cross's push in at a corner, so the shipped rules
# read the collapse as the triangle's gesture.)
description: triangle -> rectangle -> triangle, as in the paper's Figure 6
start: {shape: triangle, width: 0.30, height: 0.20, thickness: 0.06}
period: 8
duration: 48
seed: 1
noise: 0.3
impulses:
  # hypotenuse from (-0.15, 0.10) to (0.15, -0.10); its outward normal points up and right
  - {label: f1, near: [0.05, -0.033], after: 2, force: [9, 13], duration: 0.2}
  - {label: f2, near: [-0.05, 0.033], after: 4, force: [9, 13], duration: 0.2}
  # Phase 2: the rectangle's upper right corner (0.15, 0.10), pushed in toward the centre
  - {label: f3, near: [0.15, 0.10], after: 28, within: 0.03, force: [-11, -8], duration: 0.3}
