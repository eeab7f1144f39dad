"""Reading rule files from disk and following their `use` statements.

Paths given by the user (files or folders) are expanded to `*.nudge` files; each file is read
and parsed once however many files use it. A file sees the definitions of the files it uses,
transitively, and its own; `scopes` records that so that the checker can report a name that
a file uses without including its definition. Cycles and missing includes are diagnostics at
the `use` statement, never exceptions.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from . import ast
from .diagnostics import Diagnostic, NudgeError, point_span
from .parser import parse_text


@dataclass(slots=True)
class Loaded:
    files: list[ast.RuleFile] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    uses: dict[Path, list[Path]] = field(default_factory=dict)  # resolved path -> resolved
    sources: dict[Path, str] = field(default_factory=dict)  # display path -> text
    _scopes: dict[Path, set[Path]] = field(default_factory=dict)  # asked for every name

    def scope(self, path: Path) -> set[Path]:
        """The resolved files whose definitions `path` can see (itself included)."""
        cached = self._scopes.get(path)
        if cached is None:
            cached = self._scopes[path] = self._scope(path)
        return cached

    def _scope(self, path: Path) -> set[Path]:
        seen: set[Path] = set()
        stack = [path.resolve()]
        while stack:
            current = stack.pop()
            if current in seen:
                continue
            seen.add(current)
            stack.extend(self.uses.get(current, ()))
        return seen


def expand(paths: Iterable[Path]) -> list[Path]:
    """Files as given, folders as their `*.nudge` files (recursively, sorted)."""
    out: list[Path] = []
    for path in paths:
        if path.is_dir():
            out.extend(sorted(path.rglob("*.nudge")))
        elif path.exists():
            out.append(path)
        else:
            raise FileNotFoundError(f"{path}: no such file or folder")
    return out


def load(paths: Iterable[Path]) -> Loaded:
    loaded = Loaded()
    done: dict[Path, ast.RuleFile | None] = {}
    for path in expand(paths):
        _load_one(path, loaded, done, stack=[])
    return loaded


def _load_one(path: Path, loaded: Loaded, done: dict, stack: list[Path]) -> None:
    key = path.resolve()
    if key in done:
        return
    done[key] = None
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as error:
        loaded.sources[path] = path.read_bytes().decode("utf-8", errors="replace")
        loaded.diagnostics.append(
            Diagnostic("E002", f"not UTF-8 text ({error.reason} at byte {error.start})",
                       point_span(path, 1, 1))
        )
        return
    except OSError as error:
        loaded.diagnostics.append(
            Diagnostic("E002", f"cannot read: {error.strerror}", point_span(path, 1, 1))
        )
        return
    loaded.sources[path] = text
    try:
        rule_file = parse_text(text, path)
    except NudgeError as error:
        loaded.diagnostics.extend(error.diagnostics)
        return
    done[key] = rule_file
    loaded.uses[key] = []
    for use in rule_file.of_type(ast.Use):
        target = path.parent / use.target
        target_key = target.resolve()
        chain = [*stack, key]
        if target_key in chain:
            cycle = " -> ".join(p.name for p in chain[chain.index(target_key):]) + (
                f" -> {target.name}"
            )
            loaded.diagnostics.append(Diagnostic("E111", f"include cycle: {cycle}", use.span))
            continue
        if not target.is_file():
            loaded.diagnostics.append(
                Diagnostic("E112", f"cannot find '{use.target}' (looked at {target})", use.span)
            )
            continue
        loaded.uses[key].append(target_key)
        _load_one(target, loaded, done, chain)
    # After its includes, so that a definition repeated here is the one reported twice.
    loaded.files.append(rule_file)
