description: the perception benchmark's 'cross -> rectangle', test trial 0
start: {shape: cross, height: 0.155717, thickness: 0.077859, width: 0.292439}
period: 10.988246
duration: 85.5
seed: 601008579
noise: 0.109433
backend: kinematic
impulses:
- label: f1
  at: 19.827
  force: [-14.7544, -5.4102]
  duration: 0.133576
  profile: square
- label: f2
  at: 33.943
  force: [9.0711, -13.7684]
  duration: 0.135204
  profile: square
- label: f3
  at: 54.602
  force: [-7.6897, -15.9355]
  duration: 0.161751
  profile: square
- label: f4
  at: 68.456
  force: [15.9373, -2.9244]
  duration: 0.156748
  profile: square
