description: the perception benchmark's 'rectangle -> cross', test trial 0
start: {shape: rectangle, height: 0.149208, thickness: 0.074604, width: 0.201407}
period: 7.861634
duration: 21.5
seed: 67948363
noise: 0.369697
backend: kinematic
impulses:
- label: f1
  at: 9.833
  force: [-18.4866, 14.246]
  duration: 0.547961
  profile: square
