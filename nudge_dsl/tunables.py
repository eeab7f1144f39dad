"""Numbers marked `tune [low, high]`: their values, and rule files rewritten with new ones.

A tuner moves only the digits of a marked number. The rewrite replaces those characters and
nothing else, so comments, layout, units and the ranges themselves stay as the author wrote
them, and a diff of a tuned folder against its source shows only the numbers that moved.
Values are rounded to a few digits more than the width of their range can tell apart, so the
file a tuner writes is exactly the rule set it measured.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from .model import Program, Tunable

EXTRA_DIGITS = 2  # decimals beyond the range's own order of magnitude: 0.1..0.6 -> 0.001


def decimals(tunable: Tunable) -> int:
    """How many decimals a tuned value keeps: a range 0.5 wide keeps 3, one 50 s wide 1."""
    width = tunable.high - tunable.low
    return max(0, EXTRA_DIGITS - math.floor(math.log10(width)))


def quantize(tunable: Tunable, value: float) -> float:
    """The value as it will be written: inside the range, rounded to `decimals`."""
    inside = min(max(value, tunable.low), tunable.high)
    return round(inside, decimals(tunable))


def written(tunable: Tunable, value: float) -> str:
    """A value's digits in the number's own unit, without trailing zeros: 0.35, 30, 1.25."""
    text = f"{quantize(tunable, value):.{decimals(tunable)}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def start_values(program: Program) -> dict[str, float]:
    """Every tunable number as the files write it."""
    return {t.label: t.value for t in program.tunables}


def rewrite(program: Program, values: Mapping[str, float]) -> dict[Path, str]:
    """Each rule file's text with the tunable numbers named in `values` replaced (files
    keyed by the path they were loaded from; files with nothing tuned are left out)."""
    known = {t.label: t for t in program.tunables}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise KeyError(f"not a tunable number of these rules: {', '.join(unknown)}")
    by_file: dict[Path, list[tuple[Tunable, str]]] = {}
    for label, value in values.items():
        tunable = known[label]
        by_file.setdefault(tunable.quantity.number.path, []).append(
            (tunable, written(tunable, value)))
    texts = {f.path: f.text for f in program.files}
    return {path: _replace(texts[path], edits) for path, edits in by_file.items()}


def _replace(text: str, edits: Sequence[tuple[Tunable, str]]) -> str:
    starts = [0]
    for line in text.splitlines(keepends=True):
        starts.append(starts[-1] + len(line))
    pieces, cursor = [], 0
    spans = sorted(((starts[t.quantity.number.line - 1] + t.quantity.number.column - 1,
                     starts[t.quantity.number.end_line - 1] + t.quantity.number.end_column - 1,
                     new) for t, new in edits))
    for begin, end, new in spans:
        pieces += [text[cursor:begin], new]
        cursor = end
    pieces.append(text[cursor:])
    return "".join(pieces)


def write_tuned(program: Program, values: Mapping[str, float], source: Path,
                target: Path) -> list[Path]:
    """A copy of the folder `source` in `target`, every file as it is but for the tuned
    numbers; the rule files that changed, relative to `target`."""
    source, target = Path(source).resolve(), Path(target)
    rewritten = {Path(path).resolve(): text for path, text in rewrite(program, values).items()}
    changed = []
    for path in sorted(p for p in source.rglob("*") if p.is_file()):
        relative = path.relative_to(source)
        if "__pycache__" in relative.parts or path.suffix == ".py":
            continue
        destination = target / relative
        destination.parent.mkdir(parents=True, exist_ok=True)
        new = rewritten.get(path.resolve())
        if new is None:
            destination.write_bytes(path.read_bytes())
        else:
            destination.write_text(new, encoding="utf-8")
            if new != path.read_text(encoding="utf-8"):
                changed.append(relative)
    return changed
