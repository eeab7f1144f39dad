"""The network's one-impulse evaluation as arrays (`CompiledNetwork.evaluate_impulse`) against
every agent's own generated function (`evaluate_one`): the same floats, exactly."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from test_dsl_evaluator import HAND, random_impulses

from nudge.dsl import compile_program, load_program
from nudge.rules import rules_dir

# Every language feature the evaluation has: hedges (alone and chained), `is not`, `not`,
# nested and/or under both logics (file-level and an agent's own), weights, every
# `otherwise`, categorical and circular features, gaussian and crisp sets, a sensor's
# levels, reflexes plain, scaled and bounded (one `by 0`: times an infinite push, NaN,
# which `at most` makes +3 cm), an agent without rules, and repeated tests.
EVERY = HAND + """
logic: product
shape agent s_product {
    votes_for: s
    half_life: 5 s
    threshold: 0.5
    floor: 0.3
    otherwise: inhibit 0.05
    rule a: when x is mid and push is firm and a is ahead then excite 0.4 weight 0.5
    rule o: when x is bump or spot is corner or a is against then excite 0.2
    rule n: when not (x is very mid and (push is firm or a is not ahead)) then inhibit 0.3
    rule h: when x is somewhat very high or x is not somewhat low then dampen 0.25
    rule d: when (x is box or x is flat) and (spot is side or push is not firm) then excite 0.1
}
shape agent s_minmax {
    votes_for: s
    half_life: 5 s
    threshold: 0.5
    floor: 0.3
    logic: min_max
    otherwise: excite 0.01
    rule a: when x is mid and push is firm and a is ahead then excite 0.4 weight 0.5
    rule o: when x is bump or spot is corner or a is against then excite 0.2
    rule n: when not (x is very mid and (push is firm or a is not ahead)) then inhibit 0.3
    rule h: when x is somewhat very high or x is not somewhat low then dampen 0.25
    rule d: when (x is box or x is flat) and (spot is side or push is not firm) then excite 0.1
    rule m: when not not x is mid then excite 0.7 weight 0.25
}
signed parameter agent p {
    parameter: size
    step: 1 cm
    half_life: 5 s
    threshold: 0.5
    otherwise: dampen 0.2
    rule up: when a is ahead and push is firm then excite 0.3
    rule down: when a is against then inhibit 0.3
    reflex grow: when x is mid then change size by 2 cm per 10 N of push, at most 3 cm
    reflex plain: when spot is corner then change size by -1 cm
    reflex bounded: when x is high or push is firm then change size by 1 cm per 1 N of push,
        at most 5 cm
    reflex zero: when push is firm then change size by 0 cm per 10 N of push, at most 3 cm
}
sensor agent z {
    publishes: x
    otherwise: level 0.2
    rule a: when x is mid then level 1
    rule b: when spot is corner then level 0 weight 0.8
    rule c: when push is firm and not a is ahead then level 0.6 weight 0.5
}
sensor agent quiet {
    publishes: x
    otherwise: level 0.3
}
"""


def impulses(program, n: int, seed: int) -> list[dict]:
    """Random impulses as the runtime gives them: floats, strings, None when missing."""
    batch = random_impulses(program, n, seed)
    return [{k: (None if isinstance(v[i], str) and v[i] == "" else
                 (str(v[i]) if isinstance(v[i], str) else float(v[i])))
             for k, v in batch.items()} for i in range(n)]


def assert_same(network, features) -> None:
    together = network.evaluate_impulse(features)
    assert set(together.names) == set(network.agents)
    for name, agent in network.agents.items():
        alone, mine = agent.evaluate_one(features), together[name]
        assert mine == alone, (name, features)
        assert repr(mine) == repr(alone)  # the same floats to the bit: -0.0 is not 0.0
        assert all(type(a) is float for a in mine.activations)


def test_every_language_feature_equals_agent_by_agent(tmp_path: Path):
    path = tmp_path / "every.nudge"
    path.write_text(EVERY)
    program = load_program([path])
    network = compile_program(program)
    assert {"s_product", "s_minmax", "p", "z", "quiet"} <= set(network.agents)
    fired = set()
    for features in impulses(program, 3000, seed=5):
        assert_same(network, features)
        result = network.evaluate_impulse(features)
        fired |= {name for name in result.names if any(a > 0 for a in result[name].activations)}
        fired |= {f"{name} otherwise" for name in ("s_product", "s_minmax", "p")
                  if not any(result[name].activations)}
        fired |= {f"p {k}" for k, c in enumerate(result["p"].changes) if c != 0.0}
    # the random impulses reached every rule kind and every fallback
    assert {"s_product", "s_minmax", "p", "z", "s_product otherwise", "s_minmax otherwise",
            "p otherwise", "p 0", "p 1", "p 2"} <= fired


def test_edge_values_equal_agent_by_agent(tmp_path: Path):
    """Infinities, signed zeros, NaN, None and an unknown category, in every combination."""
    path = tmp_path / "every.nudge"
    path.write_text(EVERY)
    network = compile_program(load_program([path]))
    values = [math.inf, -math.inf, 0.0, -0.0, 1.0, math.nan, None]
    for x, push, a in itertools.product(values, values, values):
        for spot in ("corner", "side", None, "elsewhere"):
            assert_same(network, {"x": x, "push": push, "a": a, "spot": spot})


def test_hand_worked_values_through_the_network(tmp_path: Path):
    path = tmp_path / "every.nudge"
    path.write_text(EVERY)
    network = compile_program(load_program([path]))
    result = network.evaluate_impulse({"x": 1.0, "push": 12.0, "a": 0.0, "spot": "side"})
    assert result["p"].changes == (pytest.approx(0.024), 0.0, pytest.approx(0.05), 0.0)
    assert result["quiet"].level == 0.3 and result["quiet"].activations == ()
    assert result["z"].level == 1.0  # only `a` fires: `c` needs a not ahead
    nothing = network.evaluate_impulse({})  # every feature missing: only `otherwise` acts
    assert nothing["s_product"].delta == -0.05 and nothing["s_minmax"].delta == 0.01
    assert nothing["p"].dampen == 0.2 and nothing["z"].level == 0.2


def test_the_shipped_network_equals_agent_by_agent():
    program = load_program([rules_dir()])
    network = compile_program(program)
    for features in impulses(program, 500, seed=6):
        assert_same(network, features)


def test_arrays_line_up_with_the_agents():
    program = load_program([rules_dir()])
    network = compile_program(program)
    features = impulses(program, 1, seed=7)[0]
    result = network.evaluate_impulse(features)
    assert result.names == tuple(network.agents) and len(result) == len(network.agents)
    assert result.activations.shape == (sum(len(a.rules) for a in program.agents.values()),)
    for i, name in enumerate(result.names):
        r0, r1 = result.rule_offsets[i], result.rule_offsets[i + 1]
        assert tuple(result.activations[r0:r1]) == network.agents[name].evaluate_one(
            features).activations
        assert math.isnan(result.level[i]) != (program.agents[name].kind == "sensor")


def copies(tmp_path: Path, count: int, change: str = "") -> Path:
    """The HAND file with `count` copies of one agent under new names (the last one changed
    by `change`, a replacement 'old=>new')."""
    agent = ("shape agent s{n} {{\n votes_for: s\n half_life: 5 s\n threshold: 0.5\n floor: 0.3\n"
             " otherwise: inhibit 0.05\n"
             " rule up: when x is mid and a is not ahead then excite 0.4\n"
             " rule down: when spot is corner or push is very firm then inhibit 0.2\n}}\n")
    text = HAND + "".join(agent.format(n=n) for n in range(count))
    if change:
        old, new = change.split("=>")
        head, _, tail = text.rpartition(old)
        text = head + new + tail
    path = tmp_path / "copies.nudge"
    path.write_text(text)
    return path


def test_copies_share_their_code_and_give_the_same_numbers(tmp_path: Path):
    program = load_program([copies(tmp_path, 50)])
    network = compile_program(program)
    codes = {id(agent.code) for agent in network.agents.values()}
    assert len(codes) == 1
    for features in impulses(program, 200, seed=8):
        assert_same(network, features)


@pytest.mark.parametrize("change", ["excite 0.4=>excite 0.41", "very firm=>firm",
                                    "inhibit 0.05=>excite 0.05", "is not ahead=>is ahead",
                                    "inhibit 0.05\n=>inhibit 0.05\n logic: product\n"])
def test_an_agent_that_differs_gets_its_own_code(tmp_path: Path, change: str):
    program = load_program([copies(tmp_path, 3, change)])
    network = compile_program(program)
    assert network.agents["s0"].code is network.agents["s1"].code
    assert network.agents["s2"].code is not network.agents["s0"].code
    rng = np.random.default_rng(9)
    differs = False
    for features in impulses(program, 300, seed=int(rng.integers(1000))):
        assert_same(network, features)
        result = network.evaluate_impulse(features)
        differs |= result["s2"] != result["s0"]
    assert differs


def test_copies_in_a_batch_are_evaluated_once_and_equal_each_alone(tmp_path: Path):
    program = load_program([copies(tmp_path, 4, "excite 0.4=>excite 0.3")])
    network = compile_program(program)
    batch = random_impulses(program, 700, seed=10)
    together = network.evaluate(batch, chunk=256)
    assert together["s0"].activations is together["s1"].activations  # one evaluation
    assert together["s3"].delta is not together["s0"].delta
    for name, agent in network.agents.items():
        alone = agent.evaluate(batch)
        for field in ("activations", "delta", "dampen", "changes"):
            mine = getattr(together[name], field)
            assert np.array_equal(getattr(alone, field), mine), (name, field)
            assert not mine.flags.writeable  # shared between copies: read-only
