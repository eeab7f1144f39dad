"""Start-up: `nudge sim` of a 1 s kinematic script, imports included, as a user runs it.

Each figure is the best of `--repeat` fresh processes, against baselines started the same
way in the same run: the bare interpreter (`python -c pass`) and `import numpy`, the one
dependency every command needs. The issue's target is 0.5 s in all. Then the imports the
command paid for, from `python -X importtime`, largest first, and which heavy packages it
did not import (a kinematic run needs neither MuJoCo, Pinocchio nor matplotlib).

As a user's second run: the command runs once first, untimed, so that its bytecode, the
built parser and the kept syntax trees exist (a first run after an install or an edit pays
for making them); and bytecode is written even where `PYTHONDONTWRITEBYTECODE` is set, as
it is on the project's build machines, where every run would otherwise compile nudge's
modules from source (about 0.1 s).

Run:  python benches/bench_startup.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCRIPT = """\
start: {shape: rectangle, width: 0.30, height: 0.20, thickness: 0.06}
period: 8
duration: 1
backend: kinematic
"""
HEAVY = ("mujoco", "pinocchio", "matplotlib", "optuna", "ray", "scipy", "pygls", "rosbags")
TARGET = 0.5  # [s]


# a user's environment: bytecode kept between runs
ENV = {name: value for name, value in os.environ.items() if name != "PYTHONDONTWRITEBYTECODE"}


def best_wall(argv: list[str], repeat: int) -> float:
    """The fastest of `repeat` runs of a fresh process [s], after one untimed run."""
    best = float("inf")
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=ENV)
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       env=ENV)
        best = min(best, time.perf_counter() - start)
    return best


def top_imports(argv: list[str], count: int) -> list[tuple[float, str]]:
    """The slowest top-level imports [s, cumulative] of one run under -X importtime."""
    err = subprocess.run([sys.executable, "-X", "importtime", *argv], check=True,
                         capture_output=True, text=True, env=ENV).stderr
    rows = []
    for line in err.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        _, cumulative, name = line.split("|")
        if cumulative.strip().isdigit() and not name.startswith("  "):  # top-level only
            rows.append((int(cumulative) / 1e6, name.strip()))
    return sorted(rows, reverse=True)[:count]


def imported_heavy(command: list[str]) -> list[str]:
    """Which of HEAVY the command (`-m nudge ...`) imported."""
    probe = ("import runpy, sys\n"
             f"sys.argv = {['nudge', *command[2:]]!r}\n"
             "try:\n    runpy.run_module('nudge', run_name='__main__')\n"
             "except SystemExit:\n    pass\n"
             f"print(','.join(m for m in {HEAVY!r} if m in sys.modules), file=sys.stderr)\n")
    err = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True,
                         text=True, env=ENV).stderr.strip().splitlines()
    return [name for name in (err[-1].split(",") if err else []) if name]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "one.yaml"
        script.write_text(SCRIPT)
        command = ["-m", "nudge", "sim", str(script), "--out", str(Path(tmp) / "run"),
                   "--no-plot", "--quiet", "--force"]
        bare = best_wall([sys.executable, "-c", "pass"], args.repeat)
        numpy = best_wall([sys.executable, "-c", "import numpy"], args.repeat)
        sim = best_wall([sys.executable, *command], args.repeat)
        imports = top_imports(command, 8)
        heavy = imported_heavy(command)
    print(f"start-up, best of {args.repeat} fresh processes")
    print(f"  python -c pass          {bare * 1e3:7.0f} ms")
    print(f"  python -c 'import numpy' {numpy * 1e3:6.0f} ms   {numpy / bare:5.1f}x the bare "
          "interpreter")
    print(f"  nudge sim, 1 s kinematic {sim * 1e3:6.0f} ms   {sim / bare:5.1f}x the bare "
          f"interpreter, {sim / numpy:4.1f}x import numpy; target {TARGET * 1e3:.0f} ms: "
          f"{'met' if sim <= TARGET else 'NOT met'}")
    print("  slowest top-level imports (cumulative, one run):")
    for seconds, name in imports:
        print(f"    {seconds * 1e3:6.0f} ms  {name}")
    print(f"  heavy packages imported: {', '.join(heavy) or 'none'} (of {', '.join(HEAVY)})")


if __name__ == "__main__":
    main()
