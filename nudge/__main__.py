"""`python -m nudge`: the same as the `nudge` command, for when no script is on PATH."""

import sys

from nudge.cli import main

sys.exit(main())
