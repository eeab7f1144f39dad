"""Checks of families, the workspace and computed features; builds their checked models.

A family is checked twice: its text (names, units, which parameters it may read), then its
geometry, drawn over a grid of its parameters' declared ranges: a family that is degenerate,
crosses itself, runs clockwise or leaves the workspace at any of those values is an error
with a caret at the vertex or segment to blame, so that no run ever meets one.
"""

from __future__ import annotations

import itertools

import numpy as np

from . import ast, kept_verdicts
from .check_context import Context
from .expressions import PRIMITIVES, RELATIONS, Checked, Typer, compile_expr, words
from .families import DrawError, Family, FamilyLimit, FamilyPiece, FamilyVertex
from .model import Workspace
from .planar import first_crossing, signed_area
from .suggestions import suggest
from .units import DIMENSIONLESS, LENGTH, parse_unit

FAMILY_SETTINGS = {"uses": "the parameters it is drawn from, such as 'width, height'",
                   "dwell": "for an open path, the share of the period held at each end",
                   "color": 'the colour it is drawn in, such as "tab:blue"'}
GRID_POINTS = 3  # values per parameter in the geometry check: its ends and its middle
# Geometry verdicts by what decides them (the family's text and the parameters' ranges):
# editors and `nudge check` on one changed file re-check unchanged families for free.
_VERDICTS: dict[tuple, list[tuple[str, str, ast.Span]]] = {}


def check_families(ctx: Context) -> None:
    """Families, the workspace, parameter defaults, then every computed feature."""
    origins: dict[str, ast.Span] = {}
    for rule_file in ctx.loaded.files:
        for item in rule_file.items:
            if isinstance(item, ast.FamilyDecl):
                if item.name.text in origins:
                    other = origins[item.name.text]
                    ctx.error("E102", f"family '{item.name.text}' is already defined at "
                              f"{other.path}:{other.line}:{other.column}", item.name.span)
                    continue
                origins[item.name.text] = item.name.span
                ctx.family_origin[item.name.text] = ctx.loaded.resolve(rule_file.path)
                family = _family(ctx, item)
                if family is not None:
                    ctx.program.families[family.name] = family
            elif isinstance(item, ast.WorkspaceDecl):
                _workspace(ctx, item)
    for family in ctx.program.families.values():
        _geometry(ctx, family)
    for feature in list(ctx.program.features.values()):
        if feature.decl.definition is not None:
            _definition(ctx, feature)
        elif feature.categorical and not feature.values:
            ctx.error("E114", f"feature '{feature.name}' needs a domain ('in [...]'), values "
                      "('one of {...}') or a definition ('= ...')", feature.decl.name.span)


def family_visible(ctx: Context, name: str, span: ast.Span) -> bool:
    origin = ctx.family_origin.get(name)
    return origin is not None and origin in ctx.loaded.scope(span.path)


def unknown_family(ctx: Context, name: ast.Name) -> None:
    if name.text in ctx.program.families and not family_visible(ctx, name.text, name.span):
        ctx.error("E101", f"family '{name.text}' is defined in another file; add a 'use' of "
                  "it", name.span)
    else:
        ctx.error("E101", f"unknown family '{name.text}'"
                  f"{suggest(name.text, ctx.program.families)}"
                  + (f" (families: {', '.join(sorted(ctx.program.families))})"
                     if ctx.program.families else " (no family is declared)"), name.span)


def _workspace(ctx: Context, decl: ast.WorkspaceDecl) -> None:
    if ctx.program.workspace is not None:
        ctx.error("E102", "the workspace is declared twice", decl.span)
        return
    ranges = []
    for axis, (lo, hi) in (("x", decl.x), ("z", decl.z)):
        values = [ctx.si(q, LENGTH, f"the workspace's {axis} range") for q in (lo, hi)]
        if None in values:
            return
        if not values[0] < values[1]:
            ctx.error("E114", f"the workspace's {axis} range must run from low to high", lo.span)
            return
        ranges.append(tuple(values))
    ctx.program.workspace = Workspace(ranges[0], ranges[1], decl)


def _family(ctx: Context, decl: ast.FamilyDecl) -> Family | None:
    before = len(ctx.diagnostics)
    name = decl.name.text
    flags = [flag.text for flag in decl.flags]
    if len(flags) > 1:
        ctx.error("E113", f"family '{name}' is said to be {' and '.join(flags)}; it is one of "
                  "'closed' or 'open'", decl.flags[1].span)
    closed = (flags[0] if flags else "closed") == "closed"
    settings: dict[str, ast.FamilySetting] = {}
    for setting in decl.settings:
        key = setting.key.text
        if key not in FAMILY_SETTINGS:
            ctx.error("E113", f"unknown family setting '{key}'{suggest(key, FAMILY_SETTINGS)} "
                      f"(a family takes: {', '.join(FAMILY_SETTINGS)})", setting.key.span)
        elif key in settings:
            ctx.error("E102", f"setting '{key}' is given twice", setting.key.span)
        else:
            settings[key] = setting
    uses = _uses(ctx, settings.get("uses"))
    dwell = _dwell(ctx, settings.get("dwell"), closed)
    color = None
    if "color" in settings:
        color = settings["color"].value
        if not isinstance(color, str):
            ctx.error("E113", f"'color' expects {FAMILY_SETTINGS['color']}", settings["color"].span)
    typer = _family_typer(ctx, uses)
    vertices: list[FamilyVertex] = []
    index: dict[str, int] = {}
    for vertex in decl.vertices:
        if vertex.name.text in index:
            ctx.error("E102", f"vertex '{vertex.name.text}' is declared twice in '{name}'",
                      vertex.name.span)
            continue
        coords_ok = all(_length(ctx, typer, e, "a coordinate") for e in (vertex.x, vertex.z))
        index[vertex.name.text] = len(vertices)
        if coords_ok:
            vertices.append(FamilyVertex(vertex.name.text, vertex.corner,
                                         compile_expr(vertex.x), compile_expr(vertex.z), vertex))
        else:
            vertices.append(None)  # type: ignore[arg-type]
    need = 3 if closed else 2
    if len(decl.vertices) < need:
        ctx.error("E118", f"a {'closed' if closed else 'open'} family needs at least {need} "
                  f"vertices, '{name}' has {len(decl.vertices)}", decl.name.span)
    count = len(index) if closed else max(len(index) - 1, 0)
    pieces: list[FamilyPiece | None] = [FamilyPiece(None, None, None)] * count
    named: set[str] = set()
    for segment in decl.segments:
        _segment(ctx, typer, segment, index, closed, pieces, named, name)
    limits = [_limit(ctx, typer, limit, uses) for limit in decl.limits]
    if len(ctx.diagnostics) > before or None in vertices or None in limits:
        return None
    return Family(name, decl.doc, closed, tuple(uses), dwell, color, tuple(vertices),
                  tuple(pieces), tuple(limits), decl)  # type: ignore[arg-type]


def _uses(ctx: Context, setting: ast.FamilySetting | None) -> list[str]:
    if setting is None:
        return []
    if type(setting.value) is not tuple:  # a list of names (a Quantity is a tuple node)
        ctx.error("E113", f"'uses' expects {FAMILY_SETTINGS['uses']}", setting.span)
        return []
    uses = []
    for name in setting.value:
        if name.text in ctx.program.parameters and ctx.visible(name.text, name.span):
            uses.append(name.text)
        else:
            ctx.error("E101", f"undefined parameter '{name.text}'"
                      f"{suggest(name.text, ctx.program.parameters)}", name.span)
    return uses


def _dwell(ctx: Context, setting: ast.FamilySetting | None, closed: bool) -> float:
    if setting is None:
        return 0.0
    if closed:
        ctx.error("E113", "a closed family has no ends to dwell at", setting.key.span)
        return 0.0
    if not isinstance(setting.value, ast.Quantity):
        ctx.error("E113", f"'dwell' expects {FAMILY_SETTINGS['dwell']}", setting.span)
        return 0.0
    share = ctx.si(setting.value, DIMENSIONLESS, "a dwell")
    if share is not None and not 0.0 <= share < 0.5:
        ctx.error("E114", f"a dwell is a share of the period in [0, 0.5), got {share:g}",
                  setting.value.span)
        return 0.0
    return share or 0.0


def _family_typer(ctx: Context, uses: list[str]) -> Typer:
    missing: set[str] = set()

    def parameter(name: ast.Name):
        known = ctx.program.parameters.get(name.text)
        if known is None or not ctx.visible(name.text, name.span):
            ctx.error("E101", f"undefined parameter '{name.text}'"
                      f"{suggest(name.text, ctx.program.parameters)}", name.span)
            return None
        if name.text not in uses:
            if name.text not in missing:  # once per family, at its first use
                missing.add(name.text)
                ctx.error("E101", f"'{name.text}' is not among the parameters this family "
                          "uses; add it to 'uses'", name.span)
            return None
        return known.dimension

    return Typer(ctx.error, parameter, None)


def _length(ctx: Context, typer: Typer, expr: ast.Expr, what: str) -> bool:
    checked = typer.check(expr)
    if checked is None:
        return False
    if checked.dimension != LENGTH and not checked.zero:
        ctx.error("E106", f"{what} is a length, but this is {words(checked.dimension)}"
                  " (write it in cm, for example)", expr.span)
        return False
    return True


def _segment(ctx, typer, segment: ast.SegmentDecl, index: dict[str, int], closed: bool,
             pieces: list, named: set[str], family: str) -> None:
    ends = []
    for end in (segment.start, segment.end):
        if end.text not in index:
            ctx.error("E101", f"'{end.text}' is no vertex of '{family}'"
                      f"{suggest(end.text, index)}", end.span)
        ends.append(index.get(end.text))
    if segment.name.text in named or segment.name.text in index:
        ctx.error("E102", f"'{segment.name.text}' already names a segment or vertex of "
                  f"'{family}'", segment.name.span)
    named.add(segment.name.text)
    if None in ends:
        return
    i, j = ends
    n = len(index)
    if j != i + 1 and not (closed and i == n - 1 and j == 0):
        ctx.error("E117", f"a segment joins a vertex to the next one in travel order; after "
                  f"'{segment.start.text}' comes "
                  + (f"'{_name_at(index, (i + 1) % n)}'" if closed or i + 1 < n else
                     "nothing (the path is open)"), segment.end.span)
        return
    around = None
    if segment.around is not None:
        if all(_length(ctx, typer, e, "an arc's centre coordinate") for e in segment.around):
            around = (compile_expr(segment.around[0]), compile_expr(segment.around[1]))
    if pieces[i].decl is not None:
        ctx.error("E102", f"the piece from '{segment.start.text}' is named twice",
                  segment.name.span)
        return
    pieces[i] = FamilyPiece(segment.name.text, around, segment)


def _name_at(index: dict[str, int], position: int) -> str:
    return next(name for name, i in index.items() if i == position)


def _limit(ctx, typer, limit: ast.LimitDecl, uses: list[str]) -> FamilyLimit | None:
    name = limit.parameter.text
    if name not in uses:
        ctx.error("E101", f"a family limits only parameters it uses; '{name}' is not in its "
                  "'uses'", limit.parameter.span)
        return None
    checked = typer.check(limit.bound)
    dimension = ctx.program.parameters[name].dimension
    if checked is None:
        return None
    if checked.dimension != dimension and not checked.zero:
        ctx.error("E106", f"'{name}' is {words(dimension)}, but its limit is "
                  f"{words(checked.dimension)}", limit.bound.span)
        return None
    return FamilyLimit(name, limit.side, compile_expr(limit.bound), limit)


# ---- geometry over the parameters' ranges ----------------------------------------------------


def parameter_grid(program, family: Family):
    """Parameter values at which a family is checked: each used parameter's ends and between,
    others at their default; every combination, as (asked, clamped by the family's limits),
    clamped None when a limit cannot be computed there."""
    base = {name: p.default_value for name, p in program.parameters.items()}
    axes = [np.linspace(*program.parameters[name].bounds, GRID_POINTS)
            for name in family.uses]
    for values in itertools.product(*axes):
        params = dict(base)
        params.update({name: float(v) for name, v in zip(family.uses, values, strict=True)})
        try:
            yield params, family.clamp(params)
        except DrawError:
            yield params, None


def _limits_in_range(program, family: Family, asked: dict, params: dict) -> None:
    """A limit may narrow a parameter's range, never push it outside."""
    for limit in family.limits:
        low, high = program.parameters[limit.parameter].bounds
        value = params[limit.parameter]
        if not low - 1e-12 <= value <= high + 1e-12:
            unit = program.parameters[limit.parameter].unit
            scale = parse_unit(unit).scale if unit else 1.0
            raise DrawError(f"the limit on '{limit.parameter}' gives {value / scale:.4g}"
                            f"{' ' + unit if unit else ''}, outside its declared range "
                            f"[{low / scale:g}, {high / scale:g}]{' ' + unit if unit else ''}",
                            limit.decl.span)


def _where(program, family: Family, params: dict[str, float]) -> str:
    if not family.uses:
        return ""
    parts = []
    for name in family.uses:
        parameter = program.parameters[name]
        unit = parameter.unit
        scale = parse_unit(unit).scale if unit else 1.0
        parts.append(f"{name} = {params[name] / scale:.4g}" + (f" {unit}" if unit else ""))
    return " (at " + ", ".join(parts) + ")"


def _geometry(ctx: Context, family: Family) -> None:
    """Draw the family over its parameter grid and report the first problem of each kind."""
    span = family.decl.span
    source = ctx.loaded.sources.get(span.path) or next(
        (f.text for f in ctx.loaded.files if f.path == span.path), "")
    lines = source.splitlines()[span.line - 1:span.end_line]
    workspace = ctx.program.workspace
    # everything the drawing and its messages read besides the code (units: messages give
    # values in the parameter's own unit)
    drawn_from = (span.line, tuple(lines),
                  tuple((n, p.bounds, p.default, p.unit)
                        for n, p in sorted(ctx.program.parameters.items())),
                  (workspace.x, workspace.z) if workspace else None)
    key = (span.path, *drawn_from)
    if key not in _VERDICTS:
        if len(_VERDICTS) > 512:
            _VERDICTS.clear()
        verdicts = kept_verdicts.load(drawn_from, span.path)
        if verdicts is None:
            verdicts = _draw_over_grid(ctx.program, family)
            # kept by text, not path, so that copies share them (a tuning study's trials);
            # not for an editor's unsaved text, nor a verdict that points into another file
            if not ctx.loaded.unsaved and all(where.path == span.path
                                              for _, _, where in verdicts):
                kept_verdicts.store(drawn_from, verdicts)
        _VERDICTS[key] = verdicts
    for code, message, where in _VERDICTS[key]:
        ctx.error(code, message, where)


def _draw_over_grid(program, family: Family) -> list[tuple[str, str, ast.Span]]:
    """(code, message, span) of the first problem of each kind over the parameter grid."""
    found: list[tuple[str, str, ast.Span]] = []
    reported: set[str] = set()
    for asked, params in parameter_grid(program, family):
        try:
            if params is None:
                family.clamp(asked)  # raises the limit's own error
            _limits_in_range(program, family, asked, params)
            drawing = family.draw(params)
        except DrawError as error:
            if "E118" not in reported:
                found.append(("E118", f"{error}{_where(program, family, asked)}", error.span))
                reported.add("E118")
            continue
        points = drawing.vertices
        crossing = first_crossing(points, family.closed)
        if family.closed and crossing is None and "E118" not in reported \
                and abs(signed_area(points)) < 1e-12:
            found.append(("E118", f"family '{family.name}' encloses no area"
                      f"{_where(program, family, params)}", family.decl.name.span))
            reported.add("E118")
            continue
        if crossing is not None and "E119" not in reported:
            piece = drawing.pieces[drawing.edge_piece[crossing[1]]]
            found.append(("E119", f"family '{family.name}' crosses itself: the piece from "
                      f"'{_piece_start(family, drawing, crossing[1])}' meets the piece from "
                      f"'{_piece_start(family, drawing, crossing[0])}'"
                      f"{_where(program, family, params)}", _piece_span(family, drawing, piece)))
            reported.add("E119")
        if family.closed and crossing is None and signed_area(points) < 0 \
                and "E120" not in reported:
            found.append(("E120", f"family '{family.name}' runs clockwise; list its vertices "
                      "counter-clockwise, as the operator sees the path",
                      family.vertices[0].decl.span))
            reported.add("E120")
        workspace = program.workspace
        if workspace is not None and "E121" not in reported:
            (xlo, xhi), (zlo, zhi) = workspace.x, workspace.z
            outside = np.nonzero((points[:, 0] < xlo - 1e-9) | (points[:, 0] > xhi + 1e-9)
                                 | (points[:, 1] < zlo - 1e-9) | (points[:, 1] > zhi + 1e-9))[0]
            if len(outside):
                k = int(outside[0])
                x, z = points[k]
                found.append(("E121", f"family '{family.name}' leaves the workspace (x in "
                          f"[{xlo * 100:g}, {xhi * 100:g}] cm, z in [{zlo * 100:g}, "
                          f"{zhi * 100:g}] cm): this point reaches ({x * 100:.3g} cm, "
                          f"{z * 100:.3g} cm){_where(program, family, params)}",
                          _vertex_span(family, drawing, k)))
                reported.add("E121")
    return found


def _piece_start(family: Family, drawing, edge: int) -> str:
    return family.vertices[int(drawing.edge_piece[edge])].name


def _piece_span(family: Family, drawing, piece) -> ast.Span:
    i = drawing.pieces.index(piece)
    return family.vertices[i].decl.span


def _vertex_span(family: Family, drawing, k: int) -> ast.Span:
    """The declaration that put polyline vertex k where it is."""
    declared = [0] + [p.first + p.count for p in drawing.pieces]
    if k in declared:
        return family.vertices[declared.index(k) % len(family.vertices)].decl.span
    edge = k - 1
    piece = family.pieces[int(drawing.edge_piece[edge])]
    return piece.decl.span if piece.decl is not None else family.decl.name.span


# ---- computed features ----------------------------------------------------------------------


def _definition(ctx: Context, feature) -> None:
    decl: ast.FeatureDecl = feature.decl
    if decl.rate_of is not None:
        ctx.error("E114", "a computed feature has no 'rate of'", decl.rate_of.span)
        return
    typer = Typer(ctx.error, lambda name: _feature_parameter(ctx, name),
                  lambda node: _primitive(ctx, node))
    checked = typer.check(decl.definition)
    if checked is None:
        return
    if checked.categorical:
        if decl.domain is not None:
            ctx.error("E106", f"'{feature.name}' is defined as a crisp value (a name), so it "
                      "has values, not a domain", decl.domain[0].span)
            return
        for value in decl.values:
            if value.text not in checked.values:
                ctx.error("E103", f"'{value.text}' is not a value its definition can give "
                          f"(it gives: {', '.join(checked.values)})", value.span)
                return
        values = checked.values
    else:
        if decl.domain is None:
            ctx.error("E114", f"'{feature.name}' is defined as {words(checked.dimension)}; "
                      "give it a domain ('in [...]') for its sets", decl.name.span)
            return
        if feature.dimension is not None and checked.dimension != feature.dimension \
                and not checked.zero:
            ctx.error("E106", f"the definition of '{feature.name}' is "
                      f"{words(checked.dimension)}, but its domain is "
                      f"{words(feature.dimension)}", decl.definition.span)
            return
        values = feature.values
    source = None
    if isinstance(decl.definition, ast.Geometry) and decl.definition.feature is not None:
        source = decl.definition.feature.text
    ctx.program.features[feature.name] = type(feature)(
        **{**{f: getattr(feature, f) for f in feature.__dataclass_fields__},
           "values": values, "definition": compile_expr(decl.definition),
           "previous_of": source})


def _feature_parameter(ctx: Context, name: ast.Name):
    known = ctx.program.parameters.get(name.text)
    if known is None or not ctx.visible(name.text, name.span):
        ctx.error("E101", f"undefined parameter '{name.text}'"
                  f"{suggest(name.text, ctx.program.parameters)}", name.span)
        return None
    return known.dimension


def _primitive(ctx: Context, node: ast.Geometry) -> Checked | None:
    dimension = PRIMITIVES[node.primitive]
    if node.primitive == "against_previous":
        return _against(ctx, node)
    if node.primitive == "previous_value":
        return _previous(ctx, node)
    family = None
    if node.target is not None:
        family = ctx.program.families.get(node.target.text)
        if family is None or not family_visible(ctx, node.target.text, node.target.span):
            if node.target.text in ctx.family_origin and family is None:
                return None  # the family itself has errors, reported at its declaration
            unknown_family(ctx, node.target)
            return None
    elif node.primitive in ("nearest_corner", "nearest_segment", "distance_segment",
                            "angle_segment"):
        ctx.error("E117", "the current path's corners and segments have no fixed names; "
                  "name a family here", node.span)
        return None
    if node.segment is not None:
        if node.segment.text not in family.segment_names:
            named = family.segment_names
            ctx.error("E101", f"'{family.name}' has no segment '{node.segment.text}'"
                      f"{suggest(node.segment.text, named)}"
                      + (f" (its segments: {', '.join(named)})" if named else
                         " (it names no segments)"), node.segment.span)
            return None
    if node.primitive == "nearest_corner":
        if not family.corner_names:
            ctx.error("E117", f"'{family.name}' has no corners", node.span)
            return None
        return Checked(None, family.corner_names)
    if node.primitive == "nearest_segment":
        unnamed = [f"{family.vertices[i].name} -> "
                   f"{family.vertices[(i + 1) % len(family.vertices)].name}"
                   for i, piece in enumerate(family.pieces) if piece.name is None]
        if unnamed:
            ctx.error("E117", f"every segment of '{family.name}' needs a name for 'nearest "
                      f"segment of' it; unnamed: {', '.join(unnamed)}", node.target.span)
            return None
        return Checked(None, family.segment_names)
    return Checked(dimension)


def _source_feature(ctx: Context, node: ast.Geometry):
    """The feature a `previous X` or `X against previous` reads, or E101 and None."""
    name = node.feature.text
    source = ctx.program.features.get(name)
    if source is None or not ctx.visible(name, node.feature.span):
        ctx.error("E101", f"undefined feature '{name}'{suggest(name, ctx.program.features)}",
                  node.feature.span)
        return None
    return source


def _previous(ctx: Context, node: ast.Geometry) -> Checked | None:
    """`previous X`: X's value at the previous impulse, of X's own type."""
    source = _source_feature(ctx, node)
    if source is None:
        return None
    if source.rate_of is not None:
        ctx.error("E117", f"'{source.name}' is a blackboard value, not a feature of an "
                  "impulse: it has no previous impulse's value", node.feature.span)
        return None
    if source.dimension is None:
        return Checked(None, tuple(source.values))
    return Checked(source.dimension)


def _against(ctx: Context, node: ast.Geometry) -> Checked | None:
    source = _source_feature(ctx, node)
    if source is None:
        return None
    name = source.name
    definition = source.decl.definition
    if not (isinstance(definition, ast.Geometry)
            and definition.primitive in ("nearest_corner", "nearest_segment")):
        ctx.error("E117", f"'against previous' compares a nearest corner or segment; "
                  f"'{name}' is not defined as one", node.feature.span)
        return None
    return Checked(None, RELATIONS)
