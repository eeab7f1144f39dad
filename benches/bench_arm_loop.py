"""The MuJoCo `nudge sim` loop in units of a bare `mj_step` timed in the same process.

    .venv/bin/python benches/bench_arm_loop.py [--script examples/figure6.yaml] [--repeat 3]

Issue 11's target: the whole loop at most 5 bare `mj_step` calls per simulated millisecond
(50x real time), whatever the load on the other core. The machine is shared and noisy, so
nothing here is an absolute time: the bare step is timed between the runs (best of several
short bursts, on the same model, at the script's start pose), and every figure is printed as
a ratio to it. Printed:

1. the whole loop (what `nudge sim --backend mujoco` runs once the network is built: every
   agent, the scheduler, the trace recorder), per simulated ms, in bare steps, and its
   real-time factor; best of `--repeat` runs;
2. the plant's own agents (physics, velos, osslow, osppos), each timed around its tick in a
   separate run, per simulated ms, in bare steps; the rest is the network, the scheduler and
   the recorder, which are not the arm's.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")  # as the CLI does: no BLAS threads on 6x6 systems

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from nudge.sim import replay  # noqa: E402
from nudge.sim.model import load_model  # noqa: E402
from nudge.sim.script import load_script  # noqa: E402

PLANT = ("physics", "velos", "osslow", "osppos")


def bare_step_us(start: tuple[np.ndarray, np.ndarray], steps: int = 5000,
                 bursts: int = 5) -> float:
    """[us] one bare `mj_step` on the arm's model from the plant's start state (q, qdot) on
    its own MjData, no torque, best of `bursts`."""
    m = load_model()
    d = mujoco.MjData(m)
    best = math.inf
    for _ in range(bursts):
        d.qpos[:], d.qvel[:] = start
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        best = min(best, time.perf_counter() - t0)
    return best / steps * 1e6


def run_loop(script, *, timed: dict[str, float] | None = None):
    """(wall [s] of the loop alone, the plant): the network is assembled untimed. With
    `timed`, each plant agent's tick is wrapped and its wall time added up there."""
    session = replay.assemble(script, backend="mujoco")
    plant = session.backend
    if timed is not None:
        tasks = session.network.scheduler.tasks
        for name in PLANT:
            task = tasks[name]

            def wrapped(t, fn=task.fn, name=name):
                t0 = time.perf_counter()
                fn(t)
                timed[name] += time.perf_counter() - t0

            task.fn = wrapped
    t0 = time.perf_counter()
    session.network.run_until(script.duration)
    return time.perf_counter() - t0, plant


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--script", type=Path, default=Path("examples/figure6.yaml"))
    parser.add_argument("--repeat", type=int, default=3, help="whole-loop runs (best kept)")
    args = parser.parse_args()
    script = load_script(args.script)
    ms = script.duration * 1e3  # simulated milliseconds per run

    first = replay.assemble(script, backend="mujoco").backend
    start = (first.start_q.copy(), first.d.qvel.copy())
    walls, bares = [], []
    for _ in range(args.repeat):
        bares.append(bare_step_us(start))
        walls.append(run_loop(script)[0])
    bares.append(bare_step_us(start))
    cost: dict[str, float] = defaultdict(float)
    timed_wall, _ = run_loop(script, timed=cost)
    bares.append(bare_step_us(start))
    bare = min(bares)
    loop_us = min(walls) / ms * 1e6
    print(f"MuJoCo {mujoco.__version__}; {args.script}, {script.duration:g} s simulated; "
          f"BLAS threads {os.environ['OPENBLAS_NUM_THREADS']}")
    print(f"bare mj_step (baseline, best of {len(bares)} bursts between runs): {bare:.2f} us "
          f"(bursts {min(bares):.2f} to {max(bares):.2f} us: the machine's noise)")
    print(f"whole loop, best of {args.repeat}: {loop_us:.1f} us per simulated ms = "
          f"{loop_us / bare:.1f} bare steps (target <= 5), {1e3 / loop_us:.1f}x real time "
          f"(runs {', '.join(f'{w:.2f}' for w in walls)} s)")
    total = timed_wall / ms * 1e6
    print(f"per part, instrumented run ({total:.1f} us/ms in all, timers included), "
          "us per simulated ms and bare steps:")
    mine = 0.0
    for name in PLANT:
        us = cost[name] / ms * 1e6
        mine += us
        print(f"   {name:8s} {us:6.1f} us  {us / bare:5.2f} steps")
    print(f"   {'plant':8s} {mine:6.1f} us  {mine / bare:5.2f} steps (one mj_step of it is "
          "the physics itself)")
    rest = total - mine
    print(f"   {'the rest':8s} {rest:6.1f} us  {rest / bare:5.2f} steps (network agents, "
          "scheduler, recorder)")


if __name__ == "__main__":
    main()
