"""W202 ("can never fire") is sound and bounded: rules reading many features are checked
without crashing, never get a false W202, and truly dead ones are still found.

The cross-check at the end compares the linter's verdict with the compiled condition itself,
evaluated on the linter's grid and on many random points, for random conditions.
"""

from __future__ import annotations

import importlib
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nudge.cli import main
from nudge.dsl import check_paths
from nudge.dsl.compiler import condition_function

lint = importlib.import_module("nudge.dsl.lint")  # the module (the package exports the function)
FIXTURES = Path(__file__).parent / "fixtures"

FAMILY = """family a "what shape agent 'a' votes for" {
    corner p = (0 cm, 0 cm)
    corner q = (10 cm, 0 cm)
    corner r = (0 cm, 10 cm)
}
"""


def many_features(n: int, condition: str) -> str:
    """A shape agent over n features f0..f{n-1}, each with 'low' and 'high' touching at 0.5
    (so that each has 9 grid points, and 9**20 overflows an int64); a second rule reads
    every set, so that a clean file has no warning at all."""
    features = "".join(f"feature f{i} in [0, 1] {{ low = left_shoulder(0.3, 0.5)  "
                       f"high = right_shoulder(0.5, 0.7) }}\n" for i in range(n))
    lows = " or ".join(f"f{i} is low or f{i} is high" for i in range(n))
    return (features + "shape agent a {\n    half_life: 5 s\n    threshold: 0.5\n"
            "    floor: 0.3\n    otherwise: ignore\n"
            f"    rule wide: when {condition} then excite 0.2\n"
            f"    rule lows: when {lows} then inhibit 0.1\n}}\n" + FAMILY)


def run_json(capsys, tmp_path: Path, text: str, *flags: str) -> tuple[int, list[dict]]:
    """The checker on `text` as `nudge check --format json` reports it, but without the
    runtime's list of what it provides: these files' made-up features f0..f29 would be E126
    (nothing provides them), which would hide the warnings these tests are about. The exit
    code is the CLI's: 1 for an error, or a warning under --strict."""
    path = tmp_path / "many.nudge"
    path.write_text(text)
    result = check_paths([path])
    entries = [{"code": d.code, "message": d.message} for d in result.diagnostics]
    failing = [e for e in entries if e["code"].startswith("E") or "--strict" in flags]
    return (1 if failing else 0), entries


def test_rules_reading_20_and_30_features_check_without_a_crash(capsys, tmp_path):
    for n in (20, 30):
        text = many_features(n, " and ".join(f"f{i} is high" for i in range(n)))
        code, entries = run_json(capsys, tmp_path, text, "--strict")
        assert code == 0, entries
        assert entries == []
        assert main(["check", str(tmp_path / "many.nudge")]) in (0, 1)  # E126 only: above
        assert "internal error" not in capsys.readouterr().err


def test_a_dead_rule_over_30_features_is_still_found(capsys, tmp_path):
    # f0 is high and f0 is low: the two sets only touch at 0.5, where both are 0
    text = many_features(30, " and ".join(f"f{i} is high" for i in range(30)) + " and f0 is low")
    code, entries = run_json(capsys, tmp_path, text)
    assert code == 0
    assert [e["code"] for e in entries] == ["W202"]
    assert "rule 'wide' can never fire" in entries[0]["message"]
    code, _ = run_json(capsys, tmp_path, text, "--strict")
    assert code == 1


def test_many_features_fixture_reports_only_the_dead_rule():
    """The fixture's 'narrow' rule fires only where all 16 features are above 0.8: a random
    draw of 200,000 of the grid's 9**16 combinations found none, and called it dead."""
    result = check_paths([FIXTURES / "W202_many_features.nudge"])
    dead = [d.message.split("'")[1] for d in result.diagnostics if d.code == "W202"]
    assert dead == ["dead"]


def test_a_rule_that_fires_in_one_small_corner_of_many_features_is_not_reported(
        capsys, tmp_path):
    # not (f_i is low) is 1 - low: above 0 only above 0.3, and 'very high' above 0.5
    parts = [f"not f{i} is low" if i % 2 else f"f{i} is very high" for i in range(24)]
    text = many_features(24, " and ".join(parts) + " and (f0 is high or f1 is low)")
    code, entries = run_json(capsys, tmp_path, text, "--strict")
    assert (code, entries) == (0, [])


REFLEX = """feature f in [0, 1] {{ low = left_shoulder(0.2, 0.6)  high = right_shoulder(0.4, 0.8) }}
{others}
parameter size in [10 cm, 40 cm]
parameter agent grow {{
    parameter: size
    step: 1 cm
    half_life: 5 s
    threshold: 0.5
    otherwise: ignore
    reflex_level: {level}
    reflex r: when f is low and f is high{more} then change size by 1 cm
    rule other: when f is low or f is high{any} then excite 0.1
}}
"""


def reflex_file(level: float, n_others: int = 0) -> str:
    others = "".join(f"feature g{i} in [0, 1] {{ on = trapezoid(0, 0.5, 1, 1) }}\n"
                     for i in range(n_others))
    more = "".join(f" and g{i} is on" for i in range(n_others))
    anything = "".join(f" or g{i} is on" for i in range(n_others))
    return REFLEX.format(level=level, others=others, more=more, any=anything)


def test_a_reflex_whose_condition_stays_below_the_reflex_level_is_reported(capsys, tmp_path):
    # low and high cross at 0.5, both 0.25 there: min(low, high) is at most 0.25 everywhere
    for n_others in (0, 20):
        code, entries = run_json(capsys, tmp_path, reflex_file(0.5, n_others))
        assert [e["code"] for e in entries] == ["W202"], entries
        assert "at most 0.25, below the reflex level 0.5" in entries[0]["message"]
        code, entries = run_json(capsys, tmp_path, reflex_file(0.2, n_others))
        assert (code, entries) == (0, [])


# ---- the linter's verdict against the compiled condition ---------------------------------

CROSS = """feature x in [0, 2] {
    mid = triangle(0, 1, 2)
    bump = gaussian(0.5, 0.1)
    box = interval(0.2, 0.4)
    low = left_shoulder(0.5, 1.5)
    high = right_shoulder(0.5, 1.5)
    flat = trapezoid(0, 0.5, 1, 2)
}
feature y in [0, 1] {
    lo = left_shoulder(0.3, 0.5)
    hi = right_shoulder(0.5, 0.7)
    top = interval(0.9, 1)
}
feature a in [-180 deg, 180 deg] circular {
    against = triangle(120 deg, 180 deg, 240 deg)
    ahead = triangle(-90 deg, 0 deg, 90 deg)
    wide = triangle(-170 deg, -170 deg, 170 deg)
}
feature spot one of {corner, side}
parameter size in [10 cm, 40 cm]
parameter agent grow {
    parameter: size
    step: 1 cm
    half_life: 5 s
    threshold: 0.5
    otherwise: ignore
"""
SETS = {"x": ["mid", "bump", "box", "low", "high", "flat"], "y": ["lo", "hi", "top"],
        "a": ["against", "ahead", "wide"], "spot": ["corner", "side"]}


@st.composite
def one_test(draw) -> str:
    feature = draw(st.sampled_from(sorted(SETS)))
    hedges = "" if feature == "spot" else "".join(
        draw(st.lists(st.sampled_from(["very ", "somewhat "]), max_size=2)))
    negated = "not " if draw(st.booleans()) else ""
    return f"{feature} is {negated}{hedges}{draw(st.sampled_from(SETS[feature]))}"


def condition_text():
    leaf = one_test()
    return st.recursive(
        leaf,
        lambda inner: st.one_of(
            st.tuples(st.sampled_from([" and ", " and ", " or "]), st.lists(inner, min_size=2,
                                                                   max_size=3))
            .map(lambda t: "(" + t[0].join(t[1]) + ")"),
            inner.map(lambda c: f"not ({c})")),
        max_leaves=6)


_CROSS_DIR = Path(tempfile.mkdtemp(prefix="nudge-w202-"))


@settings(max_examples=250, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(condition_text(), min_size=1, max_size=3),
       st.sampled_from(["min_max", "product"]), st.sampled_from([0.3, 0.6, 1.0]))
def test_w202_agrees_with_the_compiled_condition(conditions, logic, level):
    rules = "".join(f"    reflex r{i}: when {c} then change size by 1 cm\n"
                    for i, c in enumerate(conditions))
    path = _CROSS_DIR / "cross.nudge"
    path.write_text(CROSS + f"    logic: {logic}\n    reflex_level: {level}\n" + rules + "}\n")
    result = check_paths([path])
    assert result.program is not None, result.errors
    agent = result.program.agents["grow"]
    features = result.program.features
    reported = {d.span.line: d.message for d in result.diagnostics if d.code == "W202"}
    rng = np.random.default_rng(0)
    for rule in agent.rules:
        space = lint._RuleSpace(rule.condition, features)
        grids = [lint._grid(features[name]) for name in space.names]
        mesh = np.meshgrid(*grids, indexing="ij")
        batch = {n: m.ravel() for n, m in zip(space.names, mesh, strict=True)}
        for name in space.names:  # and random points anywhere in the domains
            spec = features[name]
            extra = (rng.choice(spec.values, 20_000) if spec.categorical
                     else rng.uniform(*spec.domain, 20_000))
            batch[name] = np.concatenate([batch[name], extra])
        peak = float(np.max(condition_function(rule.condition, features, logic)(batch)))
        message = reported.get(rule.decl.span.line)
        if message is not None and "is 0 for every value" in message:
            assert peak <= 1e-12, (rule.label, peak)  # sound: nothing fires anywhere
        else:
            assert peak > 0.0, (rule.label, message)  # complete: a grid point fires
            bound = lint._peak_bound(rule.condition, space, logic)
            assert bound >= peak - 1e-9, (rule.label, bound, peak)
            assert (message is not None) == (bound < level - 1e-9), (rule.label, message)
