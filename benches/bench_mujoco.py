"""Measure the MuJoCo backend the way users run it (`nudge sim --backend mujoco`).

    /work/venv/bin/python benches/bench_mujoco.py [--laps N] [--speed-seconds S]

Every run goes through `sessions.script.parse_script` + `sessions.session.run_script`, so the whole
network is in the loop: physics at 1 kHz, velos, osslow, osppos, carttraj, preprocessing,
every perception agent of the shipped rules, and the trace recorder.

1. tracking: RMS distance of the tool tip to the reference (trace columns x, z against
   x_ref, z_ref: the reference at the physics' own time) after the first second, no
   nudges, `--laps` laps. Target <= 2 mm with the joints' Coulomb friction on.
   a. every family at the default geometry and 8 s period, for each controller in
      CONTROLLERS: the paper's law on a frictionless arm (the model before friction), the
      paper's law on the real arm, friction feed-forward alone, the shipped controller
      (feed-forward + integral term), and the shipped controller with a friction model a
      third off in each direction;
   b. the shipped controller over a population: every family at the four corners of the
      parameter bounds (width 0.10/0.40 m x height 0.10/0.30 m) and two lap times.
2. sensing: a 15 N, 0.3 s half-sine push straight up on the rectangle's top side. Target:
   detected once, mean within 10 % of the applied force's mean over the detected window,
   direction within 5 deg. Also reported against the whole pulse's mean, 2/pi * 15 N.
3. compliance: peak deflection from the reference during that push, and the time from the
   push's end until the tip is back within 1 mm (target < 1 s). Trace at 100 Hz: +-10 ms.
4. speed: simulated seconds per wall second of the whole loop, against real time (target
   >= 20x) and against bare `mj_step` timed in the same process; then the cost of each task
   from a second, instrumented run.
"""

from __future__ import annotations

import argparse
import math
import time
from collections import defaultdict

import mujoco
import numpy as np

from nudge.runtime.carttraj import CartTraj
from nudge.runtime.paths import shipped_catalog
from nudge.sessions import session
from nudge.sessions.script import parse_script
from nudge.sim.model import HOME_Q, load_model, reset_to
from nudge.sim.mujoco_backend import MujocoBackend
from nudge.sim.opspace import JointFriction

PUSH = 15.0  # [N] peak of the half-sine
PUSH_TIME = 0.3  # [s]
PUSH_AT = (0.0, 0.10)  # [m] the middle of the rectangle's top side
WITHIN = 1e-3  # [m] "back on the path"
SETTLED = 0.25e-3  # [m] "settled" after a push: within tracking error of the path


def trace_array(result) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t [s], tip (n, 2) [m] and reference (n, 2) [m] from a run's trace."""
    rows = np.array([row[:5] for row in result.trace.rows], dtype=float)
    return rows[:, 0], rows[:, 1:3], rows[:, 3:5]


# name -> (plant has Coulomb friction, OsPPos settings); the shipped controller is {}.
NO_INTEGRAL = {"ki": 0.0, "ki_rot": 0.0}
CONTROLLERS: dict[str, tuple[bool, dict]] = {
    "paper law, frictionless arm (before)": (False, {"friction": None, **NO_INTEGRAL}),
    "paper law": (True, {"friction": None, **NO_INTEGRAL}),
    "friction feed-forward only": (True, NO_INTEGRAL),
    "feed-forward only, friction model x0.7": (True, {"friction": 0.7, **NO_INTEGRAL}),
    "feed-forward only, friction model x1.3": (True, {"friction": 1.3, **NO_INTEGRAL}),
    "shipped (feed-forward + integral)": (True, {}),
    "shipped, friction model x0.7": (True, {"friction": 0.7}),
    "shipped, friction model x1.3": (True, {"friction": 1.3}),
}
SHIPPED = "shipped (feed-forward + integral)"
BEFORE = "paper law, frictionless arm (before)"


def _backend(plant_friction: bool, settings: dict):
    """A `session.BACKENDS` factory: the MuJoCo backend with these controller settings."""
    gains = dict(settings)
    if isinstance(gains.get("friction"), float):
        gains["friction"] = JointFriction.of_model(load_model(), scale=gains["friction"])

    def factory(network, operator, script, seed):
        plant = MujocoBackend(network, operator, seed=seed, noise=script.noise, **gains)
        if not plant_friction:
            plant.m.dof_frictionloss[:] = 0.0
        return plant

    return factory


def run(text: str, controller: str = SHIPPED):
    script = parse_script(text)
    session.BACKENDS["mujoco-bench"] = _backend(*CONTROLLERS[controller])
    try:
        t0 = time.perf_counter()
        result = session.run_script(script, backend="mujoco-bench")
        return result, time.perf_counter() - t0
    finally:
        del session.BACKENDS["mujoco-bench"]


def tracked(family: str, laps: int, controller: str = SHIPPED, *, width: float = 0.30,
            height: float = 0.20, period: float = 8.0) -> dict:
    """One run's tracking figures [m] after the first second."""
    lap = CartTraj(family, width=width, height=height, thickness=0.06, period=period).period
    duration = 1.0 + laps * lap
    result, wall = run(f"start: {{shape: {family}, width: {width}, height: {height}}}\n"
                       f"period: {period}\nduration: {duration:.3f}\n", controller)
    t, tip, ref = trace_array(result)
    err = np.linalg.norm(tip - ref, axis=1)
    late = t >= 1.0
    return {"family": family, "lap": lap, "duration": duration,
            "rms": math.sqrt(float(np.mean(err[late] ** 2))), "max": float(err[late].max()),
            "start": float(err[0]), "first_second": float(err[~late].max()),
            "rtf": duration / wall, "saturated": result.backend.osppos.servo.saturated_ticks}


def tracking(laps: int, controller: str = SHIPPED) -> list[dict]:
    return [tracked(family, laps, controller) for family in shipped_catalog().names()]


def population(laps: int) -> list[dict]:
    """The shipped controller at the corners of the parameter bounds, two lap times."""
    rows = []
    for family in shipped_catalog().names():
        for width in (0.10, 0.40):
            for height in (0.10, 0.30):
                for period in (5.0, 12.0):
                    row = tracked(family, laps, width=width, height=height, period=period)
                    rows.append({**row, "width": width, "height": height, "period": period})
    return rows


def sensing(noise: float, controller: str = SHIPPED) -> dict:
    result, _ = run(f"""start: {{shape: rectangle}}
duration: 7
noise: {noise}
impulses:
  - {{near: [{PUSH_AT[0]}, {PUSH_AT[1]}], force: [0, {PUSH}], duration: {PUSH_TIME}}}
""", controller)
    impulses = result.events.of_kind("impulse")
    operator = result.backend.physics.operator
    start = operator.fired[0][1]
    out = {"noise": noise, "count": len(impulses), "start": start}
    if impulses:
        e = impulses[0]
        ts = np.linspace(e["t_start"], e["t"], 4001)
        applied = np.mean([operator.applied(s) for s in ts], axis=0)
        detected = np.array(e["force"])
        whole = 2.0 / math.pi * PUSH
        angle = math.degrees(math.atan2(detected[0], detected[1]))  # 0 = straight up
        out.update(window=(e["t_start"], e["t"]), detected=detected, applied=applied,
                   err_window=float(np.linalg.norm(detected) / np.linalg.norm(applied) - 1),
                   err_whole=float(np.linalg.norm(detected) / whole - 1), angle=angle)
    t, tip, ref = trace_array(result)
    dev = np.linalg.norm(tip - ref, axis=1)
    along = (tip - ref)[:, 1]  # [m] signed, along the push (straight up)
    end = start + PUSH_TIME
    pushing, released = (t >= start) & (t <= end), (t > end) & (t <= end + 2.0)
    settled = np.nonzero(released & (dev > SETTLED))[0]
    out.update(yielded=float(along[pushing].max()), rebound=float(-along[released].min()),
               settled=0.0 if len(settled) == 0 else float(t[settled[-1]] + 0.01 - end))
    during = (t >= start) & (t <= start + PUSH_TIME + 0.5)
    k = int(np.argmax(np.where(during, dev, -1.0)))
    after = t >= end
    out_of = np.nonzero(after & (dev > WITHIN))[0]
    back = 0.0 if len(out_of) == 0 else float(t[out_of[-1]] + 0.01 - end)
    over = np.nonzero((t >= start) & (dev > WITHIN))[0]
    under = float(t[over[-1]] + 0.01 - start) if len(over) else 0.0
    out.update(peak=float(dev[k]), peak_at=float(t[k] - start), back=back, under=under,
               baseline=float(np.sqrt(np.mean(dev[(t > start - 1.0) & (t < start)] ** 2))))
    return out


def bare_step_rtf(steps: int = 20000, *, friction: bool = True) -> tuple[float, float]:
    m = load_model()
    if not friction:
        m.dof_frictionloss[:] = 0.0
    d = mujoco.MjData(m)
    reset_to(m, d, HOME_Q)
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        best = min(best, time.perf_counter() - t0)
    per = best / steps
    return per * 1e6, m.opt.timestep / per


def speed(seconds: float, repeat: int = 3, controller: str = SHIPPED) -> dict:
    """Simulated seconds per wall second of the loop alone: the difference between a run of
    `seconds` and a run of 1 s (same setup), best of `repeat`, so that neither setup nor a
    moment of load on this shared machine counts."""
    out = {}
    for family in ("rectangle", "pick"):
        walls = {}
        for duration in (1.0, seconds):
            text = f"start: {{shape: {family}}}\nduration: {duration}\n"
            walls[duration] = min(run(text, controller)[1] for _ in range(repeat))
        out[family] = (seconds - 1.0) / (walls[seconds] - walls[1.0])
    _, out["setup"] = run("start: {shape: rectangle}\nduration: 0.001\n", controller)
    return out


def task_costs(seconds: float) -> tuple[dict[str, float], float]:
    """[us per simulated ms] of each task, from a run whose tasks are timed one by one."""
    cost: dict[str, float] = defaultdict(float)

    def timed(name, fn):
        def tick(t):
            t0 = time.perf_counter()
            fn(t)
            cost[name] += time.perf_counter() - t0
        return tick

    def factory(network, operator, script, seed):
        for task in network.scheduler.tasks.values():  # rule agents, carttraj, preft
            task.fn = timed(task.name, task.fn)
        plant = session.BACKENDS["mujoco"](network, operator, script, seed)
        for agent in plant.tasks():
            agent.tick = timed(agent.name, agent.tick)
        return plant

    session.BACKENDS["mujoco-timed"] = factory
    try:
        t0 = time.perf_counter()
        session.run_script(parse_script(f"start: {{shape: rectangle}}\nduration: {seconds}\n"),
                          backend="mujoco-timed")
        wall = time.perf_counter() - t0
    finally:
        del session.BACKENDS["mujoco-timed"]
    per_ms = 1e6 / (seconds * 1e3)
    return {name: c * per_ms for name, c in cost.items()}, wall * per_ms


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laps", type=int, default=1, help="laps per family for tracking")
    parser.add_argument("--speed-seconds", type=float, default=20.0,
                        help="[s] simulated per speed run")
    args = parser.parse_args()

    print(f"MuJoCo {mujoco.__version__}; every run via parse_script + run_script(mujoco)\n")
    print("1a. tracking, no nudges, default geometry, 8 s lap, after the first second")
    print(f"   {'controller':38s} " + " ".join(f"{f[:9]:>11s}" for f in shipped_catalog().names())
          + "   worst RMS")
    for name in CONTROLLERS:
        rows = tracking(args.laps, name)
        worst = max(r["rms"] for r in rows)
        cells = " ".join(f"{r['rms'] * 1e3:5.3f}/{r['max'] * 1e3:5.3f}" for r in rows)
        print(f"   {name:38s} {cells}   {worst * 1e3:.3f} mm "
              f"{'PASS' if worst <= 2e-3 else 'FAIL'}, torque at a limit in "
              f"{sum(r['saturated'] for r in rows)} ms")
    print("   (each cell: RMS/max mm; target RMS <= 2 mm)\n")

    print("1b. tracking, shipped controller, every family at the parameter bounds' corners")
    rows = population(args.laps)
    worst = max(rows, key=lambda r: r["rms"])
    print(f"   {len(rows)} runs (width 0.10/0.40 m x height 0.10/0.30 m x lap 5/12 s): "
          f"RMS median {np.median([r['rms'] for r in rows]) * 1e3:.3f} mm, worst "
          f"{worst['rms'] * 1e3:.3f} mm ({worst['family']} {worst['width']:.2f} x "
          f"{worst['height']:.2f} m, {worst['period']:g} s); max "
          f"{max(r['max'] for r in rows) * 1e3:.3f} mm; torque at a limit in "
          f"{sum(r['saturated'] for r in rows)} ms of all runs: "
          f"{'PASS' if worst['rms'] <= 2e-3 else 'FAIL'}\n")

    print(f"2./3. sensing and compliance: {PUSH:g} N {PUSH_TIME:g} s half-sine up at "
          f"{PUSH_AT} m (rectangle top side)")
    for noise, controller in ((0.0, BEFORE), (0.0, SHIPPED), (0.3, SHIPPED)):
        s = sensing(noise, controller)
        print(f"   {controller}:")
        if s["count"] == 0:
            print(f"   noise {noise} N: NOT DETECTED (FAIL)")
            continue
        ok = (s["count"] == 1 and abs(s["err_window"]) <= 0.10 and abs(s["angle"]) <= 5.0)
        print(f"   noise {noise:.1f} N: {s['count']} impulse(s), window {s['window'][0]:.3f}-"
              f"{s['window'][1]:.3f} s; detected ({s['detected'][0]:+.3f}, "
              f"{s['detected'][1]:+.3f}) N, applied over window ({s['applied'][0]:+.3f}, "
              f"{s['applied'][1]:+.3f}) N")
        print(f"      mean error {s['err_window'] * 100:+.2f} % vs the window, "
              f"{s['err_whole'] * 100:+.2f} % vs the whole pulse ({2 / math.pi * PUSH:.2f} N); "
              f"direction {s['angle']:+.2f} deg: {'PASS' if ok else 'FAIL'}")
        print(f"      deflection: peak {s['peak'] * 1e3:.3f} mm at {s['peak_at']:.2f} s after "
              f"onset (tracking baseline {s['baseline'] * 1e3:.3f} mm); within 1 mm again "
              f"{s['under']:.2f} s after onset, {s['back']:.2f} s after the push ends: "
              f"{'PASS' if s['back'] < 1.0 else 'FAIL'}")
        print(f"      along the push: yields {s['yielded'] * 1e3:+.3f} mm while pushed, rebounds "
              f"{s['rebound'] * 1e3:.3f} mm the other way after; within {SETTLED * 1e3:g} mm "
              f"for good {s['settled']:.2f} s after the push ends")

    print(f"\n4. speed, whole loop, {args.speed_seconds:g} s simulated, no nudges")
    bare_us, bare = bare_step_rtf()
    dry_us, dry = bare_step_rtf(friction=False)
    sp = speed(args.speed_seconds)
    before = speed(args.speed_seconds, controller=BEFORE)
    print(f"   bare mj_step          {bare_us:6.2f} us/step   {bare:7.1f}x real time "
          f"(frictionless joints: {dry_us:.2f} us, friction costs x{bare_us / dry_us:.2f})")
    for family in ("rectangle", "pick"):
        rtf = sp[family]
        print(f"   whole loop, {family:9s} {1e3 / rtf:6.1f} us/ms     {rtf:7.1f}x real time, "
              f"bare/loop {bare / rtf:5.1f}: {'PASS' if rtf >= 20 else 'FAIL'} (>= 20x)")
    for family in ("rectangle", "pick"):
        print(f"   {BEFORE}, {family}: {before[family]:5.1f}x real time; the shipped loop "
              f"costs x{before[family] / sp[family]:.2f} of it (same run)")
    print(f"   (setup: {sp['setup'] * 1e3:.0f} ms per run, excluded)")
    costs, total = task_costs(min(args.speed_seconds, 10.0))
    print(f"   per task, us per simulated ms (instrumented run, {total:.1f} us/ms in all):")
    top = sorted(costs.items(), key=lambda kv: -kv[1])
    main_tasks = [(k, v) for k, v in top if v >= 0.5]
    rest = sum(v for _, v in top if v < 0.5)
    line = "  ".join(f"{k} {v:.1f}" for k, v in main_tasks)
    print(f"     {line}  others {rest:.1f}  scheduler+recorder {total - sum(costs.values()):.1f}")


if __name__ == "__main__":
    main()
