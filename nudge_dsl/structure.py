"""What an agent's evaluation depends on, without names and positions.

Two agents with the same key evaluate every impulse to the same numbers (their labels may
differ), so a network can generate and compile their code once: a large deployment is often
many copies of a few agents under new names. Two conditions with the same key are one node of
the network's flattened evaluation (`impulse`).
"""

from __future__ import annotations

from . import ast
from .model import Agent


def condition_key(node: ast.Condition, logic: str) -> tuple:
    """The structure of a condition without its positions: equal keys evaluate equally."""
    if isinstance(node, ast.Test):
        return ("is", node.feature.text, node.negated, tuple(h.text for h in node.hedges),
                node.set.text)
    if isinstance(node, ast.Not):
        return ("not", condition_key(node.operand, logic))
    kind = "and" if isinstance(node, ast.And) else "or"
    return (kind, logic, tuple(condition_key(o, logic) for o in node.operands))


def agent_key(agent: Agent) -> tuple:
    """Everything the generated code of an agent reads (see `compiler._emit_agent`). Numbers
    are keyed by their repr, as the code writes them: -0.0 and 0.0 are not the same code."""
    return (agent.kind, agent.logic, repr(agent.otherwise), repr(agent.reflex_level), tuple(
        (condition_key(r.condition, agent.logic), r.verb, repr(r.amount), repr(r.weight),
         repr(r.reflex), r.features) for r in agent.rules))
