"""`nudge examples [--copy DIR]`: the example scripts installed with the package.

A wheel install has no checkout to `cd` into, so the examples travel as package data;
this lists them (name, what each does, where they are) or copies them somewhere to edit.
Exit codes: 0 done, 2 the copy would overwrite a file or cannot be written.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

HELP = "list the example impulse scripts installed with nudge, or copy them (--copy DIR)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--copy", type=Path, metavar="DIR", default=None,
                        help="copy every example (and gestures/) into DIR, which may exist")
    parser.add_argument("--force", action="store_true",
                        help="with --copy: overwrite files of the same name in DIR")
    parser.add_argument("--path", action="store_true",
                        help="print only the folder the examples are installed in")


def scripts(folder: Path) -> list[Path]:
    """Every example script under `folder`, top level first, sorted (deterministic)."""
    top = sorted(folder.glob("*.yaml"))
    return top + sorted(p for p in folder.rglob("*.yaml") if p.parent != folder)


def summary(path: Path) -> str:
    """What a script is for: its `description:`, else its first comment line."""
    import yaml

    text = path.read_text(encoding="utf-8")
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        data = None
    if isinstance(data, dict) and isinstance(data.get("description"), str):
        return " ".join(data["description"].split())
    for line in text.splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
    return ""


def run(args: argparse.Namespace) -> int:
    from nudge.examples import examples_dir

    folder = examples_dir()
    found = scripts(folder)
    if args.path:
        print(folder)
        return 0
    if args.copy is None:
        width = max((len(str(p.relative_to(folder))) for p in found), default=0)
        for path in found:
            print(f"{str(path.relative_to(folder)):<{width}}  {summary(path)}")
        print(f"\n{len(found)} scripts in {folder}; run one with "
              f"`nudge sim {folder / 'figure6.yaml'}`, or copy them with "
              "`nudge examples --copy DIR`", file=sys.stderr)
        return 0
    targets = [(path, args.copy / path.relative_to(folder)) for path in found]
    clashes = [str(t) for _, t in targets if t.exists() and not args.force]
    if clashes:
        more = f" (and {len(clashes) - 1} more)" if len(clashes) > 1 else ""
        print(f"nudge examples: {clashes[0]} exists{more}; choose another folder, or --force "
              "to overwrite", file=sys.stderr)
        return 2
    try:
        for source, target in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, target)
    except OSError as error:
        print(f"nudge examples: {error.filename or args.copy}: {error.strerror or error}",
              file=sys.stderr)
        return 2
    print(f"copied {len(targets)} scripts to {args.copy}; run one with "
          f"`nudge sim {args.copy / 'figure6.yaml'} --out runs/figure6`")
    return 0
