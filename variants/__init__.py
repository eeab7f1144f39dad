"""Named variants of the rule files, installed as package data, for comparison.

`paper` is the rule set as first written from the report (before it was tuned on the
perception benchmark's operator population): `nudge bench perception --variant paper`.
"""

from importlib.resources import files
from pathlib import Path

__all__ = ["variant_dir", "variant_names"]


def variant_names() -> list[str]:
    root = Path(str(files(__name__)))
    return sorted(p.name for p in root.iterdir() if p.is_dir() and any(p.glob("*.nudge")))


def variant_dir(name: str) -> Path:
    """The folder of a named variant; ValueError naming the ones there are."""
    folder = Path(str(files(__name__))) / name
    if not any(folder.glob("*.nudge")):
        raise ValueError(f"no rule variant '{name}'; there are: {', '.join(variant_names())}")
    return folder
