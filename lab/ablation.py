"""Ablations: a loaded rule program with one mechanism taken out, to measure what it is worth.

They act on the checked program, not on the files, so they apply to any rule set: every
reflex rule dropped, every shape agent's floor set to zero, or named agents removed (the
confusion agent, say: the rules that read what it publishes then never fire).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from nudge.dsl.model import Program

ABLATIONS = ("reflexes", "floor")


def ablate(program: Program, *, mechanisms: Iterable[str] = (),
           without: Iterable[str] = ()) -> Program:
    agents = dict(program.agents)
    for name in without:
        if name not in agents:
            raise ValueError(f"no agent '{name}' to leave out; the rules have: "
                             f"{', '.join(sorted(agents))}")
        del agents[name]
    for mechanism in mechanisms:
        if mechanism == "reflexes":
            agents = {n: replace(a, rules=tuple(r for r in a.rules if r.reflex is None))
                      for n, a in agents.items()}
        elif mechanism == "floor":
            agents = {n: replace(a, floor=0.0) if a.floor is not None else a
                      for n, a in agents.items()}
        else:
            raise ValueError(f"unknown ablation '{mechanism}'; there are: "
                             f"{', '.join(ABLATIONS)}")
    return replace(program, agents=agents)
