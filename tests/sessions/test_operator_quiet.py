"""The scripted operator's quiet time: while no impulse is under way and none can start, it
answers (0, 0) without walking its impulses. It must give the same forces, and fire the
same impulses at the same steps, as the full walk at every step."""

from __future__ import annotations

import math

from nudge.sessions.operator import ScriptedOperator
from nudge.sessions.script import Impulse


def _impulses() -> tuple[Impulse, ...]:
    return (
        Impulse(at=1.0, force=(5.0, 0.0), duration=0.3),
        Impulse(near=(0.1, 0.0), after=2.0, force=(0.0, 8.0), duration=0.2),
        Impulse(at=2.05, force=(-3.0, 1.0), duration=0.5, profile="square"),  # overlaps
        Impulse(near=(-0.1, 0.0), after=5.5, force=(4.0, 4.0), duration=0.2),
        Impulse(near=(0.0, 0.1), force=(1.0, -2.0), duration=0.1),  # no `after`: any pass
        Impulse(at=9.0, force=(2.0, 2.0), duration=1.5, profile="hold"),
    )


def test_the_quiet_answer_is_the_full_walks():
    quick, full = ScriptedOperator(_impulses()), ScriptedOperator(_impulses())
    quiet_steps = pushed_steps = 0
    for i in range(12_000):  # 12 s at 1 kHz around a circle of 0.1 m, a lap in 4 s
        t = i * 1e-3
        phase = 2.0 * math.pi * t / 4.0
        px, pz = 0.1 * math.cos(phase), 0.1 * math.sin(phase)
        vx, vz = -0.1 * math.sin(phase) * math.pi / 2.0, 0.1 * math.cos(phase) * math.pi / 2.0
        quiet_steps += t < quick._quiet_until
        full._quiet_until = -math.inf  # the full walk at every step
        force = quick.force_xz(t, px, pz, vx, vz)
        assert force == full.force_xz(t, px, pz, vx, vz), t
        assert quick.fired == full.fired
        pushed_steps += force != (0.0, 0.0)
    assert [number for number, _ in quick.fired] == [5, 2, 4]  # `near` impulses, by pass
    assert pushed_steps > 2_000  # every impulse gave its force (timed ones too)
    assert quiet_steps > 1_000  # the fast path did answer, before the first impulse at least
