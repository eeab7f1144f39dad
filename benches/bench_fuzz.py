"""Fuzzing `nudge check` at scale: grammar-derived rule files, then mutated shipped files.

The tests run 2,000 grammar-derived files (tests/dsl/test_dsl_grammar_fuzz.py) and 5,000
mutations (tests/dsl/test_dsl_fuzz.py); this runs as many as asked. Each file is checked in
this process the way `nudge check` does it (load, check, lint), then every diagnostic is
drawn as text and as JSON (which must read back), and a file that checks clean is compiled
and its agents evaluate a batch of random values. Anything that raises is a crash: it is
printed with the seed and index that remake the file, and the exit status is 1.

Run:  nice -n 10 python benches/bench_fuzz.py  [--count 100000] [--mutations 10000]
      [--seed 0]
Files are written only in a temporary folder, removed at the end.
"""

from __future__ import annotations

import argparse
import json
import random
import re
import shutil
import sys
import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "dsl"))
from grammar_gen import GrammarFiles  # noqa: E402

from nudge.dsl import check_paths, compile_program  # noqa: E402
from nudge.rules import rules_dir  # noqa: E402

TOKEN = re.compile(r"\s+|[A-Za-z_]\w*|[+-]?\d+(?:\.\d*)?|\"[^\"\n]*\"|#[^\n]*|.", re.S)


def check_one(path: Path, roots: list[Path]) -> tuple[set[str], bool]:
    """The codes `nudge check` reports for one file, and whether it reached the compiler.
    Raises whatever the checker raises: the caller counts that as a crash."""
    result = check_paths([path], roots=roots)
    source = result.sources.get(path)
    for diagnostic in result.diagnostics:
        diagnostic.render(result.sources.get(diagnostic.span.path, source))
    payload = json.dumps([d.to_json() for d in result.diagnostics])
    if not isinstance(json.loads(payload), list):
        raise AssertionError("the JSON output is not a list")
    compiled = False
    if result.program is not None:
        network = compile_program(result.program)
        network.evaluate(_batch(result.program))
        compiled = True
    return {d.code for d in result.diagnostics}, compiled


def _batch(program) -> dict[str, object]:
    rng = np.random.default_rng(0)
    batch: dict[str, object] = {}
    for name, feature in program.features.items():
        if feature.categorical:
            batch[name] = rng.choice(list(feature.values) + [""], 32)
        else:
            lo, hi = np.clip(feature.domain, -1e300, 1e300)  # `1e999` is a valid number
            values = rng.uniform(lo / 2 - 1.0, hi / 2 + 1.0, 32) * 2
            values[::5] = np.nan
            batch[name] = values
    return batch or {"_": np.zeros(1)}


def mutate(text: str, rng: random.Random) -> bytes:
    """The mutations of test_dsl_fuzz.py: delete, duplicate, swap, replace tokens, or insert
    a few random bytes; then UTF-8 or Latin-1."""
    tokens = TOKEN.findall(text)
    for _ in range(rng.randint(1, 4)):
        if not tokens:
            break
        i = rng.randrange(len(tokens))
        kind = rng.choice(["delete", "duplicate", "swap", "replace", "bytes"])
        if kind == "delete":
            del tokens[i]
        elif kind == "duplicate":
            tokens.insert(i, tokens[i])
        elif kind == "swap":
            j = rng.randrange(len(tokens))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif kind == "replace":
            tokens[i] = rng.choice(tokens)
        else:
            tokens.insert(i, bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
                          .decode("latin-1"))
    return "".join(tokens).encode(rng.choice(["utf-8", "latin-1"]), errors="replace")


class Tally:
    """Counts for one kind of input, and the crashes with what remakes them."""

    def __init__(self, label: str):
        self.label = label
        self.tried = self.parsed = self.valid = self.diagnosed = self.compiled = 0
        self.codes: Counter[str] = Counter()
        self.crashes: list[str] = []
        self.seconds = 0.0

    def add(self, codes: set[str], compiled: bool) -> None:
        self.tried += 1
        self.parsed += "E001" not in codes and "E002" not in codes
        self.valid += not any(c.startswith("E") for c in codes)
        self.diagnosed += bool(codes)
        self.compiled += compiled
        self.codes.update(codes)

    def report(self) -> None:
        rate = self.tried / self.seconds if self.seconds else 0.0
        print(f"{self.label}: {self.tried:,} inputs in {self.seconds:.1f} s "
              f"({rate:,.0f} inputs/s)")
        if not self.tried:
            return
        for what, n in (("parsed (no E001/E002)", self.parsed),
                        ("valid (no error; linted and compiled)", self.valid),
                        ("gave diagnostics", self.diagnosed)):
            print(f"  {what:40s} {n:8,}  ({100.0 * n / self.tried:.1f} %)")
        print(f"  {'crashes':40s} {len(self.crashes):8,}")
        warnings = sorted(c for c in self.codes if c.startswith("W"))
        print(f"  codes seen: {len(self.codes)} of {len(_codes())} "
              f"(warnings: {', '.join(f'{c} x{self.codes[c]:,}' for c in warnings)})")
        for crash in self.crashes[:5]:
            print(crash)


def _codes() -> dict[str, str]:
    from nudge.dsl import CODES

    return CODES


def run_one(tally: Tally, path: Path, payload: bytes, roots: list[Path], remake: str) -> None:
    path.write_bytes(payload)
    try:
        codes, compiled = check_one(path, roots)
    except Exception:  # noqa: BLE001 - every escaping exception is what this looks for
        text = payload.decode("utf-8", errors="replace")
        tally.crashes.append(f"CRASH ({remake}):\n{traceback.format_exc()}\n--- input "
                             f"(first 2000 characters) ---\n{text[:2000]}")
        return
    tally.add(codes, compiled)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100_000, help="grammar-derived files")
    parser.add_argument("--mutations", type=int, default=10_000,
                        help="mutated shipped files (0 for none)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="nudge-bench-fuzz-"))
    try:
        sources = {p.name: p.read_text() for p in sorted(rules_dir().glob("*.nudge"))}
        for name, text in sources.items():  # so that mutants' `use` finds its files
            (work / name).write_text(text)
        roots = [rules_dir()]  # as `nudge check` gives them
        grammar = Tally("grammar-derived files")
        files = GrammarFiles()
        start = time.perf_counter()
        for i in range(args.count):
            rng = random.Random(args.seed * 1_000_003 + i)
            run_one(grammar, work / "generated.nudge", files.file(rng).encode(), roots,
                    f"--seed {args.seed}, file {i}")
            if (i + 1) % 10_000 == 0:
                print(f"  ... {i + 1:,} grammar-derived files, "
                      f"{time.perf_counter() - start:.0f} s", flush=True)
        grammar.seconds = time.perf_counter() - start
        mutated = Tally("mutated shipped files")
        names = sorted(sources)
        start = time.perf_counter()
        for i in range(args.mutations):
            rng = random.Random(args.seed * 1_000_003 + i + 7)
            name = rng.choice(names)
            run_one(mutated, work / f"mutant_{name}", mutate(sources[name], rng), roots,
                    f"--seed {args.seed}, mutant {i} of {name}")
            (work / f"mutant_{name}").unlink(missing_ok=True)
        mutated.seconds = time.perf_counter() - start
    finally:
        shutil.rmtree(work, ignore_errors=True)
    grammar.report()
    mutated.report()
    crashes = len(grammar.crashes) + len(mutated.crashes)
    print(f"crashes: {crashes}")
    return 1 if crashes else 0


if __name__ == "__main__":
    sys.exit(main())
