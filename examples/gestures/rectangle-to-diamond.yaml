description: the perception benchmark's 'rectangle -> diamond', test trial 0
start: {shape: rectangle, height: 0.206273, thickness: 0.068548, width: 0.347177}
period: 5.180555
duration: 15.5
seed: 155763016
noise: 0.145329
backend: kinematic
impulses:
- label: f1
  at: 6.052
  force: [-1.5957, -12.6911]
  duration: 0.184595
  profile: square
- label: f2
  at: 7.608
  force: [11.0995, -1.613]
  duration: 0.203905
  profile: square
