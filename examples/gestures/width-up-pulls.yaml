description: the perception benchmark's 'width up, pulls', test trial 0
start: {shape: rectangle, height: 0.227212, thickness: 0.070633, width: 0.157687}
period: 10.928506
duration: 31.5
seed: 713538148
noise: 0.241246
backend: kinematic
impulses:
- label: f1
  at: 9.362
  force: [-24.6035, -4.4346]
  duration: 0.201828
  profile: square
- label: f2
  at: 14.522
  force: [20.4813, 3.358]
  duration: 0.168166
  profile: square
