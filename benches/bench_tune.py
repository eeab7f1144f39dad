"""`nudge tune` on 1 worker and on K: the speed-up, and that the two studies are the same.

Runs the same short study (the paper rules, the default runs per trial, no test read) once
with `--workers 1` and once with `--workers K` (default: the machine's cores), each in a
fresh folder, and prints the wall time of each, their ratio, and whether the two studies
hold the same trials. The 1-worker run is the baseline, timed in the same run.

    python benches/bench_tune.py [--trials 4] [--workers K]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import optuna
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

from nudge.lab.tuning import STUDY_FILE, STUDY_NAME


def study(out: Path) -> list[tuple]:
    loaded = optuna.load_study(study_name=STUDY_NAME,
                               storage=JournalStorage(JournalFileBackend(str(out / STUDY_FILE))))
    return [(t.params, t.values) for t in loaded.trials if t.state.name == "COMPLETE"]


def timed(out: Path, trials: int, workers: int) -> float:
    command = [sys.executable, "-m", "nudge.cli", "tune", "--variant", "paper", "--out",
               str(out), "--trials", str(trials), "--workers", str(workers),
               "--test-trials", "0"]
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        one = timed(Path(tmp) / "one", args.trials, 1)
        many = timed(Path(tmp) / "many", args.trials, args.workers)
        same = study(Path(tmp) / "one") == study(Path(tmp) / "many")
    print(f"nudge tune --variant paper, {args.trials} trials, default runs per trial")
    print(f"  1 worker:  {one:6.1f} s  ({one / args.trials:.1f} s a trial)")
    print(f"  {args.workers} workers: {many:6.1f} s  ({many / args.trials:.1f} s a trial)")
    print(f"  speed-up: {one / many:.2f}x on {args.workers} workers "
          f"(efficiency {one / many / args.workers:.0%}); same study: {same}")


if __name__ == "__main__":
    main()
