"""The rule language's reserved words: not to be used as names.

The grammar (`lark_syntax`) refuses them as names, the parser and the checker word their
errors with them, and the language server completes them; a module of their own so that
none of those imports another for a list of words.
"""

KEYWORDS = frozenset({
    "use", "logic", "feature", "rate", "of", "in", "one", "parameter", "shape", "signed",
    "sensor", "agent", "rule", "reflex", "when", "then", "excite", "inhibit", "dampen",
    "level", "change", "by", "per", "at", "most", "is", "not", "very", "somewhat", "and",
    "or", "weight", "circular", "family", "closed", "open", "corner", "point", "segment",
    "around", "limit", "least", "workspace", "default", "distance", "to", "angle", "from",
    "normal", "length", "nearest", "against", "previous", "path", "tune",
})
