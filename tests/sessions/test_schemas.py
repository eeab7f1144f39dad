"""docs/schemas/: current with the code, the shipped examples valid scripts, a real run's
events valid events, and a malformed event or script refused by them."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from nudge.sessions.schemas import SCHEMAS, dumps, events_schema, script_schema
from nudge.sessions.script import load_script
from nudge.sessions.session import run_script

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SCHEMA_DIR = ROOT / "docs" / "schemas"


def _validator(schema: dict) -> jsonschema.Draft202012Validator:
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_the_schema_files_are_current(name: str) -> None:
    assert (SCHEMA_DIR / name).read_text(encoding="utf-8") == dumps(SCHEMAS[name]()), (
        "regenerate with: python -m nudge.sessions.schemas")


def test_every_shipped_example_is_a_valid_script() -> None:
    validator = _validator(script_schema())
    scripts = sorted(EXAMPLES.rglob("*.yaml"))
    assert len(scripts) >= 20
    for path in scripts:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        errors = [e.message for e in validator.iter_errors(data)]
        assert not errors, f"{path.name}: {errors}"
    bad = yaml.safe_load((EXAMPLES / "width.yaml").read_text(encoding="utf-8"))
    bad["impulses"][0]["force"] = [1.0, "hard"]
    bad["speed"] = 2
    assert len(list(validator.iter_errors(bad))) == 2


def test_a_real_runs_events_are_valid_and_carry_the_scripts_labels(tmp_path: Path) -> None:
    validator = _validator(events_schema())
    result = run_script(load_script(EXAMPLES / "figure6.yaml"), base=EXAMPLES,
                        backend="kinematic")
    events = [json.loads(line) for line in result.events.dumps().splitlines()]
    for event in events:
        errors = [e.message for e in validator.iter_errors(event)]
        assert not errors, f"{event['kind']} at {event['t']}: {errors}"
    assert events[0]["kind"] == "start" and events[0]["schema"] == 1
    impulses = [e for e in events if e["kind"] == "impulse"]
    assert [(e["label"], e["script_impulse"]) for e in impulses] == [
        ("f1", 1), ("f2", 2), ("f3", 3)]
    broken = dict(impulses[0], point=[0.1])
    assert list(validator.iter_errors(broken))
    assert list(validator.iter_errors({"t": 1.0, "kind": "no_such_kind"}))
