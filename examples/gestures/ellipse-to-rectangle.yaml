description: the perception benchmark's 'ellipse -> rectangle', test trial 0
start: {shape: ellipse, height: 0.242445, thickness: 0.090299, width: 0.339754}
period: 11.693067
duration: 54.5
seed: 196042915
noise: 0.321747
backend: kinematic
impulses:
- label: f1
  at: 19.18
  force: [-7.3938, 0.3361]
  duration: 0.207365
  profile: square
- label: f2
  at: 33.831
  force: [4.3285, -5.8123]
  duration: 0.228468
  profile: square
- label: f3
  at: 39.066
  force: [-6.5517, 2.3034]
  duration: 0.227865
  profile: square
