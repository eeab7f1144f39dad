"""The rules folder a command measures (`RULES`, `--rules` or `--variant NAME`) and its
gestures, loaded with every problem reported the way `nudge check` reports it."""

from __future__ import annotations

import sys
from pathlib import Path


def print_diagnostics(error) -> None:
    """A rule-file error (`NudgeError`) on stderr, each diagnostic as `nudge check` shows it."""
    for diagnostic in error.diagnostics:
        print(diagnostic.render(error.sources.get(diagnostic.span.path)), file=sys.stderr)


class Refused(Exception):
    """A problem already printed; `code` is the exit code."""

    def __init__(self, code: int) -> None:
        super().__init__(code)
        self.code = code


def chosen_folder(command: str, rules: Path | None, variant: str | None) -> Path | None:
    """The folder given, or the named variant's; None for the shipped rules."""
    if variant is not None:
        from nudge.variants import variant_dir

        try:
            rules = variant_dir(variant)
        except ValueError as error:
            print(f"nudge {command}: {error}", file=sys.stderr)
            raise Refused(2) from None
    if rules is not None and not rules.is_dir():
        print(f"nudge {command}: {rules}: no such folder", file=sys.stderr)
        raise Refused(2)
    if rules is not None and not any(rules.rglob("*.nudge")):
        print(f"nudge {command}: {rules}: no rule files (*.nudge) in this folder",
              file=sys.stderr)
        raise Refused(2)
    return rules


def setup_and_gestures(command: str, rules: Path | None, **setup):
    """The benchmark setup of `rules` and its gestures; rule errors as diagnostics."""
    from nudge.dsl import NudgeError
    from nudge.lab import perception
    from nudge.lab.gestures import GestureError

    try:
        made = perception.make_setup(rules, **setup)
        return made, perception.gestures_of(made)
    except NudgeError as error:
        print_diagnostics(error)
        raise Refused(1) from None
    except (GestureError, ValueError) as error:
        print(f"nudge {command}: {error}", file=sys.stderr)
        raise Refused(1) from None
