"""The lab: measuring and tuning rule sets against simulated operators. Gesture files, the
operator population and its disturbances, the perception benchmark and its ablations, the
worker pools (local or Ray), and `nudge tune` with its report."""
