"""The floor of the agent architecture: what a loop costs before its agents do any work.

    .venv/bin/python benches/bench_floor.py [--repeat 3] [--duration 48]

Issue 11 asks for the MuJoCo loop at 5 bare `mj_step` calls per simulated millisecond and
the kinematic loop at 500x real time (about 0.5 bare steps). Whether that is a matter of
cheaper agents or of fewer of them is measured here. Figure 6 is assembled as `nudge sim`
assembles it, on each backend; then the same scheduler, with the same tasks at the same
rates and phases, runs three ways:

- the real loop: every agent as shipped;
- one write each: every task's work replaced by one blackboard write, the least an agent
  that publishes anything does (MuJoCo's physics still steps: `mj_step1` + `mj_step2`);
- no-op: every task's work replaced by nothing (the physics still steps): the scheduler's
  activations and MuJoCo's step alone.

Each is given per simulated millisecond in bare `mj_step` calls timed right after it on the
same model, and against the target. A floor at or above its target means the target cannot
be met by making agents cheaper, only by running fewer of them.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")  # as the CLI does, before numpy is imported

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402

from nudge.sessions import session  # noqa: E402
from nudge.sessions.script import load_script  # noqa: E402
from nudge.sim.model import HOME_Q, load_model, reset_to  # noqa: E402

FIGURE6 = Path(__file__).resolve().parents[1] / "examples" / "figure6.yaml"
ISSUE_BARE_US = 4.2  # [us] a bare mj_step on the machine issue 11 was written on
TARGETS = {"mujoco": 5.0, "kinematic": 1e3 / 500.0 / ISSUE_BARE_US}  # bare steps per sim ms
FLOOR_KEY = "bench.floor"


def bare_step_us(steps: int = 5_000, bursts: int = 3) -> float:
    """[us] one bare mj_step on the arm's model, timed now (the best of a few bursts)."""
    m = load_model()
    d = mujoco.MjData(m)
    reset_to(m, d, HOME_Q)
    best = float("inf")
    for _ in range(bursts):
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        best = min(best, (time.perf_counter() - t0) / steps * 1e6)
    return best


def assembled(backend: str, duration: float, variant: str):
    """Figure 6 assembled for `backend`, its tasks' work replaced as `variant` says."""
    script = load_script(FIGURE6).model_copy(update={"duration": duration})
    built = session.assemble(script, base=FIGURE6.parent, backend=backend)
    if variant == "real":
        return built
    board = built.network.board
    plant = built.backend
    for task in built.network.scheduler.tasks.values():
        if backend == "mujoco" and task.name == plant.physics.name:
            m, d = plant.m, plant.d
            step1, step2 = mujoco.mj_step1, mujoco.mj_step2

            def physics(_t: float, m=m, d=d, step1=step1, step2=step2) -> None:
                step1(m, d)
                step2(m, d)

            task.fn = physics
        elif variant == "write":
            client = board.client(f"floor.{task.name}", writes=[FLOOR_KEY])
            task.fn = lambda t, put=client.set: put(FLOOR_KEY, t)
        else:
            task.fn = lambda _t: None
    return built


def per_sim_ms(backend: str, duration: float, variant: str,
               repeat: int) -> tuple[float, float]:
    """Best of `repeat`: (us, bare steps) per simulated ms of the loop, each run against a
    bare step timed right after it."""
    best = (float("inf"), float("inf"))
    for _ in range(repeat):
        built = assembled(backend, duration, variant)
        scheduler = built.network.scheduler
        t0 = time.perf_counter()
        scheduler.run_until(duration)
        loop_us = (time.perf_counter() - t0) / (duration * 1e3) * 1e6
        best = min(best, (loop_us, loop_us / bare_step_us()), key=lambda pair: pair[1])
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the best counts")
    parser.add_argument("--duration", type=float, default=48.0, help="[s] simulated")
    args = parser.parse_args()
    print(f"Figure 6, {args.duration:g} s simulated; bare mj_step calls per simulated ms, "
          f"best of {args.repeat}, each against a bare step timed right after it")
    for backend in ("mujoco", "kinematic"):
        target = TARGETS[backend]
        print(f"{backend} (target {target:.2f}):")
        for variant, label in (("real", "real loop"), ("write", "one write each"),
                               ("noop", "no-op tasks")):
            us, steps = per_sim_ms(backend, args.duration, variant, args.repeat)
            print(f"  {label:15s} {steps:6.2f} bare steps  {steps / target:5.2f}x the target  "
                  f"({us:6.2f} us, {1e3 / us:6.1f}x real time)")


if __name__ == "__main__":
    main()
