description: the perception benchmark's 'triangle -> rectangle', test trial 0
start: {shape: triangle, height: 0.112305, thickness: 0.024127, width: 0.172271}
period: 10.04462
duration: 31.0
seed: 563120649
noise: 0.202287
backend: kinematic
impulses:
- label: f1
  at: 14.481
  force: [6.848, 13.9006]
  duration: 0.506153
  profile: square
