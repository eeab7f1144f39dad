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
    """The structure of a condition without its positions: equal keys evaluate equally.
    Dispatched on the exact class, with no generators: compiling 10,000 agents asks it of
    400,000 nodes."""
    kind = type(node)
    if kind is _TEST:
        hedges = node.hedges
        return ("is", node.feature.text, node.negated,
                tuple([h.text for h in hedges]) if hedges else (), node.set.text)
    if kind is _NOT:
        return ("not", condition_key(node.operand, logic))
    return ("and" if kind is _AND else "or", logic,
            tuple([condition_key(o, logic) for o in node.operands]))


_TEST, _NOT, _AND = ast.Test, ast.Not, ast.And


def agent_key(agent: Agent) -> tuple:
    """Everything the generated code of an agent reads (see `compiler._emit_agent`). Numbers
    are keyed by their repr, as the code writes them: -0.0 and 0.0 are not the same code."""
    logic = agent.logic
    return (agent.kind, logic, repr(agent.otherwise), repr(agent.reflex_level), tuple([
        (condition_key(r.condition, logic), r.verb, repr(r.amount), repr(r.weight),
         repr(r.reflex), r.features) for r in agent.rules]))


def conditions_of(key: tuple) -> tuple:
    """The part of an `agent_key` its rules' conditions make, with its logic: agents alike
    in it differ at most in their amounts, weights and reflexes, so their conditions are
    the same nodes of a flattened network."""
    return key[1], tuple([rule[0] for rule in key[4]])
