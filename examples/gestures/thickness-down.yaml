description: the perception benchmark's 'thickness down', test trial 0
start: {shape: cross, height: 0.094727, thickness: 0.046038, width: 0.364065}
period: 5.358151
duration: 22.0
seed: 544543792
noise: 0.430998
backend: kinematic
impulses:
- label: f1
  at: 8.074
  force: [21.95, 0.0075]
  duration: 0.517649
  profile: square
- label: f2
  at: 13.943
  force: [-0.7649, -18.1169]
  duration: 0.503566
  profile: square
