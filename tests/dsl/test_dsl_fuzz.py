"""Random mutations of the shipped rule files never crash `nudge check`.

Whatever a file holds, the checker answers with diagnostics and an exit code of 0, 1 or 2;
an internal error (exit 3) or an escaping exception fails this test with the file that
caused it. Mutations: deleted, duplicated, swapped and replaced tokens, and random bytes.
"""

from __future__ import annotations

import contextlib
import io
import re
import shutil
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nudge.cli import main
from nudge.rules import rules_dir

TOKEN = re.compile(r"\s+|[A-Za-z_]\w*|[+-]?\d+(?:\.\d*)?|\"[^\"\n]*\"|#[^\n]*|.", re.S)
SOURCES = {path.name: path.read_text() for path in sorted(rules_dir().glob("*.nudge"))}
NAMES = sorted(SOURCES)


@st.composite
def mutated_file(draw) -> tuple[str, bytes]:
    name = draw(st.sampled_from(NAMES))
    tokens = TOKEN.findall(SOURCES[name])
    for _ in range(draw(st.integers(1, 4))):
        if not tokens:
            break
        i = draw(st.integers(0, len(tokens) - 1))
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", "replace", "bytes"]))
        if kind == "delete":
            del tokens[i]
        elif kind == "duplicate":
            tokens.insert(i, tokens[i])
        elif kind == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif kind == "replace":
            tokens[i] = draw(st.sampled_from(tokens))
        else:
            noise = draw(st.binary(min_size=1, max_size=8)).decode("latin-1")
            tokens.insert(i, noise)
    text = "".join(tokens)
    encoding = draw(st.sampled_from(["utf-8", "latin-1"]))
    return name, text.encode(encoding, errors="replace")


_WORKDIR = Path(tempfile.mkdtemp(prefix="nudge-fuzz-"))
for _name, _text in SOURCES.items():
    (_WORKDIR / _name).write_text(_text)


@settings(max_examples=5000, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_file())
def test_mutated_rule_files_never_crash_the_checker(case):
    name, payload = case
    target = _WORKDIR / f"mutant_{name}"
    target.write_bytes(payload)
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(["check", str(target)])
    finally:
        target.unlink()
    assert code in (0, 1, 2), (code, err.getvalue(), payload)
    assert "Traceback" not in out.getvalue() + err.getvalue()


def teardown_module() -> None:
    shutil.rmtree(_WORKDIR, ignore_errors=True)
