"""Time the simulated arm: bare mj_step against mj_step plus the operational-space loop.

    /work/venv/bin/python benches/bench_sim.py [--steps N]

Prints the real-time factor (simulated seconds per wall second) of each, their ratio, the
cost of each controller part, and the two dynamics back ends osslow can use.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import mujoco
import numpy as np

from nudge.sim.dynamics import MujocoDynamics, PinocchioDynamics
from nudge.sim.model import HOME_Q, load_model, reset_to
from nudge.sim.opspace import OscLoop
from nudge.sim.wrist import WristSensor


def per_call_us(fn: Callable[[], object], n: int) -> float:
    """Best of three runs of n calls, microseconds per call."""
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, time.perf_counter() - t0)
    return best / n * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000, help="physics steps per run")
    args = parser.parse_args()
    n = args.steps

    m = load_model()
    d = mujoco.MjData(m)
    dt = m.opt.timestep

    reset_to(m, d, HOME_Q)
    d.ctrl[:] = 0.0
    bare = per_call_us(lambda: mujoco.mj_step(m, d), n)

    reset_to(m, d, HOME_Q)
    loop = OscLoop(m, d, slow_every=10)
    loop.hold_current_pose()
    osc = per_call_us(loop.step, n)

    reset_to(m, d, HOME_Q)
    loop_pin = OscLoop(m, d, slow_every=10, dynamics=PinocchioDynamics())
    loop_pin.hold_current_pose()
    osc_pin = per_call_us(loop_pin.step, n)

    reset_to(m, d, HOME_Q)
    loop.hold_current_pose()
    wrist = WristSensor(m)
    sense = per_call_us(lambda: wrist.update(d), n)

    q = HOME_Q.copy()
    jac, mass, grav = np.zeros((6, m.nv)), np.zeros((m.nv, m.nv)), np.zeros(m.nv)
    mj_dyn, pin_dyn = MujocoDynamics(m), PinocchioDynamics()
    t_mj = per_call_us(lambda: mj_dyn.compute(q, jac, mass, grav), n // 4)
    t_pin = per_call_us(lambda: pin_dyn.compute(q, jac, mass, grav), n // 4)
    t_slow = per_call_us(lambda: loop.slow.update(q), n // 4)
    t_velos = per_call_us(lambda: loop.velos.update(d.qvel, loop.slow.jac), n)
    t_servo = per_call_us(
        lambda: loop.servo.update(loop.pos, loop.rot, loop.velos.twist, loop.target, loop.slow), n
    )

    rtf_bare = dt / (bare * 1e-6)
    rtf_osc = dt / (osc * 1e-6)
    print(f"MuJoCo {mujoco.__version__}, {n} steps of {dt * 1e3:g} ms")
    print(f"bare mj_step            {bare:8.2f} us/step  real-time factor {rtf_bare:8.1f}x")
    print(f"mj_step + OSC loop      {osc:8.2f} us/step  real-time factor {rtf_osc:8.1f}x")
    print(f"ratio bare / OSC        {rtf_bare / rtf_osc:8.1f}")
    rtf_pin = dt / (osc_pin * 1e-6)
    print(f"same, Pinocchio osslow  {osc_pin:8.2f} us/step  real-time factor {rtf_pin:8.1f}x")
    print(f"  wrist estimate        {sense:8.2f} us/call (not in the loop above)")
    print(f"  osslow update         {t_slow:8.2f} us/call (every 10 steps)")
    print(f"  velos update          {t_velos:8.2f} us/call")
    print(f"  osppos update         {t_servo:8.2f} us/call")
    print(f"  dynamics: MuJoCo      {t_mj:8.2f} us/call  (J, A, g)")
    print(f"  dynamics: Pinocchio   {t_pin:8.2f} us/call  (J, A, g)")


if __name__ == "__main__":
    main()
