description: the perception benchmark's 'thickness up', test trial 0
start: {shape: cross, height: 0.141908, thickness: 0.040484, width: 0.216059}
period: 7.251575
duration: 37.5
seed: 967188398
noise: 0.197818
backend: kinematic
impulses:
- label: f1
  at: 13.411
  force: [1.3433, -17.2115]
  duration: 0.22388
  profile: square
- label: f2
  at: 22.283
  force: [17.7696, 2.5594]
  duration: 0.227622
  profile: square
