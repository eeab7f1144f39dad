"""The nudge rule language: grammar, parser, AST, units, fuzzy sets, checker, compiler."""
