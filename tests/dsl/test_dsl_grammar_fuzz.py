"""Rule files derived at random from the grammar never crash `nudge check`.

`grammar_gen.GrammarFiles` walks the grammar lark compiles from `nudge_dsl/nudge.lark` and
writes files that mostly parse, name things that are declared and things that are not, and
nest conditions and expressions. For each, `nudge check` (text and JSON) must exit 0, 1 or 2,
print no traceback, and the JSON must be JSON; a clean file must also compile and evaluate.
Below: the regressions these files found, each as its own small test.
"""

from __future__ import annotations

import contextlib
import io
import json
import random
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from grammar_gen import GrammarFiles

from nudge.cli import main
from nudge.dsl import check_paths, compile_program

COUNT = 2000
SEED = 10


def run_check(args: list[str]) -> tuple[int, str, str]:
    """`nudge check` in-process (a subprocess per file would take minutes)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["check", *args])
    return code, out.getvalue(), err.getvalue()


def evaluate_clean(path: Path) -> None:
    """A file that checks clean compiles, and its agents evaluate a batch of any values."""
    result = check_paths([path], warnings=False)
    if result.program is None:
        return
    network = compile_program(result.program)
    rng = np.random.default_rng(0)
    batch: dict[str, object] = {}
    for name, feature in result.program.features.items():
        if feature.categorical:
            batch[name] = rng.choice(list(feature.values) + [""], 64)
        else:
            lo, hi = np.clip(feature.domain, -1e300, 1e300)  # `1e999` is a valid number
            values = rng.uniform(lo / 2 - 1.0, hi / 2 + 1.0, 64) * 2
            values[::7] = np.nan  # a disconnected sensor now and then
            batch[name] = values
    if batch:
        for evaluation in network.evaluate(batch).values():
            assert np.all(np.isfinite(evaluation.activations))


@pytest.fixture(scope="module")
def workdir():
    folder = Path(tempfile.mkdtemp(prefix="nudge-grammar-fuzz-"))
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def test_grammar_generated_files_never_crash_the_checker(workdir):
    files = GrammarFiles()
    target = workdir / "generated.nudge"
    parsed = clean = 0
    for i in range(COUNT):
        text = files.file(random.Random(SEED * 1_000_003 + i))
        target.write_text(text)
        code, out, err = run_check([str(target)])
        assert code in (0, 1, 2), (code, err, text)
        assert "Traceback" not in out + err, text
        code_json, out_json, err_json = run_check(["--format", "json", str(target)])
        assert code_json == code, (code, code_json, text)
        entries = json.loads(out_json)  # raises, and fails, when it is not JSON
        assert isinstance(entries, list), out_json
        codes = {e["code"] for e in entries}
        parsed += "E001" not in codes
        # E126 (a feature nothing in the runtime provides) is what made-up names get; a file
        # clean but for it still compiles and evaluates, which is what is checked here
        errors = {c for c in codes if c.startswith("E") and c != "E126"}
        clean += not errors
        if not errors:
            evaluate_clean(target)
    # the generator is only useful if it gets past the parser, and sometimes past the checker
    assert parsed > COUNT * 0.6, parsed
    assert clean > COUNT * 0.05, clean


# ---- regressions found by the grammar fuzzer -------------------------------------------


def test_a_parameter_setting_after_a_number_is_a_setting(tmp_path):
    """LALR merges the states after a number, so after `threshold: 0.5` the word `parameter`
    was read as the keyword that starts a declaration: a syntax error, in a valid agent."""
    path = tmp_path / "order.nudge"
    path.write_text("feature f in [0, 1] { lo = left_shoulder(0.2, 0.6) "
                    "hi = right_shoulder(0.4, 0.8) }\n"
                    "parameter size in [10 cm, 40 cm]\n"
                    "parameter agent grow {\n    threshold: 0.5\n    parameter: size\n"
                    "    half_life: 5 s\n    otherwise: inhibit 0.1\n    logic: product\n"
                    "    step: 1 cm\n    rule r: when f is lo or f is hi then excite 0.1\n}\n")
    result = check_paths([path])
    assert result.diagnostics == []
    agent = result.program.agents["grow"]
    assert (agent.parameter, agent.logic) == ("size", "product")


def test_an_agent_without_rules_compiles_and_does_what_otherwise_says(tmp_path):
    """The generated one-impulse code held `(,)` for the empty tuple of activations."""
    path = tmp_path / "empty.nudge"
    path.write_text("feature f in [0, 1] { lo = left_shoulder(0.2, 0.6) }\n"
                    "sensor agent quiet {\n    otherwise: level 0.5\n}\n"
                    "sensor agent busy {\n    otherwise: level 0.5\n"
                    "    rule r: when f is lo then level 1\n}\n")
    network = compile_program(check_paths([path], warnings=False).program)
    one = network.evaluate_one({"f": 0.1})["quiet"]
    assert (one.activations, one.level) == ((), 0.5)
    batch = network.evaluate({"f": np.array([0.1, 0.9])})["quiet"]
    assert batch.activations.shape == (2, 0) and list(batch.level) == [0.5, 0.5]
