"""`nudge live`: the MuJoCo PUMA in MuJoCo's interactive viewer, nudged by a person.

The network is built as `nudge sim` builds it (rule files, carttraj, preprocessing, the
MuJoCo backend's four agents), from a script or from `--shape/--width/...`, and the
scheduler is stepped in real time while `mujoco.viewer.launch_passive` shows the arm.

The view (`nudge.sim.live_scene`): the camera faces the path plane from the operator's side
(`--camera`); the viewer's user scene shows the reference path (the one being left fades
out during a blend), the tool's trail over the last lap, each detected impulse as a
numbered arrow for a few seconds and the force being applied; its text overlay shows the
shape, the size, the token holder, the runner-up and every agent's confidence as a bar.

Nudging: double-click the tool (or any link) to select it, then Ctrl+right-drag. At each
`viewer.sync()` the viewer writes its perturbation into `xfrc_applied`; right after the sync
`ViewerForce` turns the drag into a force ON THE TOOL for the physics agent, so the wrist
sensor feels it (a force left on another link would move the arm unseen by the sensor, and
the physics agent rewrites the tool's `xfrc_applied` every step anyway). The drag is
projected onto the path plane: the part along the plane's normal is dropped (and said so
once), since the perception reads only in-plane forces. By default it is a force handle,
200 N/m of mouse travel (`--drag-stiffness`): about 10 N for a 50 px drag at the default
camera in an 800 px high window; `--drag spring` uses the viewer's own damped spring
instead (see `ViewerForce`). The arrow keys give a 15 N, 0.3 s nudge at the tool in their
direction (`KeyNudges`), for people without a mouse. A script's impulses go in on top.

Escape or closing the window stops; so does the end of a script's `duration` (unless
`--forever`). `--out` then writes the run folder as `nudge sim` does, figure included.

Without a display (neither DISPLAY nor WAYLAND_DISPLAY set, or no window can be opened) it
says so and exits with code 2: the viewer would otherwise end the process from C.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from nudge.arguments import seed
from nudge.run_folders import Signals, refused, write
from nudge.sim.live_input import (
    DRAG_MODES,
    DRAG_STIFFNESS,
    KEY_ESCAPE,
    KEY_HOME,
    KeyNudges,
    ViewerForce,
)

CAMERA_NAMES = ("task", "side", "top", "stock")  # kept equal to nudge.sim.live_scene.CAMERAS

HELP = "run the MuJoCo robot live in MuJoCo's viewer and nudge its tool with the mouse"

FRAME = 1.0 / 60.0  # [s] wall time between viewer syncs
MAX_LAG = 0.1  # [s] if the simulation falls further behind real time, it skips ahead
CAMERA_FRAMES = 10  # the first frames re-set the camera: the viewer resets it while starting
HELP_LINE = ("double-click the arm, Ctrl+right-drag: nudge the tool; arrow keys: a 15 N "
             "nudge; Esc: stop")
_PRINTED = ("shape", "param", "impulse", "agent_fault", "reconfigure", "reconfigure_failed",
            "sensor_fault", "protective_stop", "resume", "blow", "token")

_PROBE = "import sys, glfw\nok = glfw.init()\nglfw.terminate()\nsys.exit(0 if ok else 1)\n"


CONTROLS = """controls in the window:
  double-click any link, then Ctrl+right-drag   nudge the tool (in the path plane)
  arrow keys                                    a 15 N, 0.3 s nudge in that direction
  Home                                          back to the --camera view
  Escape, or close the window                   stop (the run folder is written)
see docs/live.md"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = CONTROLS
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("script", type=Path, nargs="?", default=None,
                        help="impulse script (YAML) whose start, impulses and seed to use")
    parser.add_argument("--shape", default="rectangle", help="start family (no script)")
    parser.add_argument("--width", type=float, default=0.30, help="[m] (no script)")
    parser.add_argument("--height", type=float, default=0.20, help="[m] (no script)")
    parser.add_argument("--thickness", type=float, default=0.06, help="[m] cross only")
    parser.add_argument("--period", type=float, default=8.0, help="[s] per lap (no script)")
    parser.add_argument("--noise", type=float, default=None,
                        help="[N] wrench noise std (default: the script's, else 0)")
    parser.add_argument("--seed", type=seed, default=None, help="overrides the script's seed")
    parser.add_argument("--rules", type=Path, default=None,
                        help="folder of rule files (default: the script's, else the shipped)")
    parser.add_argument("--duration", type=float, default=None,
                        help="[s] stop after this much simulated time (default: the "
                             "script's duration; without a script, when closed)")
    parser.add_argument("--forever", action="store_true",
                        help="ignore the script's duration: run until the window is closed")
    parser.add_argument("--camera", choices=tuple(CAMERA_NAMES), default="task",
                        help="the starting view: task (facing the path plane from the "
                             "operator's side), side, top, or stock (MuJoCo's default)")
    parser.add_argument("--drag-stiffness", type=float, default=DRAG_STIFFNESS,
                        help="[N/m] force per metre of Ctrl+right-drag (default: about 10 N "
                             "for 50 px at the task camera)")
    parser.add_argument("--drag", choices=DRAG_MODES, default="handle",
                        help="handle: the drag's length sets the force; spring: the viewer's "
                             "own damped spring force (see the module doc)")
    parser.add_argument("--out", type=Path, default=None,
                        help="folder for events.jsonl, trace.csv and figure.png when the "
                             "session ends")
    parser.add_argument("--no-plot", action="store_true", help="do not draw figure.png")
    parser.add_argument("--force", action="store_true",
                        help="write into --out even if it holds another script's run or "
                             "other files")


def display_problem() -> str | None:
    """Why no viewer window can be opened here, or None if one can."""
    import subprocess  # here, not at the top: every `nudge` command imports this module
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
    from nudge.sessions.script import load_script, parse_script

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


def build(script, *, base: Path, seed: int, rules: Path | None, noise: float,
          out: Path | None = None):
    """The session (network, backend, event log and trace) wired exactly as `nudge sim`
    wires it; with `out`, streamed there as it runs."""
    from nudge.sessions.session import assemble

    return assemble(script.model_copy(update={"noise": noise}), base=base,
                    backend="mujoco", seed=seed, rules=rules, observe=_print_event,
                    live=True, out=out)


def run(args: argparse.Namespace) -> int:
    from nudge.dsl import NudgeError
    from nudge.rule_folders import print_diagnostics
    from nudge.runtime.paths import RuleRuntimeError
    from nudge.sessions.script import ScriptError

    if args.script is not None and not args.script.is_file():
        print(f"nudge live: {args.script}: no such file", file=sys.stderr)
        return 2
    try:
        script = _script(args)
    except ScriptError as error:
        print(f"nudge live: {error}", file=sys.stderr)
        return 1
    if refused("live", args.out, script.source, force=args.force):  # before the session
        return 2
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
        session = build(script, base=base, seed=seed, rules=args.rules, noise=noise,
                        out=args.out)
    except NudgeError as error:
        print_diagnostics(error)
        return 1
    except RuleRuntimeError as error:
        print(f"nudge live: {error.render()}", file=sys.stderr)
        return 1
    except (KeyError, ValueError, FileNotFoundError) as error:
        message = error.args[0] if isinstance(error, KeyError) and error.args else error
        print(f"nudge live: {message}", file=sys.stderr)
        return 2
    return _session(args, script, session)


def _limit(args: argparse.Namespace, script) -> float | None:
    """[s] when the session stops by itself: --duration, else the script's duration (unless
    --forever or there is no script), else never."""
    if args.duration is not None:
        return args.duration
    if args.forever or args.script is None:
        return None
    return script.duration


class _StateGuard:
    """Undoes MuJoCo's own resets: Backspace in the viewer rewinds the simulation's data to
    the model's zero pose, which the network would read as the arm leaping across the room.
    The state is kept after every step of the loop and put back if the viewer changed it."""

    def __init__(self, m, d, report=print) -> None:
        import mujoco

        self.m, self.d, self.report = m, d, report
        self.spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self.state = np.empty(mujoco.mj_stateSize(m, self.spec))
        self.time = float(d.time)
        self._told = False
        self.keep()

    def keep(self) -> None:
        import mujoco

        mujoco.mj_getState(self.m, self.d, self.state, self.spec)
        self.time = float(self.d.time)

    def check(self) -> bool:
        """Put the kept state back if something else changed it; True if it did."""
        import mujoco

        if self.d.time == self.time:
            return False
        mujoco.mj_setState(self.m, self.d, self.state, self.spec)
        mujoco.mj_forward(self.m, self.d)
        if not self._told:
            self._told = True
            self.report("live: the viewer's reset (Backspace) is undone: the network's arm "
                        "cannot jump. Press Escape to end the session.")
        return True


class _Pace:
    """Says once when the session runs well below real time (slow rendering, a busy
    machine): then every nudge lasts longer in wall time than it says."""

    WINDOW = 5.0  # [s] of wall time per measurement

    def __init__(self, report=print) -> None:
        self.report = report
        self.start = (time.perf_counter(), 0.0)
        self.told = False

    def tick(self, sim_t: float) -> None:
        wall, sim0 = self.start
        now = time.perf_counter()
        if self.told or now - wall < self.WINDOW:
            return
        share = (sim_t - sim0) / (now - wall)
        if share < 0.8:
            self.told = True
            self.report(f"live: the simulation runs at {share * 100:.0f} % of real time "
                        "here: the viewer draws too slowly (software OpenGL, or a busy "
                        "machine). Everything still happens, more slowly.")
        self.start = (now, sim_t)


def _session(args, script, session) -> int:
    import threading  # here, not at the top: every `nudge` command imports this module

    import mujoco.viewer

    from nudge.runtime.paths import RuleRuntimeError
    from nudge.sim.live_scene import LiveScene, set_camera

    network, backend, log = session.network, session.backend, session.events
    drag = ViewerForce(backend, stiffness=args.drag_stiffness, mode=args.drag)
    keys = KeyNudges()
    escape, recenter = threading.Event(), threading.Event()

    def on_key(key: int) -> None:  # on the viewer's UI thread
        if key == KEY_ESCAPE:
            escape.set()
        elif key == KEY_HOME:
            recenter.set()
        else:
            keys.press(key)

    physics = backend.physics
    physics.person = keys.force  # every physics step: the same nudge at any frame rate
    live = LiveScene(network, backend, log, title=script.source, help_text=HELP_LINE)
    limit = _limit(args, script)
    before = set(threading.enumerate())
    try:
        viewer = mujoco.viewer.launch_passive(backend.m, backend.d, key_callback=on_key,
                                              show_left_ui=False, show_right_ui=False)
    except Exception as error:  # noqa: BLE001 - any viewer failure is "no display" for us
        print(f"nudge live: the viewer could not start: {type(error).__name__}: {error}",
              file=sys.stderr)
        if session.stream is not None:  # nothing ran: leave no half-made run behind
            session.stream.discard()
        return 2
    ui_threads = [t for t in threading.enumerate() if t not in before]
    frames = 0
    shape = network.value("shape")
    until = f"for {limit:g} s" if limit is not None else "until you close the window"
    print(f"live: {shape}, period {network.carttraj.traj.period:g} s, {until}. "
          f"{HELP_LINE}; Home: back to the {args.camera} view.", flush=True)
    guard, pace = _StateGuard(backend.m, backend.d), _Pace()
    sim_t, wall0 = 0.0, time.perf_counter()
    stopped = None
    reason = "closed"
    signals = Signals()
    try:
        with signals, viewer:
            while viewer.is_running():
                if escape.is_set():
                    reason = "escape"
                    break
                if limit is not None and sim_t >= limit:
                    reason = "duration"
                    break
                target = time.perf_counter() - wall0
                if target - sim_t > MAX_LAG:  # fell behind: go on from here, not catch up
                    wall0 += target - sim_t - MAX_LAG
                    target = sim_t + MAX_LAG
                if limit is not None:
                    target = min(target, limit)
                guard.check()
                network.run_until(target)
                guard.keep()
                sim_t = target
                pace.tick(sim_t)
                live.update(sim_t, applying=physics.external[:3].copy())
                with viewer.lock():
                    viewer.user_scn.ngeom = 0
                    live.draw(viewer.user_scn)
                    if frames < CAMERA_FRAMES or recenter.is_set():
                        set_camera(viewer.cam, args.camera, backend.m)  # the viewer sets
                        recenter.clear()  # its own camera while it starts
                viewer.set_texts(live.overlay())  # takes the viewer's lock itself
                viewer.sync()
                frames += 1
                guard.check()
                with viewer.lock():
                    drag.take(viewer.perturb)
                pause = wall0 + sim_t + FRAME - time.perf_counter()
                if pause > 0:
                    time.sleep(pause)
    except KeyboardInterrupt:
        reason = "interrupted"
    except RuleRuntimeError as error:  # a rule file failed: stop, and keep what was recorded
        stopped, reason = error, "rule error"
        sim_t = network.scheduler.now
        log("run_stopped", {"t": sim_t, "error": error.render()})
        print(f"nudge live: the run stopped: {error.render()}", file=sys.stderr, flush=True)
    except Exception as error:  # noqa: BLE001 - a plant fault ends the session, not its record
        stopped, reason = error, "fault"
        sim_t = network.scheduler.now
        detail = f"{type(error).__name__}: {error}"
        log("run_stopped", {"t": sim_t, "error": detail})
        print(f"nudge live: internal error: the run stopped at {sim_t:g} s: {detail}",
              file=sys.stderr, flush=True)
    for thread in ui_threads:  # let the viewer close its window before the interpreter exits
        thread.join(timeout=5.0)
    final = network.carttraj.traj
    result = session.finish(sim_t, reason=reason)
    count = len(log.of_kind("impulse"))
    print(f"stopped at {sim_t:.2f} s ({reason}): {final.family}, {count} "
          f"impulse{'s' if count != 1 else ''} detected", flush=True)
    if args.out is not None:
        written = write("live", args.out, result.write, plot=not args.no_plot)
        if reason == "interrupted":
            return signals.exit_code
        return max(written, _stopped_code(stopped))
    if reason == "interrupted":
        return signals.exit_code
    return _stopped_code(stopped)


def _stopped_code(stopped: BaseException | None) -> int:
    """0 for a session that ended as asked, 1 for a rule error, 3 for a fault of ours."""
    from nudge.runtime.paths import RuleRuntimeError

    if stopped is None:
        return 0
    return 1 if isinstance(stopped, RuleRuntimeError) else 3


