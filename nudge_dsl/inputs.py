"""E126: a feature that a rule reads but nothing provides.

The runtime gives a rule only the values someone writes: preprocessing's features, the
blackboard values of the voting machinery, what sensor agents publish, and the rule files'
own computed and `rate of` features. A rule that reads anything else is silently 0 for ever,
so it is an error. This layer knows nothing of robots: the runtime's list comes in as
`Provided` (`check_paths(..., provided=...)`); without one the check does not run.
"""

from __future__ import annotations

import difflib
import stat
from dataclasses import dataclass
from pathlib import Path

from . import ast
from .diagnostics import Note, NudgeError
from .loader import MAX_BYTES
from .parser import parse_text


@dataclass(frozen=True, slots=True)
class Provided:
    """What the runtime writes for rules to read, besides what the rule files define."""

    preprocessing: tuple[str, ...]
    blackboard: tuple[str, ...] = ()


def provided_by_files(ctx) -> tuple[list[str], list[str]]:
    """(computed features, sensor outputs) of the checked files, and the sensor outputs of
    the other rule files beside them: a file checked alone (`nudge check rules/width.nudge`)
    runs in its folder, whose sensor agents (`confusion`) publish what it reads."""
    computed = [d.name.text for f in ctx.loaded.files for d in f.of_type(ast.FeatureDecl)
                if d.definition is not None]
    published = [name for rule_file in ctx.loaded.files for name in _sensor_outputs(rule_file)]
    loaded = {ctx.loaded.resolve(Path(f.path)) for f in ctx.loaded.files}
    for folder in {path.parent for path in loaded}:
        for sibling in sorted(folder.glob("*.nudge")):
            try:  # only what the loader would read: regular files of a sane size
                info = sibling.stat()
                if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_BYTES \
                        or sibling.resolve() in loaded:
                    continue
                rule_file = parse_text(sibling.read_text(encoding="utf-8"), sibling)
            except (NudgeError, OSError, RuntimeError, UnicodeDecodeError, RecursionError):
                continue  # a broken sibling (a symlink loop, say) is its own check's business
            published.extend(_sensor_outputs(rule_file))
    return computed, published


def _sensor_outputs(rule_file: ast.RuleFile) -> list[str]:
    names = []
    for agent in rule_file.of_type(ast.AgentDecl):
        if agent.kind != "sensor":
            continue
        given = [s.value for s in agent.settings if s.key.text == "publishes"
                 and isinstance(s.value, ast.Name)]
        names.append(given[0].text if given else agent.name.text)
    return names


def check_inputs(ctx, provided: Provided) -> None:
    computed, published = provided_by_files(ctx)
    have = set(provided.preprocessing) | set(provided.blackboard) | set(computed) | set(
        published)
    decls = {d.name.text: d for f in ctx.loaded.files for d in f.of_type(ast.FeatureDecl)}

    def supplied(name: str, seen: frozenset = frozenset()) -> bool:
        decl = decls.get(name)
        if name in have or decl is None or name in seen:
            return name in have or decl is None  # undefined ones are E101 already
        return decl.rate_of is not None and supplied(decl.rate_of.text, seen | {name})

    readers: dict[str, ast.Span] = {}
    for rule_file in ctx.loaded.files:
        for agent in rule_file.of_type(ast.AgentDecl):
            for rule in agent.rules:
                names = [t.feature for t in ast.walk_tests(rule.condition)]
                if isinstance(rule.action, ast.Change) and rule.action.per_feature is not None:
                    names.append(rule.action.per_feature)
                for name in names:
                    readers.setdefault(name.text, name.span)
    everything = sorted(have)
    for name, read_at in readers.items():
        if supplied(name):
            continue
        decl = decls[name]
        close = difflib.get_close_matches(name, everything, n=1)
        notes = [Note(f"'{name}' is read here", read_at),
                 Note(f"preprocessing provides: {', '.join(provided.preprocessing)}")]
        blackboard = [*provided.blackboard, *published]
        if blackboard:
            notes.append(Note(f"blackboard values: {', '.join(blackboard)}"))
        if computed:
            notes.append(Note(f"computed in the rule files: {', '.join(computed)}"))
        ctx.error("E126", f"nothing provides feature '{name}': no preprocessing, blackboard "
                  "writer or rule file writes it, so every rule that reads it would never "
                  "fire", decl.name.span,
                  help=(f"did you mean '{close[0]}'?" if close else
                        "define it from the geometry ('= ...'), publish it from a sensor agent, "
                        "or read a provided feature"), notes=tuple(notes))
