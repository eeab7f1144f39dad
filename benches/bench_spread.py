"""Retired: the gesture spread is now `nudge bench perception` (a population of operators,
a train/test split, and the disturbance protocols). This wrapper runs it with the old
options' meaning: `--cases N` performances of each gesture, `--seed S`.

Run:  python benches/bench_spread.py [--cases 4] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys

from nudge.cli import main as nudge


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=4, help="performances of each gesture")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    return nudge(["bench", "perception", "--trials", str(args.cases), "--laps", "0",
                  "--seed", str(args.seed)])


if __name__ == "__main__":
    sys.exit(main())
