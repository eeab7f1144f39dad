"""Replaying impulse scripts on the kinematic backend: examples, determinism, robustness."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.sessions.script import ScriptError, load_script, parse_script
from nudge.sessions.session import assemble, run_script

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# Every example must do what its comment says on the fast compliance model and on the real
# MuJoCo arm (whole runs: about 7 s of wall time for all four on MuJoCo).
BOTH_BACKENDS = pytest.mark.parametrize("backend", ["kinematic", "mujoco"])


def replay(name: str, **kwargs):
    script = load_script(EXAMPLES / f"{name}.yaml")
    updates = {k: kwargs.pop(k) for k in ("jitter", "directives") if k in kwargs}
    if updates:
        script = script.model_copy(update=updates)
    return run_script(script, base=EXAMPLES, backend=kwargs.pop("backend", "kinematic"),
                      **kwargs)


def shape_changes(result) -> list[tuple[str, str]]:
    return [(e["from"], e["to"]) for e in result.events.of_kind("shape")]


def impulses_before(result, t: float) -> int:
    return sum(e["t"] <= t for e in result.events.of_kind("impulse"))


@BOTH_BACKENDS
def test_figure6_goes_triangle_rectangle_triangle_in_few_impulses(backend):
    result = replay("figure6", backend=backend)
    assert shape_changes(result) == [("triangle", "rectangle"), ("rectangle", "triangle")]
    first, second = (e["t"] for e in result.events.of_kind("shape"))
    assert impulses_before(result, first) == 2  # f1 and f2 on the hypotenuse
    assert 1 <= impulses_before(result, second) - 2 <= 3  # within f3, f4, f5
    assert result.events.of_kind("param") == []


def test_the_holder_lets_every_voter_answer_an_impulse_before_it_passes_the_token():
    from nudge.runtime.shell import ARBITRATION_SETTLE

    result = replay("figure6")
    for shape in result.events.of_kind("shape"):
        last = max(e["t"] for e in result.events.of_kind("impulse") if e["t"] <= shape["t"])
        assert shape["t"] - last >= ARBITRATION_SETTLE


@BOTH_BACKENDS
def test_width_example_widens_by_reflex_then_by_vote(backend):
    result = replay("width", backend=backend)
    changes = result.events.of_kind("param")
    assert [(c["name"], c["reflex"]) for c in changes] == [("width", True), ("width", False)]
    assert all(c["to"] > c["from"] for c in changes)
    end = result.events.of_kind("end")[0]
    assert end["shape"] == "rectangle" and end["params"]["height"] == 0.18
    assert end["params"]["width"] > 0.24 + 0.04


@BOTH_BACKENDS
def test_thickness_example_thickens_then_thins_the_cross(backend):
    result = replay("thickness", backend=backend)
    changes = [(c["name"], c["from"], c["to"]) for c in result.events.of_kind("param")]
    assert changes == [("thickness", 0.06, 0.07), ("thickness", 0.07, 0.06)]
    assert shape_changes(result) == []


@BOTH_BACKENDS
def test_pick_example_reaches_pick_and_place(backend):
    result = replay("pick", backend=backend)
    assert shape_changes(result) == [("rectangle", "pick")]
    assert impulses_before(result, result.events.of_kind("shape")[0]["t"]) == 1  # firm


def test_same_script_and_seed_give_identical_logs(tmp_path):
    first, second = replay("figure6"), replay("figure6")
    first.write(tmp_path / "a")
    second.write(tmp_path / "b")
    for name in ("events.jsonl", "trace.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    other = replay("figure6", seed=99)
    assert other.events.dumps() != first.events.dumps()


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_jittered_agent_rates_reach_the_same_shape_decisions(seed):
    result = replay("figure6", jitter=0.3, seed=seed)
    assert shape_changes(result) == [("triangle", "rectangle"), ("rectangle", "triangle")]


def test_removing_the_confusion_agent_degrades_gracefully():
    from nudge.sessions.script import Directive

    result = replay("figure6", directives=(Directive(at=0.5, remove="confusion"),))
    assert [e.get("remove") for e in result.events.of_kind("reconfigure")] == ["confusion"]
    assert result.events.of_kind("agent_fault") == []
    assert shape_changes(result) == [("triangle", "rectangle"), ("rectangle", "triangle")]
    late = [e for e in result.events.of_kind("evaluation") if e["t"] > 1.0]
    fired = {label for e in late for label, _ in e["fired"]}
    assert not fired & {"shapes_contending", "shapes_settled"}  # they read `confusion`


@pytest.mark.parametrize(("text", "field"), [
    ("start: {shape: rectangle}\nduration: -1\n", "duration"),
    ("start: {shape: rectangle}\nduration: 5\nimpulses: [{force: [1, 2, 3], at: 1}]\n",
     "impulses.0.force"),
    ("start: {shape: rectangle}\nduration: 5\nimpulses: [{force: [1, 2]}]\n", "impulses.0"),
    ("duration: 5\n", "start"),
    ("start: {shape: rectangle, width: -0.3}\nduration: 5\n", "start"),
])
def test_a_bad_script_names_the_field(text, field):
    with pytest.raises(ScriptError, match=rf"(?m)^{field}: "):
        parse_script(text)


@pytest.mark.parametrize(("text", "message"), [
    ("start: {shape: rectangle, widht: 0.3}\nduration: 5\n",
     "start.widht: no such parameter; did you mean 'width'?"),
    ("start: {shape: hexagn}\nduration: 5\n", "start.shape: unknown family 'hexagn'"),
    ("start: {shape: rectangle, width: 25}\nduration: 5\n",
     "start.width: 25 is outside the range the rules declare, [0.1, 0.4] (values are in metres)"),
])
def test_a_start_the_rules_do_not_declare_names_the_field(text, message):
    """Which families and parameters exist is the rule files' to say: checked on assembly."""
    with pytest.raises(ScriptError, match=re.escape(message)):
        assemble(parse_script(text), backend="kinematic")


def test_nudge_sim_reports_a_bad_script_with_exit_1(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("start: {shape: rectangle}\nduration: 5\nnoise: loud\n")
    assert main(["sim", str(bad), "--backend", "kinematic"]) == 1
    assert "noise: Input should be a valid number" in capsys.readouterr().err
    assert main(["sim", str(tmp_path / "missing.yaml")]) == 2


def test_nudge_sim_writes_a_run_that_explain_reads(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["sim", str(EXAMPLES / "width.yaml"), "--backend", "kinematic", "--out",
                 str(out), "--no-plot"])
    assert code == 0
    assert (out / "events.jsonl").is_file() and (out / "trace.csv").is_file()
    capsys.readouterr()
    assert main(["explain", str(out)]) == 0
    text = capsys.readouterr().out
    assert "impulse 1 (f1):" in text and "stretch" in text and "velocity_angle" in text
    assert "width 0.240 -> 0.261 (width, reflex)" in text


def test_a_trackball_gives_the_same_decisions_as_the_wrist_sensor():
    result = replay("figure6", backend="kinematic")
    script = load_script(EXAMPLES / "figure6.yaml").model_copy(update={"input": "trackball"})
    by_ball = run_script(script, base=EXAMPLES, backend="kinematic")
    assert shape_changes(by_ball) == shape_changes(result)
    assert by_ball.events.of_kind("start")[0]["backend"] == "kinematic"
    # the tool was not pushed: it stayed on its reference all along, and the sensor felt nothing
    rows = by_ball.trace.rows
    x, x_ref, fx = (by_ball.trace.columns.index(c) for c in ("x", "x_ref", "fx"))
    assert max(abs(row[x] - row[x_ref]) for row in rows) < 1e-9
    felt = [abs(row[fx]) for row in rows if row[fx] is not None]  # None: not read yet
    assert len(felt) >= len(rows) - 1
    assert max(felt) < 2.5  # sensor noise only (0.3 N), no 10 N push


# ---- the token survives its holder ----------------------------------------------------------
def _directive(at: float, remove: str):
    from nudge.sessions.script import Directive

    return [Directive(at=at, remove=remove)]


@pytest.mark.parametrize(("at", "holder", "change"), [
    (0.5, "triangle", ("triangle", "rectangle")),  # before f1
    (4.2, "triangle", ("triangle", "rectangle")),  # between f1 and f2
    (5.05, "triangle", ("triangle", "rectangle")),  # after f2, while the vote settles
    (20.0, "rectangle", ("rectangle", "triangle")),  # the new holder, before f3
])
def test_a_removed_token_holder_does_not_freeze_the_shape(at, holder, change):
    """Figure 6 with the holder removed at several moments: the next gesture still changes
    the shape, the runner-up taking the token when the holder's lease lapses."""
    result = replay("figure6", directives=_directive(at, holder))
    assert [e["remove"] for e in result.events.of_kind("reconfigure")] == [holder]
    after = [(e["from"], e["to"]) for e in result.events.of_kind("shape") if e["t"] > at]
    assert after[:1] == [change]
    [taken] = result.events.of_kind("token")
    assert taken["lapsed"] == holder and taken["agent"] == change[1]
    assert taken["t"] > at
    assert result.events.of_kind("end")[0]["shape"] == change[1]


def test_a_faulted_token_holder_hands_the_token_on():
    """An agent that raises is retired by the network; as the holder, its lease ends."""
    script = load_script(EXAMPLES / "figure6.yaml")
    session = assemble(script, base=EXAMPLES, backend="kinematic")

    class Broken:
        reads = session.network.agents["triangle"].compiled.reads

        def evaluate_one(self, features):
            raise RuntimeError("model corrupted")

    session.network.agents["triangle"].compiled = Broken()
    session.network.run_until(script.duration)
    result = session.finish(script.duration)
    assert [e["agent"] for e in result.events.of_kind("agent_fault")] == ["triangle"]
    assert shape_changes(result)[:1] == [("triangle", "rectangle")]


def test_a_live_holder_keeps_the_token_and_a_reloaded_one_too():
    """The lease never lapses under a holder that runs, nor across a hot reload of it."""
    from nudge.sessions.script import Directive

    plain = replay("figure6")
    assert plain.events.of_kind("token") == []
    reloaded = replay("figure6", directives=[
        Directive(at=1.0, add=str(Path(__file__).resolve().parents[2] / "rules"
                                  / "triangle.nudge"))])
    assert reloaded.events.of_kind("token") == []
    assert shape_changes(reloaded) == shape_changes(plain)
