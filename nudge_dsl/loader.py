"""Reading rule files from disk and following their `use` statements.

Paths given by the user (files or folders) are expanded to `*.nudge` files; each file is read
and parsed once however many files use it. A file sees the definitions of the files it uses,
transitively, and its own; `scopes` records that so that the checker can report a name that
a file uses without including its definition. Cycles and missing includes are diagnostics at
the `use` statement, never exceptions.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from . import ast
from .diagnostics import Diagnostic, point_span
from .parser import parse_recovering


@dataclass(slots=True)
class Loaded:
    files: list[ast.RuleFile] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    uses: dict[Path, list[Path]] = field(default_factory=dict)  # resolved path -> resolved
    sources: dict[Path, str] = field(default_factory=dict)  # display path -> text
    # where an unknown unit was read past: (line, column) of the word, by display path
    unknown_units: dict[Path, set[tuple[int, int]]] = field(default_factory=dict)
    _scopes: dict[Path, set[Path]] = field(default_factory=dict)  # asked for every name
    _resolved: dict[Path, Path] = field(default_factory=dict)  # files and folders
    unsaved: bool = False  # some text came from an overlay (an editor's buffer), not a file

    def resolve(self, path: Path) -> Path:
        """`path.resolve()`, once per path and load: the loader, the scopes and the checker
        each ask it of every file. A resolve reads every folder of the path (a dozen system
        calls and 20 us here), so a file that is no symbolic link is its folder's resolution,
        made once per folder, and its name: one system call. Not a path with `..` in it,
        which resolves as text past a name that may be no folder (or missing), where the
        system would not go: that one is resolved in full."""
        cached = self._resolved.get(path)
        if cached is None:
            if not _plain(path) or os.path.islink(path):
                cached = path.resolve()
            else:
                folder = path.parent
                resolved_folder = self._resolved.get(folder)
                if resolved_folder is None:
                    resolved_folder = self._resolved[folder] = folder.resolve()
                cached = resolved_folder / path.name
            self._resolved[path] = cached
        return cached

    def unit_was_unknown(self, span: ast.Span) -> bool:
        """Whether a bare number at `span` had a unit that was reported as unknown."""
        words = self.unknown_units.get(span.path, ())
        return any((span.end_line, span.end_column + gap) in words for gap in range(1, 8))

    def scope(self, path: Path) -> set[Path]:
        """The resolved files whose definitions `path` can see (itself included)."""
        cached = self._scopes.get(path)
        if cached is None:
            cached = self._scopes[path] = self._scope(path)
        return cached

    def _scope(self, path: Path) -> set[Path]:
        seen: set[Path] = set()
        stack = [self.resolve(path)]
        while stack:
            current = stack.pop()
            if current in seen:
                continue
            seen.add(current)
            stack.extend(self.uses.get(current, ()))
        return seen


def _plain(path: Path) -> bool:
    """No `.` or `..` in the path, nor an empty name: a file name in a folder."""
    return path.name not in ("", ".", "..") and ".." not in path.parts


def _key(path: Path) -> Path:
    """How an editor's buffer is looked up: the absolute path with '..' folded."""
    return Path(os.path.abspath(path))


MAX_BYTES = 1_000_000  # a rule file larger than this is refused, not parsed for minutes


def expand(paths: Iterable[Path], overlay: dict[Path, str] | None = None) -> list[Path]:
    """Files as given, folders as their `*.nudge` files (recursively, sorted, without
    following symbolic links to folders, so a link loop cannot trap the walk)."""
    out: list[Path] = []
    for path in paths:
        if path.is_dir():
            # in the order of the files' `Path`s, sorted as strings (by their parts below
            # `path`, as a `Path` compares): 10,000 `Path` comparisons cost 60 ms
            found = []
            for folder, subfolders, names in os.walk(path):
                subfolders.sort()
                below = os.path.relpath(folder, path)
                parts = () if below == "." else tuple(below.split(os.sep))
                found.extend(((*parts, n), folder, n) for n in names if n.endswith(".nudge"))
            found.sort()
            out.extend(Path(folder, name) for _, folder, name in found)
        elif os.path.lexists(path) or (overlay and _key(path) in overlay):
            out.append(path)
        else:
            raise FileNotFoundError(f"{path}: no such file or folder")
    return out


def _short(text: str, most: int = 100) -> str:
    """A name as a diagnostic shows it: a long one cut in the middle."""
    return text if len(text) <= most else f"{text[:most // 2]}...{text[-most // 2:]}"


def roots_of(paths: Iterable[Path]) -> list[Path]:
    """The folders the given paths name: a folder itself, a file's own folder."""
    out = []
    for path in paths:
        folder = path if path.is_dir() else path.parent
        try:
            out.append(folder.resolve())
        except (OSError, RuntimeError):
            continue
    return out


def load(paths: Iterable[Path], *, roots: Iterable[Path] = (),
         overlay: dict[Path, str] | None = None) -> Loaded:
    """Every file and what it uses. `use` may reach only into the folders the paths name
    and `roots` (a rule file must not be a way to read any file on the machine).
    `overlay`: text by resolved path that stands for the file on disk (an editor's buffer)."""
    paths = list(paths)
    loaded = Loaded()
    done: dict[Path, ast.RuleFile | None] = {}
    allowed = [*roots_of(paths), *(Path(r).resolve() for r in roots)]
    overlay = overlay or {}
    targets: dict[tuple[Path, str], tuple[Path, Path, bool]] = {}
    for path in expand(paths, overlay):
        _load_one(path, loaded, done, stack=[], allowed=allowed, overlay=overlay,
                  targets=targets)
    return loaded


def _unreadable(path: Path) -> str | None:
    """Why `path` is not a rule file that can be read, or None: only regular files of a
    sane size (a FIFO would block the checker for ever, a link loop has no file)."""
    try:
        info = path.stat()
    except RuntimeError:
        return "a symbolic link loop"
    except OSError as error:
        if error.errno == errno.ELOOP:
            return "a symbolic link loop"
        return f"cannot read: {error.strerror}"
    if not stat.S_ISREG(info.st_mode):
        return "not a regular file (a folder, pipe or device)"
    if info.st_size > MAX_BYTES:
        return (f"too large to check ({info.st_size / 1e6:.1f} MB; rule files are at most "
                f"{MAX_BYTES / 1e6:g} MB)")
    return None


def _use_target(path: Path, target: str, allowed: list[Path],
                targets: dict[tuple[Path, str], tuple[Path, Path, bool]], loaded: Loaded
                ) -> tuple[Path, Path, bool]:
    """What `use "target"` in `path` names: (the path as written, resolved, inside the
    allowed folders). Once per folder and target: a large network's every file uses the
    same few."""
    memo_key = (path.parent, target)
    found = targets.get(memo_key)
    if found is None:
        written = path.parent / target
        try:
            resolved = loaded.resolve(written)
        except (OSError, RuntimeError):
            resolved = written.absolute()
        inside = any(resolved.is_relative_to(root) for root in allowed)
        found = targets[memo_key] = (written, resolved, inside)
    return found


def _load_one(path: Path, loaded: Loaded, done: dict, stack: list[Path], *,
              allowed: list[Path], overlay: dict[Path, str],
              targets: dict[tuple[Path, str], tuple[Path, Path, bool]]) -> None:
    in_memory = overlay.get(_key(path)) if overlay else None
    if in_memory is not None:
        loaded.unsaved = True
    problem = None if in_memory is not None else _unreadable(path)
    if problem is not None:
        loaded.diagnostics.append(Diagnostic("E003" if "cannot read" not in problem
                                             else "E002", problem, point_span(path, 1, 1)))
        return
    key = loaded.resolve(path)
    if key in done:
        return
    done[key] = None
    try:
        text = in_memory if in_memory is not None else path.read_bytes().decode("utf-8")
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
    rule_file, problems, unknown = parse_recovering(text, path, keep=in_memory is None)
    loaded.diagnostics.extend(problems)
    if unknown:
        loaded.unknown_units[path] = unknown
    if rule_file is None:
        return
    done[key] = rule_file
    loaded.uses[key] = []
    for use in rule_file.of_type(ast.Use):
        target, target_key, inside = _use_target(path, use.target, allowed, targets, loaded)
        if not inside:
            loaded.diagnostics.append(Diagnostic(
                "E124", f"'{_short(use.target)}' is outside the folders being checked; a rule file "
                "may use files in its own folder tree (or the shipped rules), nothing else",
                use.span))
            continue
        chain = [*stack, key]
        if target_key in chain:
            cycle = " -> ".join(p.name for p in chain[chain.index(target_key):]) + (
                f" -> {target.name}"
            )
            loaded.diagnostics.append(Diagnostic("E111", f"include cycle: {cycle}", use.span))
            continue
        if done.get(target_key) is not None and _plain(target):
            # read and parsed already: only the edge is new (not through `..`, which
            # resolves as text where the system may find no file: asked below)
            loaded.uses[key].append(target_key)
            continue
        try:
            found = _key(target) in overlay or target.is_file()
        except OSError:  # a name too long for the file system, say
            found = False
        if not found:
            loaded.diagnostics.append(Diagnostic(
                "E112", f"cannot find '{_short(use.target)}' (looked at {_short(str(target))})",
                use.span))
            continue
        loaded.uses[key].append(target_key)
        _load_one(target, loaded, done, chain, allowed=allowed, overlay=overlay,
                  targets=targets)
    # After its includes, so that a definition repeated here is the one reported twice.
    loaded.files.append(rule_file)
