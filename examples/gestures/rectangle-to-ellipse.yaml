description: the perception benchmark's 'rectangle -> ellipse', test trial 1
start: {shape: rectangle, height: 0.083707, thickness: 0.102201, width: 0.225749}
period: 9.620207
duration: 52.0
seed: 155339500
noise: 0.218281
backend: kinematic
impulses:
- label: f1
  at: 14.271
  force: [6.7289, -24.0774]
  duration: 0.187926
  profile: ramp
- label: f2
  at: 27.412
  force: [-12.867, -20.1958]
  duration: 0.217848
  profile: ramp
- label: f3
  at: 32.371
  force: [10.7544, 22.5686]
  duration: 0.206646
  profile: ramp
