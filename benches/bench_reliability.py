"""Reliability: bad input refused up front, faults survived, hard pushes handled, no data lost.

Runs every case class of docs/reliability.md as a user would meet it (the CLI in this
process for bad input; subprocesses for signals; the MuJoCo arm for pushes and faults),
judges each case by what a user sees (exit code, stderr, the run folder, events.jsonl), and
rewrites the table between the markers in docs/reliability.md.

Run:  python benches/bench_reliability.py [--no-write] [--quick]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import signal
import stat
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nudge.cli import main as nudge
from nudge.rules import rules_dir

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reliability.md"
BEGIN, END = "<!-- bench_reliability: begin -->", "<!-- bench_reliability: end -->"
START = "start: {shape: rectangle, width: 0.3, height: 0.2}\n"
BASE = START + "duration: 5\n"  # a valid script, to which each bad case adds one mistake
KIN = START + "duration: 2\nbackend: kinematic\n"


@dataclass
class Case:
    group: str
    name: str
    outcome: str = ""  # "refused", "survived", or "FAILED: why"
    lost: bool = False  # a run that ended without its data on disk


@dataclass
class Report:
    cases: list[Case] = field(default_factory=list)

    def add(self, group: str, name: str, check: Callable[[], tuple[str, bool]]) -> None:
        try:
            outcome, lost = check()
        except Exception as error:  # noqa: BLE001 - a bench reports, it does not stop
            outcome, lost = f"FAILED: {type(error).__name__}: {error}", False
        self.cases.append(Case(group, name, outcome, lost))
        print(f"  {group:<18} {name:<52} {outcome}", flush=True)


def strict_events(path: Path) -> list[dict]:
    def refuse(token: str):
        raise ValueError(f"not JSON: {token}")

    return [json.loads(line, parse_constant=refuse) for line in path.read_text().splitlines()]


def cli(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = nudge(args)
    return code, out.getvalue(), err.getvalue()


# ---- bad scripts ----------------------------------------------------------------------------
BAD_SCRIPTS = {
    "period: .inf": (BASE + "period: .inf\n", "period"),
    "period: .nan": (BASE + "period: .nan\n", "period"),
    "period: 1e12": (BASE + "period: 1e12\n", "period"),
    "duration: -1": (START + "duration: -1\n", "duration"),
    "start.width: .inf": ("start: {shape: rectangle, width: .inf}\nduration: 5\n", "width"),
    "start.width: 1000": ("start: {shape: rectangle, width: 1000}\nduration: 5\n", "width"),
    "start.shape unknown": ("start: {shape: hexagonal}\nduration: 5\n", "start.shape"),
    "force: [.nan, 15]": (BASE + "impulses:\n  - {at: 1, force: [.nan, 15]}\n", "force"),
    "force: [9000, 0]": (BASE + "impulses:\n  - {at: 1, force: [9000, 0]}\n", "force"),
    "noise: .inf": (BASE + "noise: .inf\n", "noise"),
    "at: .inf": (BASE + "impulses:\n  - {at: .inf, force: [1, 1]}\n", "at"),
    "at after the end": (START + "duration: 5\nimpulses:\n  - {at: 9, force: [1, 1]}\n", "at"),
    "near: [.nan, 0]": (BASE + "impulses:\n  - {near: [.nan, 0], force: [1, 1]}\n", "near"),
    "within: .inf": (BASE + "impulses:\n  - {near: [0, 0], within: .inf, force: [1, 1]}\n",
                     "within"),
    "duration: true": (BASE + "impulses:\n  - {at: 1, force: [1, 1], duration: true}\n",
                       "duration"),
    "duration: 1e-9": (BASE + "impulses:\n  - {at: 1, force: [1, 1], duration: 1e-9}\n",
                       "duration"),
    "duration: 30 (no hold)": (BASE + "impulses:\n  - {at: 1, force: [1, 1], duration: 30}\n",
                               "duration"),
    "seed: -1": (BASE + "seed: -1\n", "seed"),
    "duplicate key": (START + "duration: 3\nduration: 4\n", "duration"),
    "unknown key": (BASE + "duraton: 3\n", "duraton"),
    "faults: unknown kind": (BASE + "faults:\n  - {at: 1, duration: 1, kind: melted}\n",
                             "faults.0.kind"),
    "faults: .nan at": (BASE + "faults:\n  - {at: .nan, duration: 1, kind: nan}\n",
                        "faults.0.at"),
    "directive: both": (BASE + "directives:\n  - {at: 1, remove: cross, add: x.nudge}\n",
                        "directives"),
    "not YAML": ("start: [unclosed\n", "not valid YAML"),
    "not a mapping": ("- just\n- a list\n", "script"),
}


def bad_script(tmp: Path, text: str, field_name: str) -> tuple[str, bool]:
    script = tmp / "bad.yaml"
    script.write_text(text)
    out = tmp / "bad_run"
    code, _, err = cli(["sim", str(script), "--out", str(out), "--no-plot"])
    if code not in (1, 2) or "Traceback" in err:
        return f"FAILED: exit {code}: {err.strip()[:80]}", False
    if field_name not in err:
        return f"FAILED: the message does not name {field_name!r}: {err.strip()[:80]}", False
    if out.exists():
        return "FAILED: a run folder was made for a refused script", False
    return "refused", False


# ---- bad output folders ---------------------------------------------------------------------
def bad_out(tmp: Path, kind: str) -> tuple[str, bool]:
    script = tmp / "ok.yaml"
    script.write_text(KIN)
    if kind == "a file":
        out = tmp / "file.txt"
        out.write_text("x")
    elif kind == "under a file":
        (tmp / "plain").write_text("x")
        out = tmp / "plain" / "run"
    elif kind == "unwritable":
        if os.geteuid() == 0:
            return "not tried: root may write anywhere", False
        locked = tmp / "locked"
        locked.mkdir(exist_ok=True)
        locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
        out = locked / "run"
    elif kind == "another script's run":
        other = tmp / "other.yaml"
        other.write_text(KIN)
        out = tmp / "others_run"
        assert cli(["sim", str(other), "--out", str(out), "--no-plot"])[0] == 0
    else:  # a folder of other files
        out = tmp / "mine"
        out.mkdir(exist_ok=True)
        (out / "thesis.tex").write_text("x")
    before = time.perf_counter()
    code, _, err = cli(["sim", str(script), "--out", str(out), "--no-plot"])
    took = time.perf_counter() - before
    if kind == "unwritable":
        (tmp / "locked").chmod(stat.S_IRWXU)
    if code != 2 or "Traceback" in err:
        return f"FAILED: exit {code}: {err.strip()[:80]}", False
    if took > 1.5:
        return f"FAILED: refused only after {took:.1f} s (simulated first?)", False
    return "refused", False


# ---- rule files -----------------------------------------------------------------------------
def rule_case(tmp: Path, name: str, make: Callable[[Path], Path]) -> tuple[str, bool]:
    folder = tmp / f"rules_{abs(hash(name)) % 10_000}"
    folder.mkdir(exist_ok=True)
    target = make(folder)
    outcomes = []
    for fmt in ("text", "json"):
        args = ["check", str(target)] + (["--format", "json"] if fmt == "json" else [])
        code, out, err = cli(args)
        if code == 3 or "Traceback" in out + err:
            return f"FAILED: exit {code} ({fmt})", False
        if fmt == "json":
            json.loads(out)  # valid JSON on every exit
        outcomes.append(code)
    return ("refused" if outcomes[0] else "checked clean"), False


def nested(folder: Path) -> Path:
    path = folder / "deep.nudge"
    path.write_text('use "features.nudge"\n' + "x = " + "(" * 250 + "1" + ")" * 250 + "\n")
    return path


def chained_not(folder: Path) -> Path:
    shipped = (rules_dir() / "cross.nudge").read_text()
    path = folder / "nots.nudge"
    path.write_text(shipped.replace("if ", "if " + "not " * 500, 1))
    return path


def symlink_loop(folder: Path) -> Path:
    loop = folder / "loop.nudge"
    if not loop.is_symlink():
        loop.symlink_to(loop)
    return folder


def fifo(folder: Path) -> Path:
    pipe = folder / "pipe.nudge"
    if not pipe.exists():
        os.mkfifo(pipe)
    return folder


def huge(folder: Path) -> Path:
    path = folder / "huge.nudge"
    path.write_text("# " + "x" * (10 * 1024 * 1024) + "\n")
    return path


def reads_passwd(folder: Path) -> Path:
    path = folder / "steal.nudge"
    path.write_text('use "/etc/passwd"\nuse "../../../../etc/passwd"\n')
    return path


def empty(folder: Path) -> Path:
    return folder


def many_features(count: int) -> Callable[[Path], Path]:
    """The shipped rules plus an agent whose one rule reads `count` of the shipped features
    (each one that has a set), every one a feature the runtime provides."""

    def make(folder: Path) -> Path:
        from nudge.dsl import load_program

        for shipped in rules_dir().glob("*.nudge"):
            (folder / shipped.name).write_text(shipped.read_text())
        program = load_program([rules_dir()], roots=[rules_dir()])
        homes = {Path(f.decl.span.path).name for f in program.features.values()}
        tests = [f"{name} is {next(iter(feature.values if feature.categorical else feature.sets))}"
                 for name, feature in program.features.items()
                 if feature.categorical or feature.sets][:count]
        (folder / "wide.nudge").write_text(
            "".join(f'use "{home}"\n' for home in sorted(homes))
            + f'\nshape agent wide "reads {len(tests)} features" {{\n'
            "    votes_for: rectangle\n    half_life: 30 s\n    threshold: 0.25\n"
            "    floor: 0.45\n    otherwise: ignore\n\n    rule all: when "
            + "\n        and ".join(tests) + "\n        then excite 0.35\n}\n")
        return folder

    return make


# ---- interrupted runs -----------------------------------------------------------------------
def interrupted(tmp: Path, how: str) -> tuple[str, bool]:
    script = tmp / f"long_{how}.yaml"
    out = tmp / f"run_{how}"
    if how == "SIGKILL":  # a previous run first: it must survive the killed one whole
        script.write_text(START + "duration: 1\nbackend: kinematic\n")
        assert cli(["sim", str(script), "--out", str(out), "--no-plot"])[0] == 0
        before = {p.name: p.read_bytes() for p in out.iterdir()}
    script.write_text(START + "duration: 3600\nbackend: kinematic\n")
    child = subprocess.Popen([sys.executable, "-m", "nudge.cli", "sim", str(script), "--out",
                              str(out), "--no-plot"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    time.sleep(4.0)
    os.killpg(child.pid, getattr(signal, how))
    _, err = child.communicate(timeout=60)
    if how == "SIGKILL":
        after = {p.name: p.read_bytes() for p in out.iterdir()}
        partial = list(tmp.glob(f".{out.name}.partial-*"))
        if after != before:
            return "FAILED: the previous run was touched", True
        if not partial or not strict_events(partial[0] / "events.jsonl"):
            return "FAILED: nothing of the killed run on disk", True
        return "survived (previous run whole; stream kept beside it)", False
    expected = 128 + getattr(signal, how)
    if child.returncode != expected or "Traceback" in err:
        return f"FAILED: exit {child.returncode}", False
    events = strict_events(out / "events.jsonl")
    if events[-1]["kind"] != "end" or events[-1]["reason"] != "interrupted":
        return "FAILED: no end event saying why", True
    return "survived (run folder whole, end: interrupted)", False


# ---- faults in a running network ------------------------------------------------------------
def token_holder(at: float) -> tuple[str, bool]:
    from nudge.sessions.script import Directive, load_script
    from nudge.sessions.session import run_script

    examples = ROOT / "examples"
    script = load_script(examples / "figure6.yaml").model_copy(
        update={"directives": (Directive(at=at, remove="triangle"),)})
    result = run_script(script, base=examples, backend="kinematic")
    changes = [(e["from"], e["to"]) for e in result.events.of_kind("shape")]
    if changes[:1] != [("triangle", "rectangle")]:
        return f"FAILED: shape changes {changes}", False
    return "survived (the runner-up took the lapsed token)", False


def sensor_fault(kind: str) -> tuple[str, bool]:
    from nudge.sessions.script import parse_script
    from nudge.sessions.session import run_script

    text = (START + "duration: 6\nbackend: kinematic\nnoise: 0.3\nimpulses:\n"
            "  - {at: 1, force: [12, 0], duration: 0.6, profile: square}\n"
            "  - {at: 4, force: [12, 0], duration: 0.3}\n"
            f"faults:\n  - {{at: 1.2, duration: 0.5, kind: {kind}}}\n")
    result = run_script(parse_script(text))
    faults = result.events.of_kind("sensor_fault")
    impulses = result.events.of_kind("impulse")
    if [f["state"] for f in faults] != ["start", "end"] or faults[0]["fault"] != kind:
        return f"FAILED: fault events {[(f['fault'], f['state']) for f in faults]}", False
    if [round(i["t_start"]) for i in impulses] != [4]:
        return f"FAILED: impulses at {[i['t_start'] for i in impulses]}", False
    json.loads(json.dumps(result.events.events, allow_nan=False))
    return "survived (logged; no nudge read; next gesture read)", False


# ---- the arm under hard pushes --------------------------------------------------------------
def push(fx: float, fz: float, duration: float, *, profile: str = "square",
         until: float = 12.0, expect_stop: bool = True, expect_back: float | None = 3.0,
         distance_bound: bool = True, max_past: float = 1.0) -> tuple[str, bool]:
    from nudge.sessions.script import parse_script
    from nudge.sessions.session import assemble

    text = (f"start: {{shape: rectangle, width: 0.30, height: 0.20}}\nperiod: 8\n"
            f"duration: {until}\nimpulses:\n  - {{at: 1, force: [{fx:.3f}, {fz:.3f}], "
            f"duration: {duration}, profile: {profile}}}\n")
    session = assemble(parse_script(text), backend="mujoco")
    d, m, backend = session.backend.d, session.backend.m, session.backend
    low, high = m.jnt_range[:, 0], m.jnt_range[:, 1]
    ts, past, off = [], [], []

    def probe(t: float) -> None:
        ts.append(t)
        past.append(float(np.degrees(np.maximum(low - d.qpos, d.qpos - high)).max()))
        off.append(float(np.linalg.norm(backend.position - backend.reference)))

    session.network.add_task("probe", 0.001, probe)
    session.network.run_until(until)
    ts, past, off = np.array(ts), np.array(past), np.array(off)
    stops = session.events.of_kind("protective_stop")
    release = 1.0 + duration
    worst = past.max()
    text_out = f"{worst:+.2f} deg from range"
    if worst > max_past:
        return f"FAILED: a joint {worst:.2f} deg past its range", False
    short = f"; SHORT: a joint {worst:.2f} deg past its range" if worst > 1.0 else ""
    if expect_stop != bool(stops):
        return f"FAILED: {len(stops)} protective stops", False
    after = ts > release
    far = np.nonzero(off[after] > 0.002)[0]
    home = (ts[after][far[-1] + 1] - release) if len(far) and far[-1] + 1 < after.sum() \
        else (0.0 if not len(far) else math.inf)
    travel = off[after][0]
    if expect_back is not None:
        bound = max(expect_back, 0.5 + 1.3 * travel / 0.25) if distance_bound else expect_back
        if home > bound:
            return (f"FAILED: back within 2 mm only after {home:.2f} s (pushed "
                    f"{travel * 1000:.0f} mm)"), False
        if home > expect_back:
            return (f"survived; SHORT: back in {home:.2f} s, over {expect_back:g} s (pushed "
                    f"{travel * 1000:.0f} mm, beyond the motors; {text_out})"), False
        return f"survived, back in {home:.2f} s ({text_out}{short})", False
    return f"survived ({text_out}{short})", False


def non_finite() -> tuple[str, bool]:
    from nudge.sessions.script import parse_script
    from nudge.sessions.session import assemble

    session = assemble(parse_script(START + "period: 8\nduration: 8\n"), backend="mujoco")
    d = session.backend.d
    tips = []

    def inject(t: float) -> None:
        if abs(t - 2.0) < 5e-4:
            d.qvel[1] = math.nan
        tips.append(np.array(session.backend.position, dtype=float))

    session.network.add_task("inject", 0.001, inject)
    session.network.run_until(8.0)
    [stop] = session.events.of_kind("protective_stop")
    jump = float(np.linalg.norm(np.diff(np.array(tips), axis=0), axis=1).max())
    if stop["cause"] != "non-finite state" or not session.events.of_kind("resume"):
        return "FAILED: no stop and resume", False
    if jump > 0.002:
        return f"FAILED: the tool jumped {jump * 1000:.0f} mm", False
    return "survived (step undone, stopped, resumed)", False


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-write", action="store_true", help="print only")
    parser.add_argument("--quick", action="store_true", help="fewer pushes (a smoke run)")
    args = parser.parse_args()
    report = Report()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="nudge-reliability-") as name:
        tmp = Path(name)
        print("bad scripts")
        for label, (text, field_name) in BAD_SCRIPTS.items():
            report.add("script", label, lambda t=text, f=field_name: bad_script(tmp, t, f))
        print("bad output folders")
        for kind in ("a file", "under a file", "unwritable", "another script's run",
                     "a folder of other files"):
            report.add("--out", kind, lambda k=kind: bad_out(tmp, k))
        print("rule files")
        for label, make in [("250 nested parentheses", nested), ("500 chained not", chained_not),
                            ("a symlink loop", symlink_loop), ("a FIFO named *.nudge", fifo),
                            ("a 10 MB file", huge), ('use "/etc/passwd"', reads_passwd),
                            ("an empty folder", empty), ("a rule reading 20 features",
                                                         many_features(20)),
                            ("a rule reading every shipped feature (29)",
                             many_features(30))]:
            report.add("rules", label, lambda mk=make, lb=label: rule_case(tmp, lb, mk))
        print("interrupted runs")
        for how in ("SIGINT", "SIGTERM", "SIGKILL"):
            report.add("interrupt", f"nudge sim, {how} at 4 s", lambda h=how: interrupted(tmp, h))
    print("faults in the network")
    for at in (0.5, 4.2, 5.05):
        report.add("token", f"holder removed at {at} s", lambda a=at: token_holder(a))
    for kind in ("nan", "inf", "stuck", "saturated", "dropout"):
        report.add("sensor", f"{kind} during a push", lambda k=kind: sensor_fault(k))
    print("the arm")
    angles = range(0, 360, 90) if args.quick else range(0, 360, 45)
    for angle in angles:
        fx, fz = 300 * math.cos(math.radians(angle)), 300 * math.sin(math.radians(angle))
        report.add("arm", f"300 N for 5 s toward {angle} deg",
                   lambda x=fx, z=fz: push(x, z, 5.0))
    for angle in angles:
        fx, fz = 3000 * math.cos(math.radians(angle)), 3000 * math.sin(math.radians(angle))
        report.add("arm", f"3,000 N for 0.3 s toward {angle} deg",
                   lambda x=fx, z=fz: push(x, z, 0.3, until=16.0, expect_back=None,
                                           max_past=2.0))
    report.add("arm", "1,000 N for 5 ms", lambda: push(1000, 0, 0.005, until=4.0,
                                                        expect_back=3.0))
    report.add("arm", "60 N lean for 30 s (hold)", lambda: push(0, -60, 30.0, profile="hold",
                                                              until=32.0, expect_stop=False,
                                                              expect_back=1.0,
                                                              distance_bound=False))
    report.add("arm", "a non-finite step", non_finite)
    took = time.perf_counter() - started
    failed = [c for c in report.cases if c.outcome.startswith("FAILED")]
    refused = sum(c.outcome == "refused" for c in report.cases)
    survived = sum(c.outcome.startswith("survived") for c in report.cases)
    short = sum("SHORT" in c.outcome for c in report.cases)
    untried = sum(c.outcome.startswith("not tried") for c in report.cases)
    lost = sum(c.lost for c in report.cases)
    clean = len(report.cases) - refused - survived - untried - len(failed)
    summary = (f"{len(report.cases)} cases tried: {refused} refused cleanly, {survived} faults "
               f"survived ({short} of them short of a target, marked SHORT), {clean} "
               f"checked clean, {untried} not tried, {len(failed)} failed; data lost: {lost}. "
               f"({took:.0f} s)")
    print(summary)
    if not args.no_write and not args.quick:
        write_doc(report, summary)
    return 1 if failed or lost else 0


def write_doc(report: Report, summary: str) -> None:
    rows = ["| class | case | outcome |", "|---|---|---|"]
    rows += [f"| {c.group} | {c.name.replace('|', '/')} | {c.outcome} |" for c in report.cases]
    table = "\n".join([BEGIN, "", summary, "", *rows, "", END])
    text = DOC.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(head + table + tail)
    print(f"wrote the table into {DOC.relative_to(ROOT)}")


if __name__ == "__main__":
    sys.exit(main())
