"""Shapes beyond the paper, from rule files alone: the shipped diamond and ellipse, a user's
own folder passed with --rules, and a rule file that fails at run time."""

from __future__ import annotations

import functools
import json
import shutil
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.rules import rules_dir
from nudge.sessions.script import load_script
from nudge.sessions.session import run_script

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BOTH_BACKENDS = pytest.mark.parametrize("backend", ["kinematic", "mujoco"])


def shape_changes(result) -> list[tuple[str, str]]:
    return [(e["from"], e["to"]) for e in result.events.of_kind("shape")]


def impulses_before(result, t: float) -> int:
    return sum(e["t"] <= t for e in result.events.of_kind("impulse"))


@functools.cache
def example(shape: str, backend: str):
    return run_script(load_script(EXAMPLES / f"{shape}.yaml"), base=EXAMPLES, backend=backend)


@BOTH_BACKENDS
@pytest.mark.parametrize(("shape", "impulses"), [("diamond", 2), ("ellipse", 1)])
def test_the_gesture_reaches_the_new_shape_and_back(backend, shape, impulses):
    result = example(shape, backend)
    assert shape_changes(result) == [("rectangle", shape), (shape, "rectangle")]
    first = result.events.of_kind("shape")[0]["t"]
    # the documented gestures: two neighbouring sides' middles; one firm push across a corner
    assert impulses_before(result, first) == impulses
    assert result.events.of_kind("param") == []
    start = result.events.of_kind("start")[0]
    assert shape in start["families"] and start["family_colors"][shape]


def test_the_arm_traces_the_ellipse_it_was_asked_for():
    result = example("ellipse", "mujoco")
    t0, t1 = (e["t"] for e in result.events.of_kind("shape"))
    rows = [r for r in result.trace.rows if t0 + 3.0 <= r[0] <= t1 - 0.5]
    assert rows
    width, height = 0.30, 0.20
    for row in rows[::25]:
        x, z = row[1], row[2]
        assert abs((x / (width / 2)) ** 2 + (z / (height / 2)) ** 2 - 1) < 0.05


def own_folder(tmp_path: Path) -> Path:
    """A user's folder: the shipped shared files, the paper's rectangle, and a new shape."""
    folder = tmp_path / "myshapes"
    folder.mkdir()
    for name in ("parameters.nudge", "families.nudge", "features.nudge", "rectangle.nudge"):
        shutil.copy(rules_dir() / name, folder / name)
    (folder / "kite.nudge").write_text('''
use "features.nudge"

family kite "a kite: pointed at the top" {
    uses: width, height
    corner foot = (0 cm, -height / 2)
    corner right_tip = (width / 2, height / 8)
    corner head = (0 cm, height / 2)
    corner left_tip = (-width / 2, height / 8)
}

shape agent kite {
    half_life: 15 s
    threshold: 0.25
    floor: 0.45
    otherwise: ignore
    rule corner_in: when corner_distance is near and radial_angle is very inward
        then excite 0.3
}
''')
    (folder / "kite.yaml").write_text('''
start: {shape: rectangle, width: 0.30, height: 0.20}
period: 8
duration: 12
seed: 3
impulses:
  - {near: [0.15, 0.10], after: 1, force: [-10, -7], duration: 0.3}
  - {near: [-0.15, 0.10], after: 4, force: [10, -7], duration: 0.3}
''')
    return folder


@BOTH_BACKENDS
def test_a_family_and_agent_in_a_users_own_folder_run_with_rules(tmp_path, capsys, backend):
    folder = own_folder(tmp_path)
    assert main(["check", str(folder)]) == 0  # warnings only: the folder uses few features
    out = tmp_path / "run"
    code = main(["sim", str(folder / "kite.yaml"), "--rules", str(folder), "--backend",
                 backend, "--out", str(out), "--no-plot"])
    assert code == 0, capsys.readouterr().err
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert [e["to"] for e in events if e["kind"] == "shape"] == ["kite"]


def test_a_rule_file_that_fails_at_run_time_stops_with_exit_1_and_keeps_the_run(tmp_path,
                                                                                 capsys):
    folder = own_folder(tmp_path)
    kite = folder / "kite.nudge"
    # drawn fine at the checker's grid (width 10, 25 and 40 cm), degenerate at 30 cm
    kite.write_text(kite.read_text().replace(
        "corner right_tip = (width / 2, height / 8)",
        "corner right_tip = (abs(width - 30 cm) / 4 + 0.1 cm, height / 8)").replace(
        "corner foot = (0 cm, -height / 2)",
        "corner foot = (0.1 cm, height / 8)"))
    assert main(["check", str(folder)]) == 0, capsys.readouterr().out
    out = tmp_path / "run"
    code = main(["sim", str(folder / "kite.yaml"), "--rules", str(folder), "--backend",
                 "kinematic", "--out", str(out), "--no-plot"])
    err = capsys.readouterr().err
    assert code == 1
    assert f"{kite}:" in err and "kite" in err and "Traceback" not in err
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    kinds = [e["kind"] for e in events]
    assert kinds[0] == "start" and "impulse" in kinds and "run_stopped" in kinds
    assert (out / "trace.csv").stat().st_size > 0
