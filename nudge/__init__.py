"""nudge: change a robot's repeating trajectory by nudging it.

This top-level package holds only the command-line interface; the layers live in
`nudge.dsl` (rule language), `nudge.runtime` (agents) and `nudge.sim` (simulated arm).
"""

import os

# The arm's linear algebra is on 6x6 matrices, a thousand times a second: BLAS threads only
# cost there (on a shared 2-core machine OpenBLAS makes a 6x6 solve 30x slower). Set before
# numpy is first imported, as importing any of nudge's layers does; a value the user has set
# is kept.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

__version__ = "0.1.0"
