description: the perception benchmark's 'diamond -> rectangle', test trial 0
start: {shape: diamond, height: 0.259259, thickness: 0.062854, width: 0.352817}
period: 5.989964
duration: 18.5
seed: 889010690
noise: 0.342039
backend: kinematic
impulses:
- label: f1
  at: 6.517
  force: [9.8062, -4.6318]
  duration: 0.305844
  profile: ramp
- label: f2
  at: 8.315
  force: [9.6102, 6.6664]
  duration: 0.305407
  profile: ramp
