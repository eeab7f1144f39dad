description: the perception benchmark's 'height down, push', test trial 0
start: {shape: rectangle, height: 0.179057, thickness: 0.111405, width: 0.225809}
period: 9.704673
duration: 26.0
seed: 666966594
noise: 0.487516
backend: kinematic
impulses:
- label: f1
  at: 8.066
  force: [0.4019, 6.1319]
  duration: 0.12959
  profile: square
- label: f2
  at: 13.543
  force: [-0.2059, -5.9965]
  duration: 0.151872
  profile: square
