"""'Did you mean ...?': the closest names to a word, for every message that names a choice.

A module of its own, below everything that words a diagnostic (the checker, expressions,
and the layers above that name agents, gestures or options), so that none of them has to
import the checker for it.
"""

from __future__ import annotations

import difflib


def suggest(word: str, choices) -> str:
    """'; did you mean ...?' with the one or two closest names (a fix only when one)."""
    close = difflib.get_close_matches(word, list(choices), n=2)
    if len(close) == 2 and difflib.SequenceMatcher(None, word, close[0]).ratio() > \
            difflib.SequenceMatcher(None, word, close[1]).ratio() + 0.1:
        close = close[:1]  # one clearly closer than the other
    if not close:
        return ""
    return "; did you mean " + " or ".join(f"'{c}'" for c in close) + "?"
