"""Simulated robots: the PUMA 560 (MuJoCo physics, Pinocchio dynamics, operational-space
control, wrist sensing, the protective stop), the kinematic compliance plant, the trackball,
injected sensor faults and the live scene."""
