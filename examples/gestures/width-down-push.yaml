description: the perception benchmark's 'width down, push', test trial 0
start: {shape: rectangle, height: 0.22245, thickness: 0.070254, width: 0.231839}
period: 11.850338
duration: 38.5
seed: 16615837
noise: 0.132865
backend: kinematic
impulses:
- label: f1
  at: 18.943
  force: [9.552, -0.5805]
  duration: 0.298579
  profile: half_sine
