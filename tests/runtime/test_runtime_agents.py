"""The agent shell and voting, on the shipped rule files and the real scheduler."""

from __future__ import annotations

import pytest
from runtime_helpers import PROGRAM, Rig

from nudge.runtime import keys
from nudge.runtime.network import Rates


def test_confidence_decays_with_the_rule_files_half_life():
    rig = Rig("triangle")
    rig.run(1.0)
    rig.push((-0.15, -0.10), (-10.0, -7.0))  # out at the lower left corner: rectangle gains
    rig.run(0.5)
    first = rig.net.board.store.get(keys.confidence("rectangle"))
    assert first.value > 0.2
    rig.run(6.0)
    later = rig.net.board.store.get(keys.confidence("rectangle"))
    half_life = PROGRAM.agents["rectangle"].half_life
    expected = first.value * 0.5 ** ((later.t - first.t) / half_life)
    assert later.value == pytest.approx(expected, rel=1e-9)


def test_token_passes_only_when_the_runner_up_beats_the_holder_and_the_floor_holds():
    rig = Rig("triangle")
    floor = PROGRAM.agents["triangle"].floor
    rig.run(1.0)
    # a brief pull out at a corner (a deliberate one would be enough to switch): it gains
    rig.push((-0.15, -0.10), (-10.0, -7.0), duration=0.1)
    rig.run(0.5)
    assert rig.shape() == "triangle"
    runner = rig.net.value(keys.RUNNER_UP)
    assert runner.agent == "rectangle" and PROGRAM.agents["rectangle"].threshold < (
        runner.confidence) < floor
    rig.push((0.0, 0.0), (-8.0, -12.0))  # in across the hypotenuse: strongly against it
    rig.run(0.5)
    assert rig.confidence("triangle") == pytest.approx(floor)  # yet the floor holds
    assert rig.shape() == "triangle"
    for point in ((0.05, -0.033), (-0.05, 0.033)):
        rig.push(point, (7.0, 10.5))  # pull the hypotenuse out: the rectangle's new corner
        rig.run(0.5)
    assert rig.shape() == "rectangle"
    [event] = rig.events.of_kind("shape")
    assert (event["from"], event["to"], event["agent"]) == ("triangle", "rectangle", "rectangle")
    assert event["confidence"] > event["holder_confidence"] >= floor


def test_a_reflex_acts_on_the_tick_that_sees_the_impulse():
    rig = Rig("rectangle", width=0.24, height=0.18)
    rig.run(1.0)
    rig.push((0.0, 0.09), (-15.0, 0.0))  # along the motion on the top side
    rig.run(0.2)
    [evaluation] = [e for e in rig.events.of_kind("evaluation") if e["agent"] == "width"]
    request = rig.net.board.store.get(keys.request("width"))
    assert request.t == pytest.approx(evaluation["t"], abs=1e-6)
    assert request.value.changes[-1].reflex
    [change] = rig.events.of_kind("param")
    assert change["reflex"] and change["agent"] == "width"
    assert change["to"] - change["from"] == pytest.approx(0.03, abs=1e-6)  # 15 N: 1.5 steps
    assert change["t"] - evaluation["t"] <= Rates().carttraj + 1e-9  # carttraj's next tick
    assert rig.traj.params.width == pytest.approx(0.27)


def test_the_signed_agent_moves_both_ways():
    rig = Rig("cross", width=0.30, height=0.24, thickness=0.06)
    rig.run(1.0)
    rig.push((0.09, 0.03), (0.0, 12.0))  # out across the motion on an arm edge
    rig.run(0.2)
    assert rig.confidence("thick") > 0
    rig.push((0.03, 0.08), (12.0, 0.0))  # and again, on another arm: one step up
    rig.run(0.2)
    rig.push((0.09, 0.03), (0.0, -12.0))  # in across the motion
    rig.run(0.2)
    assert rig.confidence("thick") < 0
    rig.push((-0.09, 0.03), (0.0, -12.0))  # and again: one step down
    rig.run(0.2)
    steps = [(e["from"], e["to"]) for e in rig.events.of_kind("param") if e["agent"] == "thick"]
    assert steps == [(0.06, 0.07), (0.07, 0.06)]


def test_confusion_rises_when_two_shape_agents_compete():
    rig = Rig("rectangle")
    rig.run(2.0)
    assert rig.net.value("confusion") == 0.0
    rig.push((-0.15, -0.10), (10.0, 7.0))  # in at a corner: the cross becomes a contender
    rig.run(1.0)
    assert rig.net.value(keys.RUNNER_UP_CONFIDENCE) > 0.25
    assert rig.net.value("confusion") > 0.5


def test_an_agent_that_raises_is_contained():
    class Broken:
        reads = ()

        def evaluate_one(self, features):
            raise RuntimeError("sensor model corrupted")

    rig = Rig("rectangle")
    rig.net.agents["cross"].compiled = Broken()
    rig.run(0.5)
    rig.push((0.15, 0.10), (10.0, 7.0))
    rig.run(2.0)
    [fault] = rig.events.of_kind("agent_fault")
    assert fault["agent"] == "cross" and "sensor model corrupted" in fault["error"]
    assert "cross" not in rig.net.agents
    entry = rig.net.board.store.get(keys.confidence("rectangle"))
    assert entry.t > fault["t"] + 1.0  # the others run on


def test_agents_can_be_removed_added_and_replaced_while_running(tmp_path):
    rig = Rig("rectangle")
    rig.run(0.5)
    rig.net.remove_agent("confusion")
    rig.run(0.5)
    assert "confusion" not in rig.net.agents
    with pytest.raises(KeyError, match="running:"):
        rig.net.remove_agent("confusion")
    rule = tmp_path / "box.nudge"
    shipped = PROGRAM.agents["rectangle"].decl.span.path
    source = (shipped.read_text()
              .replace('use "features.nudge"', f'use "{shipped.parent}/features.nudge"')
              .replace("shape agent rectangle", "shape agent box")
              .replace("floor: 0.45", "floor: 0.45\n    votes_for: rectangle"))
    rule.write_text(source)
    [box] = rig.net.load_agents(rule)
    rig.run(0.5)
    assert box.name == "box" and rig.net.value(keys.confidence("box")) is not None
    rig.net.replace_agent(rig.net.agents["rectangle"].compiled)
    assert rig.net.value(keys.TOKEN) == "rectangle"


def test_requests_are_clamped_to_the_rule_files_parameter_range():
    rig = Rig("rectangle", width=0.38, height=0.18)
    high = PROGRAM.parameters["width"].bounds[1]
    rig.run(1.0)
    for _ in range(3):
        rig.push((0.0, 0.09), (-20.0, 0.0))  # stretch reflexes, 4 cm each
        rig.run(0.2)
    assert rig.traj.params.width == pytest.approx(high)
    ignored = rig.events.of_kind("request_ignored")
    assert ignored and ignored[-1]["reason"] == "already at its bound"


def test_a_running_network_generates_every_agents_code_before_its_first_impulse():
    """The compiler makes an agent's code at first use; a network must not pay for that (or
    meet a fault in it) inside its loop, so it generates the code as it adds the agent."""
    rig = Rig()
    for name, shell in rig.net.agents.items():
        assert shell.compiled.code._one is not None, name
