"""Time the kinematic plant's whole `nudge sim` loop, as the CLI runs it.

    .venv/bin/python benches/bench_kinematic.py [--repeat 3] [--idle 600]

Two runs, each through `nudge.sessions.session.run_script` with `out=` (the trace and events
streamed to disk, as `nudge sim --out DIR` does):

- figure6: examples/figure6.yaml (48 s, three nudges, noise 0.3 N);
- idle: a rectangle for `--idle` seconds (600: issue 11's ten minutes), no impulses.

"loop" is the time spent in `run_until` (the scheduler running every agent, the plant and
the recorder); "whole" is the whole `run_script` call (loading the rules, building the
network, the loop, closing the files). Best of `--repeat` each.

Issue 11 asks for the loop at 500x real time. The machine is shared and noisy and slower
than the one the issue was written on, so each figure is also given against baselines timed
in the same run: real time, and one bare `mujoco.mj_step` on the arm's model (the unit
docs/benchmarks.md uses for the arm's loop). 500x real time on the issue's machine, where
a bare step took 4.2 us, is 2.0 us per simulated millisecond, or about 0.5 bare steps.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")  # as the CLI does, before numpy is imported

import argparse  # noqa: E402
import math  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402

from nudge.sessions import session  # noqa: E402
from nudge.sessions.script import Script, load_script, parse_script  # noqa: E402
from nudge.sim.model import HOME_Q, load_model, reset_to  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIGURE6 = ROOT / "examples" / "figure6.yaml"
TARGET_RTF = 500.0  # issue 11: the loop at 500x real time
ISSUE_BARE_US = 4.2  # [us] a bare mj_step on the machine issue 11 was written on


def idle_script(duration: float) -> Script:
    """A rectangle at its defaults for `duration` seconds, noise on, no impulses."""
    return parse_script(f"description: idle\nstart: {{shape: rectangle}}\nperiod: 8\n"
                        f"duration: {duration}\nseed: 0\nnoise: 0.3\n", name="idle.yaml")


def bare_step_us(steps: int = 20_000, repeat: int = 3) -> float:
    """[us] one bare mj_step on the arm's model, best of `repeat` runs of `steps`."""
    m = load_model()
    d = mujoco.MjData(m)
    reset_to(m, d, HOME_Q)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        best = min(best, time.perf_counter() - t0)
    return best / steps * 1e6


def timed_run(script: Script, base: Path) -> tuple[float, float, float]:
    """(whole, loop, loop's processor time) seconds of one `run_script` on the kinematic
    plant. The loop is timed by wrapping `session._run_until`, the one call of `run_script`
    that runs it."""
    loop = []
    inner = session._run_until

    def timed(network, end, progress):
        t0, c0 = time.perf_counter(), time.process_time()
        inner(network, end, progress)
        loop.append((time.perf_counter() - t0, time.process_time() - c0))

    session._run_until = timed
    try:
        with tempfile.TemporaryDirectory() as folder:
            t0 = time.perf_counter()
            result = session.run_script(script, base=base, backend="kinematic",
                                       out=Path(folder) / "run")
            result.write(Path(folder) / "run")
            whole = time.perf_counter() - t0
    finally:
        session._run_until = inner
    if result.error or result.fault:
        raise SystemExit(f"{script.source}: the run stopped: {result.error or result.fault}")
    return whole, *loop[0]


def best_run(script: Script, base: Path, repeat: int) -> tuple[float, float, float]:
    runs = [timed_run(script, base) for _ in range(repeat)]
    return tuple(min(r[i] for r in runs) for i in range(3))


def report(name: str, duration: float, whole: float, loop: float, cpu: float,
           bare_us: float) -> None:
    per_ms = loop / (duration * 1e3) * 1e6  # [us] of loop per simulated millisecond
    print(f"{name}: {duration:g} s simulated")
    print(f"  loop   {loop:7.3f} s   {duration / loop:7.1f}x real time (baseline: real time; "
          f"target {TARGET_RTF:g}x)")
    print(f"  loop   {per_ms:7.2f} us per simulated ms = {per_ms / bare_us:5.2f} bare mj_step "
          f"(baseline: one bare mj_step, {bare_us:.2f} us; target "
          f"{1e3 / TARGET_RTF / ISSUE_BARE_US:.2f})")
    print(f"  loop   {cpu:7.3f} s of processor time, {duration / cpu:7.1f}x real time")
    print(f"  whole  {whole:7.3f} s   {duration / whole:7.1f}x real time (run_script, with "
          "loading the rules and writing the run)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the best counts")
    parser.add_argument("--idle", type=float, default=600.0, help="[s] of the idle run")
    args = parser.parse_args()
    bare_us = bare_step_us(repeat=args.repeat)
    print(f"bare mj_step on the arm: {bare_us:.2f} us (best of {args.repeat}); "
          f"issue 11's machine: {ISSUE_BARE_US} us, so this one is "
          f"{bare_us / ISSUE_BARE_US:.2f}x slower")
    figure6 = load_script(FIGURE6)
    report("figure6", figure6.duration, *best_run(figure6, FIGURE6.parent, args.repeat),
           bare_us)
    idle = idle_script(args.idle)
    report("idle", idle.duration, *best_run(idle, ROOT, args.repeat), bare_us)
    bare_after = bare_step_us(repeat=args.repeat)  # the load may have changed meanwhile
    print(f"bare mj_step again after the runs: {bare_after:.2f} us")


if __name__ == "__main__":
    main()
