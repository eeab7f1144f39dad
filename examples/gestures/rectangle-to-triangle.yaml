description: the perception benchmark's 'rectangle -> triangle', test trial 0
start: {shape: rectangle, height: 0.244432, thickness: 0.113934, width: 0.335738}
period: 4.090321
duration: 15.0
seed: 482963529
noise: 0.37565
backend: kinematic
impulses:
- label: f1
  at: 2.756
  force: [-10.626, -9.7958]
  duration: 0.12
  profile: ramp
- label: f2
  at: 8.503
  force: [-11.1686, -10.3962]
  duration: 0.130787
  profile: ramp
