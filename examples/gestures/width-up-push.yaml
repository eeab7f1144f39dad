description: the perception benchmark's 'width up, push', test trial 0
start: {shape: rectangle, height: 0.178343, thickness: 0.106358, width: 0.264088}
period: 9.86737
duration: 22.5
seed: 198520165
noise: 0.418285
backend: kinematic
impulses:
- label: f1
  at: 10.435
  force: [17.2256, 2.7537]
  duration: 0.299057
  profile: ramp
