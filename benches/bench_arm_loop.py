"""The MuJoCo `nudge sim` loop in units of a bare `mj_step` timed in the same process.

    .venv/bin/python benches/bench_arm_loop.py [--script examples/figure6.yaml] [--repeat 2]

Issue 11's target: the whole loop at most 5 bare `mj_step` calls per simulated millisecond
(50x real time), whatever the load on the other core. The machine is shared and noisy, so
nothing here is an absolute time: the run goes a simulated second at a time, and after each
second a burst of bare `mj_step` calls (same model, its own MjData, from the script's start
state) is timed; each second's cost is divided by that burst's step. Medians over the
seconds. Printed:

1. the whole loop (what `nudge sim --backend mujoco` runs once the network is built: every
   agent, the scheduler, the trace recorder) in bare steps per simulated ms, and its
   real-time factor (an absolute figure, so only as good as the moment's load);
2. from a further, instrumented run: the plant's own agents (physics, velos, osslow,
   osppos), each timed around its tick, in the same units; the rest is the network, the
   scheduler and the recorder, which are not the arm's.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")  # as the CLI does: no BLAS threads on 6x6 systems

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from nudge.sessions import session  # noqa: E402
from nudge.sessions.script import load_script  # noqa: E402
from nudge.sim.model import load_model  # noqa: E402

PLANT = ("physics", "velos", "osslow", "osppos")
CHUNK = 1.0  # [s] simulated between two bursts of bare steps
BARE_STEPS = 1000


def bare_stepper(start: tuple[np.ndarray, np.ndarray]):
    """A function timing `steps` bare `mj_step` calls [us per call] on the arm's model, on
    its own MjData, from the plant's start state (q, qdot) each time, no torque."""
    m = load_model()
    d = mujoco.MjData(m)

    def timed(steps: int = BARE_STEPS) -> float:
        d.qpos[:], d.qvel[:] = start
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        return (time.perf_counter() - t0) / steps * 1e6

    return timed


def run_loop(script, bare, *, timed: dict[str, list[float]] | None = None
             ) -> tuple[list[float], list[float]]:
    """The loop's cost [bare steps per simulated ms] and real-time factor, chunk by chunk
    (two lists): the network is
    assembled untimed, then run CHUNK seconds at a time, a burst of bare steps timed after
    each chunk, so that both see the same load. With `timed`, each plant agent's tick is
    wrapped and its wall time, in the same units, added up there, chunk by chunk."""
    built = session.assemble(script, backend="mujoco")
    spent: dict[str, float] = defaultdict(float)
    if timed is not None:
        tasks = built.network.scheduler.tasks
        for name in PLANT:
            task = tasks[name]

            def wrapped(t, fn=task.fn, name=name):
                t0 = time.perf_counter()
                fn(t)
                spent[name] += time.perf_counter() - t0

            task.fn = wrapped
    ratios, rtf = [], []
    t = 0.0
    while t < script.duration - 1e-9:
        end = min(t + CHUNK, script.duration)
        spent.clear()
        t0 = time.perf_counter()
        built.network.run_until(end)
        wall = time.perf_counter() - t0
        step = bare()
        ms = (end - t) * 1e3
        ratios.append(wall / ms * 1e6 / step)
        rtf.append((end - t) / wall)
        if timed is not None:
            for name, s in spent.items():
                timed.setdefault(name, []).append(s / ms * 1e6 / step)
            timed.setdefault("bare us", []).append(step)
        t = end
    return ratios, rtf


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--script", type=Path, default=Path("examples/figure6.yaml"))
    parser.add_argument("--repeat", type=int, default=2, help="whole-loop runs")
    args = parser.parse_args()
    script = load_script(args.script)
    first = session.assemble(script, backend="mujoco").backend
    bare = bare_stepper((first.start_q.copy(), first.d.qvel.copy()))
    ratios, rtf = [], []
    for _ in range(args.repeat):
        more, faster = run_loop(script, bare)
        ratios += more
        rtf += faster
    parts: dict[str, list[float]] = {}
    timed, _ = run_loop(script, bare, timed=parts)
    print(f"MuJoCo {mujoco.__version__}; {args.script}, {script.duration:g} s simulated, "
          f"in chunks of {CHUNK:g} s, each followed by {BARE_STEPS} bare mj_step calls timed "
          f"(their mean {statistics.mean(parts['bare us']):.2f} us, from "
          f"{min(parts['bare us']):.2f} to {max(parts['bare us']):.2f}: the machine's noise); "
          f"BLAS threads {os.environ['OPENBLAS_NUM_THREADS']}")
    med = statistics.median(ratios)
    print(f"whole loop ({args.repeat} runs, {len(ratios)} chunks): median {med:.1f} bare "
          f"steps per simulated ms (best chunk {min(ratios):.1f}; target <= 5); "
          f"{statistics.median(rtf):.1f}x real time (median chunk; target >= 50x)")
    print(f"per part, instrumented run (median chunk {statistics.median(timed):.1f} steps in "
          "all, timers included), bare steps per simulated ms:")
    mine = [sum(v) for v in zip(*(parts[name] for name in PLANT), strict=True)]
    for name in PLANT:
        print(f"   {name:8s} {statistics.median(parts[name]):5.2f}")
    print(f"   {'plant':8s} {statistics.median(mine):5.2f} (one bare step of it is the "
          "physics itself)")
    rest = [a - b for a, b in zip(timed, mine, strict=True)]
    print(f"   {'the rest':8s} {statistics.median(rest):5.2f} (network agents, scheduler, "
          "recorder)")


if __name__ == "__main__":
    main()
