"""The simulated PUMA 560: MuJoCo physics, Pinocchio dynamics, operational-space control."""
