"""The fast loop gives the reference loop's events and trace, on a population of scripts.

The fast loop advances quiet stretches in blocks and runs a plant's agents as one step; the
reference runs every agent as its own periodic task, tick by tick (`runtime.network.LOOPS`).
On every script of `loop_population` (the shipped examples and scripts drawn across
families, noise, nudges, bumps, leans, hard pushes, faults, directives, the trackball and
jitter), both loops must give the same events, every field, floats within 1e-9, and the
same trace.csv within 1e-9.
"""

from __future__ import annotations

import pytest
from loop_population import compare_events, compare_traces, population

from nudge.sessions.session import run_script

KINEMATIC = population("kinematic", 40)


def run(script, base, backend, loop, folder):
    result = run_script(script, base=base, backend=backend, loop=loop, out=folder)
    result.write(folder)
    assert result.error is None and result.fault is None, result.error or result.fault
    return result.events.events, (folder / "trace.csv").read_text()


@pytest.mark.parametrize("name,script,base", KINEMATIC, ids=[c[0] for c in KINEMATIC])
def test_the_fast_kinematic_loop_gives_the_reference_events_and_trace(name, script, base,
                                                                      tmp_path):
    fast = run(script, base, "kinematic", "fast", tmp_path / "fast")
    reference = run(script, base, "kinematic", "reference", tmp_path / "reference")
    problems = compare_events(fast[0], reference[0]) + compare_traces(fast[1], reference[1])
    assert not problems, "\n".join(problems)


def test_the_population_holds_what_it_claims():
    """Every kind of case is in it, so that a pass means something."""
    scripts = [s for _, s, _ in KINEMATIC]
    assert len(scripts) >= 50
    profiles = {i.profile for s in scripts for i in s.impulses}
    assert {"half_sine", "square", "triangle", "ramp", "hold"} <= profiles
    assert {f.kind for s in scripts for f in s.faults} >= {"nan", "inf", "stuck",
                                                          "saturated", "dropout"}
    assert any(s.directives for s in scripts)
    assert any(s.input == "trackball" for s in scripts)
    assert any(s.jitter for s in scripts)
    assert any(s.noise == 0 for s in scripts) and any(s.noise > 0 for s in scripts)
    assert any(i.duration < 0.05 for s in scripts for i in s.impulses)  # bumps
    assert len({s.start.shape for s in scripts}) >= 5
