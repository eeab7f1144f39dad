description: the perception benchmark's 'pick, height up', test trial 0
start: {shape: pick, height: 0.167464, thickness: 0.041328, width: 0.364355}
period: 6.705414
duration: 18.0
seed: 1070629235
noise: 0.389575
backend: kinematic
impulses:
- label: f1
  at: 7.833
  force: [0.5941, -15.7173]
  duration: 0.398354
  profile: ramp
