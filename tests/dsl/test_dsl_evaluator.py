"""The compiled evaluators against values worked by hand, and batch against one-at-a-time."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from nudge.dsl import compile_program, load_program
from nudge.rules import rules_dir

HAND = """
feature x in [0, 2] {
    mid   = triangle(0, 1, 2)
    bump  = gaussian(0.5, 0.1)
    box   = interval(0.2, 0.4)
    low   = left_shoulder(0.5, 1.5)
    high  = right_shoulder(0.5, 1.5)
    flat  = trapezoid(0, 0.5, 1, 2)
}
feature a "angle" in [-180 deg, 180 deg] circular {
    against = triangle(120 deg, 180 deg, 240 deg)
    ahead   = triangle(-90 deg, 0 deg, 90 deg)
}
feature spot one of {corner, side}
feature push in [0 N, 50 N] {
    firm = right_shoulder(5 N, 15 N)
}
parameter size in [1 cm, 50 cm]
family s "what shape agent 's' votes for" {
    uses: size
    corner a = (0 cm, 0 cm)
    corner b = (size, 0 cm)
    corner c = (0 cm, size)
}
"""


def network(tmp_path: Path, agents: str, logic: str = ""):
    path = tmp_path / "hand.nudge"
    path.write_text(logic + HAND + agents)
    return compile_program(load_program([path]))


def shape_agent(rules: str, otherwise: str = "ignore") -> str:
    return (f"shape agent s {{\n half_life: 5 s\n threshold: 0.5\n floor: 0.3\n"
            f" otherwise: {otherwise}\n{rules}\n}}\n")


@pytest.mark.parametrize(("set_name", "x", "expected"), [
    ("mid", 0.5, 0.5), ("mid", 1.5, 0.5), ("mid", 1.0, 1.0), ("mid", 2.5, 0.0),
    ("bump", 0.6, math.exp(-0.5)), ("box", 0.4, 1.0), ("box", 0.41, 0.0),
    ("low", 0.2, 1.0), ("low", 1.0, 0.5), ("high", 1.0, 0.5), ("high", 1.9, 1.0),
    ("flat", 0.25, 0.5), ("flat", 0.75, 1.0), ("flat", 1.5, 0.5),
])
def test_membership_by_hand(tmp_path, set_name, x, expected):
    net = network(tmp_path, shape_agent(f" rule r: when x is {set_name} then excite 1"))
    one = net.agents["s"].evaluate_one({"x": x})
    assert one.activations[0] == pytest.approx(expected)
    batch = net.agents["s"].evaluate({"x": np.array([x])})
    assert batch.activations[0, 0] == pytest.approx(expected)


def test_circular_set_wraps_across_the_seam(tmp_path):
    net = network(tmp_path, shape_agent(" rule r: when a is against then excite 1"))
    # -170 deg is 190 deg: (240 - 190) / 60 of the way down the falling edge.
    value = net.agents["s"].evaluate_one({"a": math.radians(-170)}).activations[0]
    assert value == pytest.approx(50 / 60)
    assert net.agents["s"].evaluate_one({"a": math.radians(170)}).activations[0] == (
        pytest.approx(50 / 60))


def test_hedges_and_negation(tmp_path):
    rules = (" rule v: when x is very mid then excite 1\n"
             " rule s: when x is somewhat mid then excite 1\n"
             " rule n: when x is not very mid then excite 1\n"
             " rule m: when not (x is mid) then excite 1")
    net = network(tmp_path, shape_agent(rules))
    acts = net.agents["s"].evaluate_one({"x": 0.5}).activations
    assert acts == pytest.approx((0.25, math.sqrt(0.5), 0.75, 0.5))


@pytest.mark.parametrize(("logic", "both", "either"), [
    ("", 0.5, 0.8), ("logic: product\n", 0.4, 0.9)])
def test_t_norm_and_s_norm(tmp_path, logic, both, either):
    rules = (" rule both: when x is mid and push is firm then excite 1\n"
             " rule either: when x is mid or push is firm then excite 1")
    net = network(tmp_path, shape_agent(rules), logic)
    acts = net.agents["s"].evaluate_one({"x": 0.5, "push": 13.0}).activations  # firm: 0.8
    assert acts == pytest.approx((both, either))


def test_confidence_change_sums_weighted_rules(tmp_path):
    rules = (" rule up: when x is mid then excite 0.4 weight 0.5\n"
             " rule down: when spot is corner then inhibit 0.2\n"
             " rule calm: when spot is side then dampen 0.3")
    net = network(tmp_path, shape_agent(rules))
    one = net.agents["s"].evaluate_one({"x": 0.5, "spot": "corner"})
    assert one.delta == pytest.approx(0.4 * 0.5 * 0.5 - 0.2)
    assert one.dampen == 0.0
    assert one.fired() == [("down", 1.0), ("up", 0.5)]
    side = net.agents["s"].evaluate_one({"x": 5.0, "spot": "side"})
    assert (side.delta, side.dampen) == (0.0, pytest.approx(0.3))


def test_a_batchs_delta_and_dampen_are_separate_arrays_even_when_written_alike(tmp_path):
    """The generator computes an expression written twice once; the sums it hands out must
    still be arrays of their own, or writing into one would change the other."""
    rules = (" rule a: when x is mid then excite 0.5\n"
             " rule b: when x is mid then dampen 0.5")
    batch = network(tmp_path, shape_agent(rules)).agents["s"].evaluate(
        {"x": np.array([0.5, 1.0])})
    assert batch.delta is not batch.dampen
    batch.delta[0] = 99.0
    assert batch.dampen.tolist() == [0.25, 0.5]


def test_otherwise_applies_only_when_no_rule_fires(tmp_path):
    net = network(tmp_path, shape_agent(" rule up: when x is mid then excite 0.4",
                                        otherwise="inhibit 0.05"))
    assert net.agents["s"].evaluate_one({"x": 5.0}).delta == pytest.approx(-0.05)
    assert net.agents["s"].evaluate_one({"x": 1.0}).delta == pytest.approx(0.4)


def test_a_missing_feature_silences_only_the_rules_that_read_it(tmp_path):
    rules = (" rule needs_x: when not x is mid then excite 0.4\n"
             " rule needs_spot: when spot is corner then excite 0.1")
    net = network(tmp_path, shape_agent(rules))
    for missing in ({"spot": "corner"}, {"x": None, "spot": "corner"},
                    {"x": float("nan"), "spot": "corner"}):
        one = net.agents["s"].evaluate_one(missing)
        assert one.activations == (0.0, 1.0)
    batch = net.agents["s"].evaluate({"x": np.array([np.nan, 0.5]),
                                      "spot": np.array(["", "corner"])})
    np.testing.assert_allclose(batch.activations, [[0.0, 0.0], [0.5, 1.0]])


def test_sensor_level_is_the_weighted_mean_of_fired_levels(tmp_path):
    agent = ("sensor agent z {\n otherwise: level 0.2\n"
             " rule a: when x is mid then level 1\n"
             " rule b: when spot is corner then level 0\n}\n")
    net = network(tmp_path, agent)
    assert net.agents["z"].evaluate_one({"x": 0.5, "spot": "corner"}).level == (
        pytest.approx(0.5 / 1.5))
    assert net.agents["z"].evaluate_one({"x": 9.0, "spot": "side"}).level == pytest.approx(0.2)


def test_reflex_scales_with_the_feature_and_is_bounded(tmp_path):
    agent = ("parameter agent p {\n parameter: size\n step: 1 cm\n half_life: 5 s\n"
             " threshold: 0.5\n otherwise: ignore\n"
             " reflex grow: when x is mid then change size by 2 cm per 10 N of push,"
             " at most 3 cm\n}\n")
    p = network(tmp_path, agent).agents["p"]
    assert p.reflex_parameters == ("size",)
    assert p.evaluate_one({"x": 1.0, "push": 12.0}).changes == (pytest.approx(0.024),)
    assert p.evaluate_one({"x": 1.0, "push": 20.0}).changes == (pytest.approx(0.03),)
    assert p.evaluate_one({"x": 0.4, "push": 12.0}).changes == (0.0,)  # 0.4 < reflex level
    assert p.evaluate_one({"x": 1.0}).changes == (0.0,)  # no push: cannot scale, cannot fire


def random_impulses(program, n: int, seed: int) -> dict[str, np.ndarray]:
    """Random values over (and a little beyond) every domain, some of them missing."""
    rng = np.random.default_rng(seed)
    batch: dict[str, np.ndarray] = {}
    for name, feature in program.features.items():
        if feature.categorical:
            values = np.array([*feature.values, ""])
            batch[name] = values[rng.integers(0, len(values), n)]
        else:
            lo, hi = feature.domain
            span = hi - lo
            column = rng.uniform(lo - 0.1 * span, hi + 0.1 * span, n)
            column[rng.random(n) < 0.05] = np.nan
            batch[name] = column
    return batch


def test_batch_equals_one_impulse_calls_on_the_shipped_rules():
    program = load_program([rules_dir()])
    net = compile_program(program)
    batch = random_impulses(program, 400, seed=1)
    results = net.evaluate(batch)
    for i in range(400):
        features = {k: (None if isinstance(v[i], str) and v[i] == "" else
                        (str(v[i]) if isinstance(v[i], str) else float(v[i])))
                    for k, v in batch.items()}
        singles = net.evaluate_one(features)
        for name, one in singles.items():
            many = results[name]
            np.testing.assert_allclose(one.activations, many.activations[i], atol=1e-12)
            assert one.delta == pytest.approx(many.delta[i], abs=1e-12)
            assert one.dampen == pytest.approx(many.dampen[i], abs=1e-12)
            np.testing.assert_allclose(one.changes, many.changes[i], atol=1e-12)
            if one.level is not None:
                assert one.level == pytest.approx(many.level[i], abs=1e-12)


def test_activations_stay_in_the_unit_interval():
    program = load_program([rules_dir()])
    for result in compile_program(program).evaluate(random_impulses(program, 5000, 2)).values():
        assert np.all((result.activations >= 0.0) & (result.activations <= 1.0))
        assert np.all(np.isfinite(result.delta))


def test_a_files_logic_holds_for_agents_declared_before_it(tmp_path):
    rules = " rule both: when x is mid and push is firm then excite 1"
    path = tmp_path / "late_logic.nudge"
    path.write_text(HAND + shape_agent(rules) + "logic: product\n")
    net = compile_program(load_program([path]))
    assert net.agents["s"].evaluate_one({"x": 0.5, "push": 13.0}).activations == (
        pytest.approx(0.4),)


def test_the_network_in_one_batch_function_equals_each_agent_on_its_own():
    """CompiledNetwork.evaluate shares memberships across agents and goes in chunks; every
    agent's activations, change, dampening, level and reflexes must be the same floats as
    its own function gives, whatever the chunk (uneven ones included)."""
    import numpy as np

    from nudge.dsl import compile_program, load_program
    from nudge.rules import rules_dir

    program = load_program([rules_dir()])
    network = compile_program(program)
    rng = np.random.default_rng(4)
    n = 5_003
    batch = {}
    for name, feature in program.features.items():
        if feature.categorical:
            batch[name] = np.array(list(feature.values) + [""])[
                rng.integers(0, len(feature.values) + 1, n)]
        else:
            values = rng.uniform(*feature.domain, n)
            values[::17] = np.nan  # disconnected now and then
            batch[name] = values
    for chunk in (None, 1_000, 4_999, 10_000):
        together = network.evaluate(batch, chunk=chunk)
        assert set(together) == set(network.agents)
        for name, agent in network.agents.items():
            alone, mine = agent.evaluate(batch), together[name]
            for field in ("activations", "delta", "dampen", "level", "changes"):
                a, b = getattr(alone, field), getattr(mine, field)
                assert (a is None) == (b is None), (name, field)
                if a is not None:
                    assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), (
                        name, field, chunk)
