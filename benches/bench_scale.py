"""How the network scales with its number of agents: load and compile, one impulse, a batch.

Networks of N agents are made from the shipped rules: the shipped agents, then copies of
the shipped shape and parameter agents under new names (`rectangle_17`, voting for the
same family), five rules each on average, as a large deployment of similar agents would be.
For each N the bench times, best of `--repeat`:

- load and compile: `load_program` (parse and check every file) twice, the first time with
  no kept syntax trees (the bench uses a cache folder of its own, made empty; the first load
  also stores them), the second as a later run would, reading them back (`parse_cache`);
  then `compile_program` and the network's flattening for one impulse (`impulse_evaluator`);
- one impulse: `CompiledNetwork.evaluate_impulse`, every agent at once as arrays; and, as
  its baseline in the same run, every agent's own `evaluate_one` in turn (what the agents'
  shells do between them when an impulse is posted);
- a batch: `CompiledNetwork.evaluate` on `--batch` impulses (chunked).

The other baseline, timed in the same run, is the shipped network (10 agents): the ratios
say how the cost grows with N, whatever the machine's load.

Run:  python benches/bench_scale.py [--sizes 10 100 1000] [--batch 1000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import gc
import math
import os
import re
import shutil
import tempfile
import time
from pathlib import Path

from bench_dsl import best_of, sample

from nudge.dsl import compile_program, load_program
from nudge.dsl.parser import parse_text
from nudge.rules import rules_dir

COPIED = ("rectangle", "triangle", "cross", "pick", "width", "height", "thick")  # (no family)


def make_rules(folder: Path, agents: int, distinct: bool = False) -> int:
    """The shipped rules plus copies of their agents up to `agents` in all; returns the
    number of agents. `distinct`: every copy's confidence amounts are moved a little (by
    1e-8 times its number), so that no two agents have the same structure and nothing is
    shared between copies but the sets their tests read."""
    for path in rules_dir().glob("*.nudge"):
        shutil.copy(path, folder / path.name)
    texts = {name: (rules_dir() / f"{name}.nudge").read_text() for name in COPIED}
    have = 10
    copy = 0
    while have < agents:
        name = COPIED[copy % len(COPIED)]
        number = copy // len(COPIED) + 1
        text = re.sub(rf"\bagent {name}\b", f"agent {name}_{number}", texts[name])
        if distinct:
            text = re.sub(r"\b(excite|inhibit|dampen) (\d+(?:\.\d+)?)\b", lambda m, k=copy:
                          f"{m.group(1)} {float(m.group(2)) - (k + 1) * 1e-8:.10f}", text)
        if name not in ("width", "height", "thick"):  # a copy votes for its original family
            text = text.replace("    half_life:", f"    votes_for: {name}\n    half_life:", 1)
        (folder / f"{name}_{number}.nudge").write_text(text)
        have += 1
        copy += 1
    return have


def measure(size: int, batch: int, repeat: int, distinct: bool = False) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="nudge-scale-") as name:
        folder = Path(name)
        make_rules(folder, size, distinct)
        start = time.perf_counter()
        program = load_program([folder], roots=[rules_dir()])
        first = time.perf_counter() - start
        parse_text.cache_clear()  # the second load reads the kept trees, as a second run would
        del program  # and has the memory to itself, as a second run would
        gc.collect()
        start = time.perf_counter()
        program = load_program([folder], roots=[rules_dir()])
        loaded = time.perf_counter()
        network = compile_program(program)
        network.impulse_evaluator()
        compiled = time.perf_counter()
    rules = sum(len(a.rules) for a in program.agents.values())
    impulses = sample(program, max(batch, 1))
    one = {k: (str(v[0]) if v.dtype.kind in "US" else float(v[0])) for k, v in impulses.items()}

    def every_agent_once() -> None:
        for agent in network.agents.values():
            agent.evaluate_one(one)

    t_agents = best_of(repeat, every_agent_once)
    t_one = best_of(max(repeat, 20), network.evaluate_impulse, one)
    t_batch = math.nan
    if batch:
        network.evaluate(impulses)  # build the one batch function first
        t_batch = best_of(repeat, network.evaluate, impulses)
    return {"agents": len(program.agents), "rules": rules, "first": first, "load": loaded - start,
            "compile": compiled - loaded, "one": t_one, "agents_one": t_agents,
            "batch": t_batch}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000])
    parser.add_argument("--batch", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--distinct", action="store_true",
                        help="copies that share no structure (see make_rules); no batch, "
                        "whose one function for 10,000 distinct agents takes long to build")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="nudge-scale-cache-") as cache:
        os.environ["NUDGE_CACHE_DIR"] = cache  # no kept trees from earlier runs
        load_program([rules_dir()])  # build the parser once, outside every figure
        table(args)


def table(args: argparse.Namespace) -> None:
    if args.distinct:
        args.batch = 0
    base = measure(10, args.batch, args.repeat)
    print("| agents | rules | first load | load again | compile "
          "| one impulse (agent by agent; ratio) "
          f"| {f'{args.batch:,}-impulse batch' if args.batch else 'batch (not run)'} "
          "| ratios to 10 agents (load+compile, one, batch) |")
    print("|---|---|---|---|---|---|---|---|")
    for size in args.sizes:
        row = base if size == 10 else measure(size, args.batch, args.repeat, args.distinct)
        setup, base_setup = row["load"] + row["compile"], base["load"] + base["compile"]
        print(f"| {row['agents']:,} | {row['rules']:,} | {row['first']:.2f} s | "
              f"{row['load']:.2f} s | "
              f"{row['compile']:.2f} s | {row['one'] * 1e3:.3f} ms "
              f"({row['agents_one'] * 1e3:.2f} ms; {row['one'] / row['agents_one']:.3f}) | "
              f"{row['batch'] * 1e3:.0f} ms | {setup / base_setup:.0f}x, "
              f"{row['one'] / base['one']:.1f}x, {row['batch'] / base['batch']:.0f}x |"
              .replace("nan ms", "-").replace("nanx", "-"), flush=True)


if __name__ == "__main__":
    main()
