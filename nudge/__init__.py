"""nudge: change a robot's repeating trajectory by nudging it.

This top-level package holds only the command-line interface; the layers live in
`nudge.dsl` (rule language), `nudge.runtime` (agents), `nudge.sim` (simulated robots),
`nudge.sessions` (sessions and run folders) and `nudge.lab` (benchmark and tuning).
"""

__version__ = "0.1.0"
