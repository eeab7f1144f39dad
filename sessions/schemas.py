"""JSON Schemas of the two formats a user writes or reads: impulse scripts and events.

The script schema is the validating pydantic model's own (`Script.model_json_schema()`), so
it cannot drift from what `nudge sim` accepts (pydantic's checks beyond types, such as "one
of `at` or `near`", are not in it). The events schema is written here, kind by kind, with
the fields each kind always has (docs/scripts.md, "Output"); readers must ignore fields they
do not know, so it allows others. Both are written to docs/schemas/ by `python -m
nudge.sessions.schemas`, and tests/sessions/test_schemas.py checks that the files are current.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .recorder import EVENTS_SCHEMA
from .script import Script

DRAFT = "https://json-schema.org/draft/2020-12/schema"
_NUMBER = {"type": "number"}
_INT = {"type": "integer"}
_STR = {"type": "string"}
_BOOL = {"type": "boolean"}
_PAIR = {"type": "array", "items": _NUMBER, "minItems": 2, "maxItems": 2}
_NUMBERS = {"type": "object", "additionalProperties": {"type": ["number", "null"]}}
_STRINGS = {"type": "object", "additionalProperties": _STR}
_MAYBE_STR = {"type": ["string", "null"]}

# kind -> the fields it always has, and their types
EVENT_KINDS: dict[str, dict[str, dict]] = {
    "start": {"schema": {"const": EVENTS_SCHEMA}, "script": _STR, "shape": _STR,
              "params": _NUMBERS, "period": _NUMBER, "seed": _INT, "backend": _STR,
              "agents": {"type": "array", "items": _STR}, "rules": _STR,
              "families": {"type": "array", "items": _STR}, "family_colors": _STRINGS,
              "agent_families": _STRINGS, "agent_kinds": _STRINGS,
              "parameter_units": {"type": "object"}},
    "impulse": {"index": _INT, "t_start": _NUMBER, "point": _PAIR, "force": _PAIR,
                "magnitude": _NUMBER, "duration": _NUMBER, "features": {"type": "object"},
                "label": _MAYBE_STR, "script_impulse": {"type": ["integer", "null"]}},
    "evaluation": {"impulse": _INT, "agent": _STR,
                   "fired": {"type": "array", "items": {
                       "type": "array", "prefixItems": [_STR, _NUMBER], "minItems": 2,
                       "maxItems": 2}},
                   "delta": _NUMBER, "dampen": _NUMBER, "before": _NUMBER, "after": _NUMBER},
    "shape": {"from": _STR, "to": _STR, "agent": _STR, "confidence": _NUMBER,
              "holder_confidence": _NUMBER},
    "token": {"agent": _STR, "reason": _STR},
    "param": {"name": _STR, "from": _NUMBER, "to": _NUMBER, "agent": _STR, "reflex": _BOOL},
    "request_ignored": {"agent": _STR},
    "agent_fault": {"agent": _STR, "error": _STR},
    "reconfigure": {},
    "reconfigure_failed": {"error": _STR},
    "impulse_not_fired": {"number": _INT},
    "adjusted": {"field": _STR, "reason": _STR},
    "lean": {"t_start": _NUMBER, "point": _PAIR, "magnitude": _NUMBER},
    "protective_stop": {"cause": _STR},
    "resume": {"stopped_for": _NUMBER},
    "blow": {"t_start": _NUMBER, "point": _PAIR, "reason": _STR},
    "run_stopped": {"error": _STR},
    "sensor_fault": {"fault": _STR, "state": {"enum": ["start", "end"]}, "sensor": _STR},
    "end": {"shape": _STR, "params": _NUMBERS, "reason": _STR},
}


def script_schema() -> dict:
    """An impulse script (YAML, read as JSON would be)."""
    schema = {"$schema": DRAFT, "$id": "nudge/script.schema.json"}
    schema.update(Script.model_json_schema())
    schema["title"] = "nudge impulse script"
    schema["description"] = ("An impulse script for `nudge sim` (docs/scripts.md). Checks "
                             "that need more than one field (one of `at` or `near`, a time "
                             "before the run's end) are nudge's, not the schema's.")
    return schema


def events_schema() -> dict:
    """One line of events.jsonl."""
    branches = [{"if": {"properties": {"kind": {"const": kind}}, "required": ["kind"]},
                 "then": {"required": sorted(fields), "properties": fields}}
                for kind, fields in EVENT_KINDS.items()]
    return {"$schema": DRAFT, "$id": "nudge/events.schema.json",
            "title": "nudge run event (one line of events.jsonl)",
            "description": f"Format version {EVENTS_SCHEMA} (the start event's `schema`). "
                           "Every event has `t` [s] and `kind`; each kind has the fields "
                           "listed for it (docs/scripts.md); other fields may follow.",
            "type": "object", "required": ["t", "kind"],
            "properties": {"t": {"type": "number", "minimum": 0},
                           "kind": {"enum": list(EVENT_KINDS)}},
            "allOf": branches}


def dumps(schema: dict) -> str:
    """The text of a schema file: stable, so that it can be compared and diffed."""
    return json.dumps(schema, indent=2, sort_keys=False) + "\n"


SCHEMAS = {"script.schema.json": script_schema, "events.schema.json": events_schema}


def main(folder: str = "docs/schemas") -> None:
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    for name, make in SCHEMAS.items():
        (out / name).write_text(dumps(make()), encoding="utf-8")
        print(out / name)


if __name__ == "__main__":
    main(*sys.argv[1:2])
