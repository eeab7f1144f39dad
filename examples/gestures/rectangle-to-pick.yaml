description: the perception benchmark's 'rectangle -> pick', test trial 0
start: {shape: rectangle, height: 0.236653, thickness: 0.071448, width: 0.323608}
period: 6.962797
duration: 17.0
seed: 485593063
noise: 0.110644
backend: kinematic
impulses:
- label: f1
  at: 7.316
  force: [1.113, 10.4938]
  duration: 0.388372
  profile: ramp
