description: the perception benchmark's 'pick -> rectangle', test trial 0
start: {shape: pick, height: 0.185721, thickness: 0.131454, width: 0.139352}
period: 10.596835
duration: 34.5
seed: 498286906
noise: 0.116976
backend: kinematic
impulses:
- label: f1
  at: 14.652
  force: [11.5257, -14.0562]
  duration: 0.133889
  profile: half_sine
- label: f2
  at: 19.962
  force: [-6.9979, -14.8122]
  duration: 0.132812
  profile: half_sine
