"""The shipped rule files (`*.nudge`), installed as package data.

This package holds no code of its own beyond the helper that finds the files, so that a user
can point `nudge check` or `nudge sim` at exactly what the project ships.
"""

from importlib.resources import files
from pathlib import Path

__all__ = ["rules_dir"]


def rules_dir() -> Path:
    """The folder of the shipped rule files, wherever the package is installed."""
    return Path(str(files(__name__)))
