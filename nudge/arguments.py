"""Argument types shared by the commands, so that a bad value is argparse's usage error
(exit 2, naming the option) rather than a traceback from deep inside a run."""

from __future__ import annotations

import argparse


def seed(text: str) -> int:
    """A random seed: a whole number from 0 to 2**63 - 1 (what numpy's generators take)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 0 <= value < 2**63:
        raise argparse.ArgumentTypeError(f"{value} is not between 0 and 2**63 - 1")
    return value
