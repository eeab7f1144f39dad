description: the perception benchmark's 'height up, pulls', test trial 0
start: {shape: rectangle, height: 0.232276, thickness: 0.096043, width: 0.143033}
period: 4.158233
duration: 19.0
seed: 530667358
noise: 0.396651
backend: kinematic
impulses:
- label: f1
  at: 4.416
  force: [-0.1245, -21.7954]
  duration: 0.133554
  profile: half_sine
- label: f2
  at: 10.777
  force: [1.2455, 18.9063]
  duration: 0.130337
  profile: half_sine
