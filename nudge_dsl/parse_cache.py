"""Syntax trees kept between runs, keyed by the file's text: lark's parse and the tree's
conversion to `ast` nodes are most of a load (about 10 ms a file here), unpickling a kept
tree about a fifth of that. The trees live beside the built parser in the user's cache
folder (`~/.cache/nudge/parsed/`, or under `$XDG_CACHE_HOME` or `$NUDGE_CACHE_DIR`), which
may be deleted at any time; `NUDGE_PARSE_CACHE=0` turns the cache off.

A tree is kept only for a file that parsed without error, under a key made of the file's
text and of everything that decides its tree (the grammar, the parser's and the syntax
nodes' code, lark's and Python's versions), so that a change to any of them is a miss, never
a stale tree. The file's path is not in the key: a tree is stored without it and given the
path it is loaded for, so copies of a file under other names share one entry. Anything
unreadable, corrupt or unwritable is a miss: the file is then parsed as if there were no
cache, and nothing is lost.
"""

from __future__ import annotations

import hashlib
import importlib.util
import io
import os
import pickle
import sys
from functools import cache
from importlib.resources import files
from pathlib import Path

from . import ast

FOLDER = "parsed"


def cache_base() -> Path:
    """The user's cache folder for nudge (built parser, kept trees); `NUDGE_CACHE_DIR` names
    another (the tests use a fresh one)."""
    if os.environ.get("NUDGE_CACHE_DIR"):
        return Path(os.environ["NUDGE_CACHE_DIR"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "nudge"


def enabled() -> bool:
    return os.environ.get("NUDGE_PARSE_CACHE", "1") != "0"


@cache
def _code_digest() -> bytes:
    """What a tree depends on besides the text: the grammar and the code that builds trees."""
    digest = hashlib.sha256()
    package = files(__package__)
    for name in ("nudge.lark", "parser.py", "lark_syntax.py", "ast.py", "parse_cache.py"):
        digest.update(package.joinpath(name).read_bytes())
    # lark's version, read from its package without importing it (a kept tree needs no lark)
    lark_init = importlib.util.find_spec("lark").origin
    digest.update(Path(lark_init).read_bytes() if lark_init else b"no lark")
    digest.update(f"python {sys.version}".encode())
    return digest.digest()


def _entry(text: str) -> str:
    """The entry's file name: a string, joined by `os.path` (as `Path`s, the joins were
    three quarters of the cost of a lookup, which a load makes for every file)."""
    key = hashlib.sha256(_code_digest() + text.encode("utf-8")).hexdigest()
    return os.path.join(cache_base(), FOLDER, key[:2], f"{key[2:]}.pickle")


class _Unpickler(pickle.Unpickler):
    """Unpickles syntax nodes only, and gives every path in the tree (there is one: the
    file's own, in every span) as `path`. A tree is pickled plainly, so its path is stored
    once and rebuilt by one call of its class: that call is the one answered here, so the
    pickling itself stays in C (a `persistent_id` hook would be a Python call per node).

    Only the node classes themselves are found, by their plain names: a dotted name would be
    looked up attribute by attribute (`ast.dataclasses.inspect.os.system`), so anything
    reachable from the module could be called."""

    def __init__(self, file: io.BytesIO, path: Path) -> None:
        super().__init__(file)
        # a function that does not hold the unpickler: the memo holds what `find_class`
        # returns, and a bound method would make the unpickler, its memo and the whole tree
        # a reference cycle that only the collector frees (never, once frozen: gc_pause.py)
        self._the_path = lambda *_parts: path

    def find_class(self, module: str, name: str):
        if module == ast.__name__ and name in ast.NODE_CLASSES:
            return ast.NODE_CLASSES[name]
        if module == "pathlib" and name in ("PosixPath", "WindowsPath"):
            return self._the_path
        raise pickle.UnpicklingError(f"{module}.{name} is not part of a syntax tree")


def write_whole(entry: Path, data: bytes) -> None:
    """Write a cache entry so that it is whole or absent, even with several runs at once;
    raises OSError (the caller's miss) when the folder is not writable."""
    entry.parent.mkdir(parents=True, exist_ok=True)
    partial = entry.with_suffix(f".partial-{os.getpid()}")
    partial.write_bytes(data)
    os.replace(partial, entry)


def load(text: str, path: Path) -> ast.RuleFile | None:
    """The kept tree of this text, given `path`; None if there is none (or it is unusable)."""
    if not enabled():
        return None
    try:
        with open(_entry(text), "rb") as kept:
            data = kept.read()
        tree = _Unpickler(io.BytesIO(data), path).load()
    except Exception:  # noqa: BLE001 - a missing, corrupt or foreign entry is only a miss
        return None
    return tree if isinstance(tree, ast.RuleFile) and tree.text == text else None


def store(tree: ast.RuleFile) -> None:
    """Keep a tree that parsed; silently nothing if the cache folder is not writable."""
    if not enabled():
        return
    try:
        data = pickle.dumps(tree, protocol=pickle.HIGHEST_PROTOCOL)
        write_whole(Path(_entry(tree.text)), data)
    except (OSError, pickle.PicklingError, RecursionError):
        return
