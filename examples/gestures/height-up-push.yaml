description: the perception benchmark's 'height up, push', test trial 0
start: {shape: rectangle, height: 0.134589, thickness: 0.115089, width: 0.335696}
period: 8.642568
duration: 35.5
seed: 854341114
noise: 0.366946
backend: kinematic
impulses:
- label: f1
  at: 7.674
  force: [-2.2917, -15.5192]
  duration: 0.247644
  profile: half_sine
- label: f2
  at: 20.953
  force: [2.2618, 14.2435]
  duration: 0.232422
  profile: half_sine
