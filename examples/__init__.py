"""The shipped impulse scripts (`*.yaml`, and `gestures/*.yaml`), installed as package data.

Like `nudge.rules`, no code beyond the helper that finds them: `nudge examples` lists or
copies them, so that an installed package can run its own examples without a checkout.
"""

from importlib.resources import files
from pathlib import Path

__all__ = ["examples_dir"]


def examples_dir() -> Path:
    """The folder of the shipped example scripts, wherever the package is installed."""
    return Path(str(files(__name__)))
