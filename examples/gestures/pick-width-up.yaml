description: the perception benchmark's 'pick, width up', test trial 0
start: {shape: pick, height: 0.196753, thickness: 0.11612, width: 0.316624}
period: 4.209632
duration: 16.0
seed: 689985348
noise: 0.444354
backend: kinematic
impulses:
- label: f1
  at: 2.995
  force: [11.7782, 0.792]
  duration: 0.28407
  profile: half_sine
- label: f2
  at: 7.726
  force: [-12.8495, -0.7813]
  duration: 0.209372
  profile: half_sine
