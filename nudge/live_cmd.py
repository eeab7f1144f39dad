"""`nudge live`: the MuJoCo PUMA in MuJoCo's interactive viewer, nudged by a person.

The network is built as `nudge sim` builds it (rule files, carttraj, preprocessing, the
MuJoCo backend's four agents), from a script or from `--shape/--width/...`, and the
scheduler is stepped in real time while `mujoco.viewer.launch_passive` shows the arm.

Nudging: double-click the tool (or any link) to select it, then Ctrl+right-drag. At each
`viewer.sync()` the viewer writes its perturbation into `xfrc_applied`; right after the sync
`ViewerForce` turns the drag into a force ON THE TOOL for the physics agent, so the wrist
sensor feels it (a force left on another link would move the arm unseen by the sensor, and
the physics agent rewrites the tool's `xfrc_applied` every step anyway). By default the
drag is a force handle, 1000 N/m (`--drag-stiffness`): a 1.5 cm drag gives 15 N;
`--drag spring` uses the viewer's own damped spring instead (see `ViewerForce`). A script's
impulses go in on top, after the sync.

Without a display (neither DISPLAY nor WAYLAND_DISPLAY set, or no window can be opened) it
says so and exits with code 2: the viewer would otherwise end the process from C.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

HELP = "run the MuJoCo robot live in MuJoCo's viewer and nudge its tool with the mouse"

FRAME = 1.0 / 60.0  # [s] wall time between viewer syncs
MAX_LAG = 0.1  # [s] if the simulation falls further behind real time, it skips ahead
DRAG_STIFFNESS = 1000.0  # [N/m] of a drag: 1.5 cm gives 15 N
DRAG_MODES = ("handle", "spring")
_PRINTED = ("shape", "param", "impulse", "agent_fault", "reconfigure", "reconfigure_failed")

_PROBE = "import sys, glfw\nok = glfw.init()\nglfw.terminate()\nsys.exit(0 if ok else 1)\n"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("script", type=Path, nargs="?", default=None,
                        help="impulse script (YAML) whose start, impulses and seed to use")
    parser.add_argument("--shape", default="rectangle", help="start family (no script)")
    parser.add_argument("--width", type=float, default=0.30, help="[m] (no script)")
    parser.add_argument("--height", type=float, default=0.20, help="[m] (no script)")
    parser.add_argument("--thickness", type=float, default=0.06, help="[m] cross only")
    parser.add_argument("--period", type=float, default=8.0, help="[s] per lap (no script)")
    parser.add_argument("--noise", type=float, default=None,
                        help="[N] wrench noise std (default: the script's, else 0)")
    parser.add_argument("--seed", type=int, default=None, help="overrides the script's seed")
    parser.add_argument("--rules", type=Path, default=None,
                        help="folder of rule files (default: the script's, else the shipped)")
    parser.add_argument("--duration", type=float, default=None,
                        help="[s] stop after this much simulated time (default: when closed)")
    parser.add_argument("--drag-stiffness", type=float, default=DRAG_STIFFNESS,
                        help="[N/m] force per metre of Ctrl+right-drag")
    parser.add_argument("--drag", choices=DRAG_MODES, default="handle",
                        help="handle: the drag's length sets the force; spring: the viewer's "
                             "own damped spring force (see the module doc)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for events.jsonl and trace.csv when the session ends")


def display_problem() -> str | None:
    """Why no viewer window can be opened here, or None if one can."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "no display: neither DISPLAY nor WAYLAND_DISPLAY is set"
    try:  # in a child: MuJoCo's viewer exits the whole process when GLFW cannot start
        probe = subprocess.run([sys.executable, "-W", "ignore", "-c", _PROBE],
                               capture_output=True, timeout=30, check=False)
    except (OSError, subprocess.TimeoutExpired) as error:
        return f"cannot check the display: {error}"
    if probe.returncode != 0:
        where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        return f"cannot open a window on display {where!r} (GLFW failed to start)"
    return None


def _script(args: argparse.Namespace):
    from nudge.sim.script import load_script, parse_script

    if args.script is not None:
        return load_script(args.script)
    import yaml

    return parse_script(yaml.safe_dump({
        "start": {"shape": args.shape, "width": args.width, "height": args.height,
                  "thickness": args.thickness},
        "period": args.period, "duration": 3600}),
        name="command line")


def _print_event(kind: str, event: dict) -> None:
    """Print, as they happen, the events a person watching the robot cares about."""
    t = event["t"]
    if kind == "shape":
        print(f"{t:8.2f} s  shape {event['from']} -> {event['to']}", flush=True)
    elif kind == "param":
        how = "reflex" if event["reflex"] else "vote"
        print(f"{t:8.2f} s  {event['name']} {event['from']:.3f} -> {event['to']:.3f} "
              f"({event['agent']}, {how})", flush=True)
    elif kind == "impulse":
        fx, fz = event["force"]
        print(f"{t:8.2f} s  impulse {event['index']}: ({fx:+.1f}, {fz:+.1f}) N for "
              f"{event['duration']:.2f} s at ({event['point'][0]:+.3f}, "
              f"{event['point'][1]:+.3f}) m", flush=True)
    elif kind in _PRINTED:
        detail = {k: v for k, v in event.items() if k not in ("t", "kind")}
        print(f"{t:8.2f} s  {kind} {detail}", flush=True)


def build(script, *, base: Path, seed: int, rules: Path | None, noise: float):
    """Network, backend, event log and trace, wired exactly as `nudge sim` wires them."""
    from nudge.sim.replay import assemble

    session = assemble(script.model_copy(update={"noise": noise}), base=base,
                       backend="mujoco", seed=seed, rules=rules, observe=_print_event,
                       live=True)
    return session.network, session.backend, session.events, session.recorder


class ViewerForce:
    """Turns the viewer's Ctrl+right-drag into a force on the tool for the physics agent.

    Two readings of a drag, both ending up on the tool (where the wrist sensor sees them):

    - "handle" (default): the drag is a force handle, F = stiffness * (mouse point - where
      the drag started), whichever body was picked. The viewer's own force is a damped
      spring to a mouse point fixed in space: with the tool moving on at 0.12 m/s its
      damping alone pushes 12 N against the travel, and the spring stretches 4 cm in a
      0.3 s nudge, so every drag would read as a pull backwards along the path.
    - "spring": the force the viewer wrote into `xfrc_applied` (mjv_applyPerturbForce: a
      spring of vis.map.stiffness times the effective mass at the picked point, critically
      damped), rescaled to `stiffness` and moved to the tool.

    Ctrl+left-drag (rotation) on the tool passes its torque through in both modes."""

    def __init__(self, backend, *, stiffness: float = DRAG_STIFFNESS,
                 mode: str = "handle") -> None:
        from nudge.sim.model import TOOL_BODY, body_id

        if mode not in DRAG_MODES:
            raise ValueError(f"drag mode {mode!r}; valid: {', '.join(DRAG_MODES)}")
        self.m, self.d = backend.m, backend.d
        self.physics = backend.physics
        self.physics.external_enabled = True  # the viewer's drag arrives through `external`
        self.tool = body_id(self.m, TOOL_BODY)
        self.stiffness = stiffness  # [N/m]
        self.mode = mode
        self.anchor: np.ndarray | None = None  # [m] mouse point when the drag started

    def take(self, perturb) -> None:
        """Call right after viewer.sync(): move what it wrote to the physics agent."""
        import mujoco

        xfrc = self.d.xfrc_applied
        external = self.physics.external
        external[:] = 0.0
        sel = int(perturb.select)
        active = int(perturb.active) | int(perturb.active2)
        translating = 0 < sel < self.m.nbody and active & mujoco.mjtPertBit.mjPERT_TRANSLATE
        if not translating:
            self.anchor = None
        elif self.mode == "handle":
            if self.anchor is None:
                self.anchor = np.array(perturb.refselpos, dtype=float)
            external[:3] = self.stiffness * (perturb.refselpos - self.anchor)
        else:
            spring = self.m.vis.map.stiffness * max(float(perturb.localmass), 1e-9)
            external[:3] = xfrc[sel, :3] * (self.stiffness / spring)
        if sel == self.tool and active & mujoco.mjtPertBit.mjPERT_ROTATE:
            external[3:] = xfrc[sel, 3:]
        xfrc[:] = 0.0  # the physics agent writes the tool's row every step


def run(args: argparse.Namespace) -> int:
    from nudge.dsl import NudgeError
    from nudge.runtime.paths import RuleRuntimeError
    from nudge.sim.script import ScriptError

    if args.script is not None and not args.script.is_file():
        print(f"nudge live: {args.script}: no such file", file=sys.stderr)
        return 2
    try:
        script = _script(args)
    except ScriptError as error:
        print(f"nudge live: {error}", file=sys.stderr)
        return 1
    problem = display_problem()
    if problem is not None:
        print(f"nudge live: {problem}. The live viewer needs a desktop session; use "
              "`nudge sim SCRIPT.yaml --backend mujoco` to replay a script without one.",
              file=sys.stderr)
        return 2
    base = args.script.parent if args.script is not None else Path(".")
    seed = script.seed if args.seed is None else args.seed
    noise = script.noise if args.noise is None else args.noise
    try:
        network, backend, log, recorder = build(script, base=base, seed=seed, rules=args.rules,
                                                noise=noise)
    except NudgeError as error:
        for diagnostic in error.diagnostics:
            print(diagnostic.render(error.sources.get(diagnostic.span.path)), file=sys.stderr)
        return 1
    except RuleRuntimeError as error:
        print(f"nudge live: {error.render()}", file=sys.stderr)
        return 1
    except (KeyError, ValueError, FileNotFoundError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else error
        print(f"nudge live: {message}", file=sys.stderr)
        return 2
    return _session(args, network, backend, log, recorder)


def _session(args, network, backend, log, recorder) -> int:
    import mujoco.viewer

    from nudge.runtime.paths import RuleRuntimeError

    drag = ViewerForce(backend, stiffness=args.drag_stiffness, mode=args.drag)
    before = set(threading.enumerate())
    try:
        viewer = mujoco.viewer.launch_passive(backend.m, backend.d)
    except Exception as error:  # noqa: BLE001 - any viewer failure is "no display" for us
        print(f"nudge live: the viewer could not start: {type(error).__name__}: {error}",
              file=sys.stderr)
        return 2
    ui_threads = [t for t in threading.enumerate() if t not in before]
    shape = network.value("shape")
    print(f"live: {shape}, period {network.carttraj.traj.period:g} s. Double-click the tool, "
          "then Ctrl+right-drag to nudge it; close the window (or Ctrl+C) to stop.",
          flush=True)
    sim_t, wall0 = 0.0, time.perf_counter()
    stopped = None
    try:
        with viewer:
            while viewer.is_running() and (args.duration is None or sim_t < args.duration):
                target = time.perf_counter() - wall0
                if target - sim_t > MAX_LAG:  # fell behind (window dragged, slow machine)
                    wall0 += target - sim_t - MAX_LAG
                    target = sim_t + MAX_LAG
                if args.duration is not None:
                    target = min(target, args.duration)
                network.run_until(target)
                sim_t = target
                viewer.sync()
                drag.take(viewer.perturb)
                pause = wall0 + sim_t + FRAME - time.perf_counter()
                if pause > 0:
                    time.sleep(pause)
    except KeyboardInterrupt:
        pass
    except RuleRuntimeError as error:  # a rule file failed: stop, and keep what was recorded
        stopped = error
        sim_t = network.scheduler.now
        log("run_stopped", {"t": sim_t, "error": error.render()})
        print(f"nudge live: the run stopped: {error.render()}", file=sys.stderr, flush=True)
    for thread in ui_threads:  # let the viewer close its window before the interpreter exits
        thread.join(timeout=5.0)
    final = network.carttraj.traj
    log("end", {"t": sim_t, "shape": final.family,
                "params": {k: round(v, 6) for k, v in final.params.items()}})
    print(f"stopped at {sim_t:.2f} s: {final.family}, {len(log.of_kind('impulse'))} "
          "impulses detected", flush=True)
    if args.out is not None:
        from nudge.sim.recorder import write_run

        write_run(args.out, log, recorder)
        print(f"wrote {args.out / 'events.jsonl'} and {args.out / 'trace.csv'}")
    return 1 if stopped is not None else 0
