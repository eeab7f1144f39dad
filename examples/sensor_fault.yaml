# A wrist sensor that fails in the middle of a nudge (docs/scripts.md, "Sensor faults").
# As in pick.yaml the operator lifts the bottom side of the rectangle in its middle, but
# while f1 is under way the sensor reads NaN for 0.2 s: preprocessing logs a sensor_fault
# (start, then end), throws the push away rather than guess at it, and nothing changes.
# On the next lap the sensor has recovered, the same lift (f2) is read as a nudge, and the
# path becomes pick-and-place. A dropout at 12 s, with nobody pushing, is logged too.
description: a sensor fault during a nudge is logged and ignored; the next nudge works
start: {shape: rectangle, width: 0.30, height: 0.20}
period: 8
duration: 14
seed: 4
noise: 0.3
impulses:
  - {label: f1, near: [0.0, -0.10], after: 1, force: [0, 15], duration: 0.3}
  - {label: f2, near: [0.0, -0.10], after: 3, force: [0, 15], duration: 0.3}
faults:
  - {at: 1.15, duration: 0.2, kind: nan}
  - {at: 12, duration: 0.5, kind: dropout}
