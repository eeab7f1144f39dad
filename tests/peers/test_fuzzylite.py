"""`nudge export --format fll` against pyfuzzylite: every exported engine, loaded by the peer,
gives nudge's confidence change (and dampen, and a sensor's level) to 1e-12.

The inputs are random over each feature's domain, and half of them sit on or next to a set's
breakpoints (where a rule starts or stops firing, so where `otherwise` can flip) and across
the wrap of circular features (a period beyond the domain too: nudge wraps any angle). The
rules are the shipped ones, plus tests/peers/fixtures/fll_shapes.nudge for the shapes, logics
and `otherwise`s they do not use.
"""

from __future__ import annotations

import json
import math
import random
import shutil
import subprocess
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.dsl import load_program
from nudge.dsl.compiler import compile_program
from nudge.dsl.fll import categories
from nudge.rules import rules_dir

HERE = Path(__file__).parent
SAMPLES = 1000  # per agent
TOLERANCE = 1e-12
OFFSETS = (0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """The shipped rules beside the fixture that uses every other construct."""
    path = tmp_path_factory.mktemp("fll_rules")
    for source in rules_dir().glob("*.nudge"):
        shutil.copy(source, path)
    shutil.copy(HERE / "fixtures" / "fll_shapes.nudge", path)
    return path


def _points(feature) -> list[float]:
    """Where the feature's sets change slope, and the domain's ends; shifted by a period
    either way for a circular feature."""
    points = [p for s in feature.sets.values() for p in s.membership.breakpoints]
    points += list(feature.domain)
    if feature.circular:
        points += [p + k * feature.period for p in points for k in (-1, 1)]
    return points


def _inputs(agent, features, rng: random.Random) -> tuple[list[dict], list[dict]]:
    """(nudge's feature values, the FLL engine's input values) for SAMPLES impulses."""
    ours, theirs = [], []
    for _ in range(SAMPLES):
        mine, fll = {}, {}
        for name in agent.reads:
            feature = features[name]
            if feature.categorical:
                values = categories(feature, agent)
                k = rng.randrange(len(values))
                mine[name], fll[name] = values[k], float(k)
                continue
            low, high = feature.domain
            if rng.random() < 0.5:
                x = rng.choice(_points(feature))
                x += rng.choice(OFFSETS) * max(1.0, abs(x))
            elif feature.circular and rng.random() < 0.3:
                x = rng.uniform(low - feature.period, high + feature.period)
            else:
                x = rng.uniform(low, high)
            mine[name] = fll[name] = x
        ours.append(mine)
        theirs.append(fll)
    return ours, theirs


def _outputs(agent) -> list[str]:
    if agent.kind == "sensor":
        return ["level"]
    dampens = agent.otherwise.verb == "dampen" or any(r.verb == "dampen" for r in agent.rules)
    return ["delta", "dampen"] if dampens else ["delta"]


def test_every_exported_engine_matches_nudge_in_pyfuzzylite(folder: Path, tmp_path: Path,
                                                            fuzzylite_python: Path,
                                                            capsys) -> None:
    out = tmp_path / "fll"
    assert main(["export", "--format", "fll", str(folder), "--out", str(out)]) == 0
    capsys.readouterr()
    program = load_program([folder], roots=[rules_dir()])
    network = compile_program(program)
    assert sorted(p.stem for p in out.glob("*.fll")) == sorted(program.agents)
    rng = random.Random(12)
    job, expected = {}, {}
    for name, agent in program.agents.items():
        ours, theirs = _inputs(agent, program.features, rng)
        outputs = _outputs(agent)
        job[name] = {"fll": (out / f"{name}.fll").read_text(encoding="utf-8"),
                     "outputs": outputs, "inputs": theirs}
        evaluations = [network.agents[name].evaluate_one(f) for f in ours]
        expected[name] = {o: [getattr(e, o) for e in evaluations] for o in outputs}
        expected[name]["_inputs"] = ours
    done = subprocess.run([str(fuzzylite_python), str(HERE / "fll_engines.py")],
                          input=json.dumps(job), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    answer = json.loads(done.stdout)
    checked = 0
    for name, outputs in answer.items():
        for output, values in outputs.items():
            want = expected[name][output]
            for k, (got, wanted) in enumerate(zip(values, want, strict=True)):
                assert got is not None and math.isfinite(got), (name, output, k)
                assert abs(got - wanted) <= TOLERANCE, (
                    f"{name}.{output} at {expected[name]['_inputs'][k]}: pyfuzzylite {got!r}, "
                    f"nudge {wanted!r}")
                checked += 1
    # the comparison means something: both sides of `otherwise` were reached
    for name, agent in program.agents.items():
        if agent.otherwise.verb in ("excite", "inhibit"):
            default = (1 if agent.otherwise.verb == "excite" else -1) * agent.otherwise.amount
            deltas = expected[name]["delta"]
            assert any(d == default for d in deltas) and any(d != default for d in deltas), name
    assert checked >= SAMPLES * len(program.agents)


def test_export_to_stdout_and_bad_input(folder: Path, capsys) -> None:
    assert main(["export", str(folder), "--agent", "thick"]) == 0
    text = capsys.readouterr().out
    assert text.count("Engine: ") == 1 and "Engine: thick" in text
    assert "Outside FLL" in text and "half_life 10 s" in text
    assert main(["export", str(folder), "--agent", "thik"]) == 2
    assert "did you mean 'thick'" in capsys.readouterr().err
    assert main(["export", str(folder / "nowhere")]) == 2
    assert "no such file" in capsys.readouterr().err
