"""The figure of a run: a run folder (`events.jsonl`, `trace.csv`) drawn as one PNG.

The figure follows the paper's Figure 6 (section 5): a strip chart of the x and z positions
with the force impulses superimposed, then the agents' confidences, then one spatial x-z panel
per shape visited, showing one actual lap with the impulses drawn as arrows at their points of
application. The strip chart and the spatial panels are two views of the same data, the
first temporal, the second spatial.

Design. Reading and drawing are separate: `read_events` and `read_trace` check the files and
return plain structures (a list of dicts, a dict of numpy arrays by column name), `load_run`
turns them into a `Run` (phases, impulses, parameter changes), `build_figure` draws a `Run`
into a matplotlib `Figure`, and `draw_run` does all three and writes the PNG. Tests inspect the
`Figure`; nothing here knows the physics or the agents, so the module imports only numpy,
matplotlib, json, csv and the standard library, and a run can be redrawn on any machine.
Figures are made with `matplotlib.figure.Figure` and the Agg canvas directly rather than
through `pyplot`, which would keep global state and could pick an interactive backend.

A shape visited twice gets two spatial panels, one per visit (phase), because each visit has
its own impulses and possibly its own parameters. Every impulse arrow starts at its point of
application and points along the mean measured force; all panels share one arrow scale and
one set of axis limits, stated by an arrow key in each panel. Impulse labels in the panels are
placed after the layout is computed, in pixels, next to their arrow's tip where they cover no
other label or arrow (a greedy search over a few spots around the tip).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import is_color_like
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch
from matplotlib.transforms import blended_transform_factory

from .runfolder import (
    AGENT_KINDS,
    CONFIDENCE_PREFIX,
    EVENTS_FILE,
    FIGURE_FILE,
    TRACE_FILE,
    Impulse,
    ParamChange,
    Phase,
    Run,
    RunFormatError,
    lap_window,
    load_run,
    read_events,
    read_trace,
)

__all__ = [
    "EVENTS_FILE",
    "FIGURE_FILE",
    "TRACE_FILE",
    "Impulse",
    "ParamChange",
    "Phase",
    "Run",
    "RunFormatError",
    "FigureFormatError",
    "build_figure",
    "draw_run",
    "figure_format",
    "lap_window",
    "load_run",
    "read_events",
    "read_trace",
]


FIG_WIDTH = 12.0  # [in]
FIG_HEIGHT = 10.0  # [in] with one row of spatial panels
SPATIAL_ROW_HEIGHT = 3.6  # [in] added per extra row of spatial panels
DPI = 100
PANELS_PER_ROW = 4
MIN_EXTENT = 20.0  # [mm] the smallest span of a spatial panel's axes
ARROW_SHARE = 0.3  # the longest impulse arrow is this share of the largest path extent
MAX_POINTS = 20_000  # strip-chart lines are thinned to about this many points
STRIP_WIDTH_IN = 0.71 * FIG_WIDTH  # [in] about the width of the strip chart's axes
SAME_TIME = 0.05  # [s] parameter changes closer than this share one label
PARAM_FONT = 8.5  # [pt]

SHAPE_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink",
                "tab:olive", "tab:cyan")  # by the family's place in the run's family list
PARAMETER_COLORS = ("tab:olive", "tab:cyan", "tab:pink", "tab:brown", "tab:gray")
FORCE_COLOR = "tab:red"
STOP_COLOR = "0.35"  # protective stops: hatched in grey, over any phase colour
X_COLOR, Z_COLOR = "black", "0.45"


# ---- drawing ----------------------------------------------------------------------------------

def _shape_color(shape: str, shapes: Sequence[str], declared: dict | None = None) -> str:
    """A family's colour: the one its rule file declares (`color:`), else one from its place
    in `shapes` (the run's family list), so that one family keeps its colour from run to
    run."""
    if declared and declared.get(shape) and is_color_like(declared[shape]):
        return declared[shape]
    order = [s for s in dict.fromkeys(shapes)
             if not (declared and declared.get(s) and is_color_like(declared[s]))]
    return SHAPE_COLORS[order.index(shape) % len(SHAPE_COLORS)] if shape in order else "0.3"


def _families(run) -> list[str]:
    return list(run.start.get("families") or []) + [p.shape for p in run.phases]


def _levels(positions: Iterable[float], widths: Iterable[float]) -> list[int]:
    """Greedy rows for labels at sorted x positions so that none overlaps on its row."""
    ends: list[float] = []
    levels = []
    for x, w in zip(positions, widths, strict=True):
        level = next((k for k, e in enumerate(ends) if e <= x), len(ends))
        if level == len(ends):
            ends.append(0.0)
        ends[level] = x + w
        levels.append(level)
    return levels


def _time_limits(t: np.ndarray) -> tuple[float, float]:
    """The time axis: the whole trace, or a second around a single sample."""
    return (float(t[0]), float(t[-1])) if t[-1] > t[0] else (t[0] - 0.5, t[0] + 0.5)


def _thin(n: int) -> slice:
    return slice(None, None, max(1, n // MAX_POINTS))


def _text_span(text: str, fontsize: float, t_range: float) -> float:
    """Rough width of a text on the time axis [s]: 0.6 em per character, 0.8 em apart."""
    return (len(text) * 0.6 + 0.8) * fontsize / 72 / STRIP_WIDTH_IN * t_range


def _param_marks(run: Run) -> tuple[list[tuple[float, str, bool]], list[int]]:
    """Parameter changes as (t, label, reflex), those made together in one label, and the
    row of each label so that none overlaps."""
    marks: list[tuple[float, str, bool]] = []
    for change in sorted(run.param_changes, key=lambda c: c.t):
        if marks and change.t - marks[-1][0] < SAME_TIME and marks[-1][2] == change.reflex:
            marks[-1] = (marks[-1][0], marks[-1][1] + ", " + change.label, change.reflex)
        else:
            marks.append((change.t, change.label, change.reflex))
    marks = [(t, label + (" (reflex)" if reflex else ""), reflex) for t, label, reflex in marks]
    t = run.trace["t"]
    span = t[-1] - t[0] if len(t) > 1 else 1.0
    return marks, _levels([m[0] for m in marks], [_text_span(m[1], PARAM_FONT, span)
                                                  for m in marks])


def _draw_strip(ax, run: Run, colors: dict[str, str]) -> None:
    tr = run.trace
    t = tr["t"]
    keep = _thin(len(t))
    axf = ax.twinx()
    ax.set_zorder(axf.get_zorder() + 1)  # positions over the force fill
    ax.patch.set_visible(False)
    for phase in run.phases:
        axf.axvspan(phase.t0, phase.t1, color=colors[phase.shape], alpha=0.08, lw=0)
    stops = _protective_stops(run, float(t[-1]) if len(t) else 0.0)
    for t0, t1 in stops:  # hatched: the arm was off its path, the reference waiting
        axf.axvspan(t0, t1, facecolor="none", edgecolor=STOP_COLOR, hatch="//", lw=0,
                    alpha=0.6)
    force = np.hypot(tr["fx"], tr["fz"])
    if len(t) > MAX_POINTS:  # keep every blip: the envelope of each bucket
        step = len(t) // MAX_POINTS + 1
        t_f, force_f = t[::step], np.maximum.reduceat(force, np.arange(0, len(t), step))
    else:
        t_f, force_f = t, force
    axf.fill_between(t_f, 0, force_f, color=FORCE_COLOR, alpha=0.35, lw=0)
    axf.plot(t_f, force_f, color=FORCE_COLOR, lw=0.8)
    f_max = max(float(np.nanmax(force, initial=0.0)), 1.0)
    span = t[-1] - t[0] if len(t) > 1 else 1.0
    impulses = sorted(run.impulses, key=lambda i: i.t_start + i.t)
    mids = [(imp.t_start + imp.t) / 2 for imp in impulses]
    stacked = _levels([m - _text_span(i.label, 10, span) / 2 for m, i in zip(mids, impulses,
                                                                             strict=True)],
                      [_text_span(i.label, 10, span) for i in impulses])
    axf.set_ylim(0, f_max * (1.3 + 0.09 * max(stacked, default=0)))  # room for the labels
    axf.set_ylabel("|F| measured [N]", color=FORCE_COLOR)
    axf.tick_params(axis="y", colors=FORCE_COLOR)
    for name, ref, color in (("x", "x_ref", X_COLOR), ("z", "z_ref", Z_COLOR)):
        ax.plot(t[keep], tr[name][keep] * 1e3, color=color, lw=1.5, label=f"{name} actual")
        ax.plot(t[keep], tr[ref][keep] * 1e3, color=color, lw=0.9, ls="--", alpha=0.7,
                label=f"{name} reference")
    ax.set_ylabel("position [mm]")
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + 0.08 * (high - low))
    for imp, mid, level in zip(impulses, mids, stacked, strict=True):
        window = (t >= imp.t_start) & (t <= imp.t)
        peak = float(np.nanmax(force[window])) if window.any() else float(np.hypot(*imp.force))
        ax.text(mid, peak + (0.03 + 0.09 * level) * f_max, imp.label,
                transform=axf.transData, ha="center", va="bottom", fontsize=10,
                color=FORCE_COLOR, fontweight="bold", clip_on=True,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    top = blended_transform_factory(ax.transData, ax.transAxes)
    names = [p.shape if p.number == 1 else f"\u2192 {p.shape}" for p in run.phases]
    levels = _levels([p.t0 for p in run.phases],
                     [_text_span(n, 11, span) for n in names])
    for phase, name, level in zip(run.phases, names, levels, strict=True):
        if phase.number > 1:
            ax.axvline(phase.t0, color=colors[phase.shape], lw=1.6)
        ax.text(phase.t0, 1.01 + 0.09 * level, " " + name, transform=top, ha="left",
                va="bottom", fontsize=11, color=colors[phase.shape], fontweight="bold")
    ax.set_xlim(*_time_limits(t))
    ax.legend(loc="upper left", bbox_to_anchor=(1.07, 1.0), borderaxespad=0, fontsize=9,
              handles=ax.get_legend_handles_labels()[0] + [
                  Line2D([], [], color=FORCE_COLOR, lw=6, alpha=0.35, label="|F| (right axis)")]
              + ([Patch(facecolor="none", edgecolor=STOP_COLOR, hatch="//", alpha=0.6,
                        label="protective stop")] if stops else []))


def _protective_stops(run: Run, t_end: float) -> list[tuple[float, float]]:
    """(from, to) of each protective stop: from the first `protective_stop` to its `resume`
    (the run's end if it never resumed)."""
    spans, since = [], None
    for event in run.events:
        if event["kind"] == "protective_stop" and since is None:
            since = float(event["t"])
        elif event["kind"] == "resume" and since is not None:
            spans.append((since, float(event["t"])))
            since = None
    if since is not None:
        spans.append((since, t_end))
    return spans


def _draw_params(ax, run: Run, colors: dict[str, str]) -> None:
    """The thin row of parameter changes: a tick and a small label per change."""
    marks, levels = _param_marks(run)
    rows = max(levels, default=0) + 1
    for (t, label, reflex), level in zip(marks, levels, strict=True):
        y = 1 - (level + 0.5) / rows
        ax.plot([t, t], [y - 0.4 / rows, y + 0.4 / rows], color="0.35", lw=1.2)
        ax.text(t, y, " " + label, ha="left", va="center", fontsize=PARAM_FONT,
                color="0.25", style="italic" if reflex else "normal")
    for phase in run.phases[1:]:
        ax.axvline(phase.t0, color=colors[phase.shape], lw=1.6)
    ax.set_ylim(0, 1)
    ax.set_yticks([])
    ax.set_ylabel("params", rotation=0, ha="right", va="center", fontsize=10)
    if not marks:
        ax.text(0.5, 0.5, "no parameter changes", transform=ax.transAxes, ha="center",
                va="center", fontsize=9, color="0.5")


def _draw_confidence(ax, run: Run, colors: dict[str, str]) -> None:
    t = run.trace["t"]
    keep = _thin(len(t))
    shapes = _families(run)
    voters = {c.agent for c in run.param_changes if c.agent}
    declared = run.start.get("agent_kinds") or {}
    for phase in run.phases:
        ax.axvspan(phase.t0, phase.t1, color=colors[phase.shape], alpha=0.08, lw=0)
    for phase in run.phases[1:]:
        ax.axvline(phase.t0, color=colors[phase.shape], lw=1.6)
    kinds = {}  # agent -> 0 shape, 1 parameter, 2 signed parameter, 3 sensor
    for agent in run.agents:
        values = run.trace[CONFIDENCE_PREFIX + agent]
        negative = bool(np.nanmin(values, initial=0.0) < 0)
        if declared.get(agent) in AGENT_KINDS:
            kinds[agent] = AGENT_KINDS.index(declared[agent])
        else:  # an older or hand-made run: read the kind off the data
            kinds[agent] = (0 if agent in shapes else 2 if negative
                            else 1 if agent in voters else 3)
    signed = 2 in kinds.values()
    n_param = 0
    for agent in sorted(kinds, key=kinds.get):  # shapes, parameters, signed, sensors
        kind = kinds[agent]
        if kind == 0:
            family = (run.start.get("agent_families") or {}).get(agent, agent)
            style = {"color": colors.get(family) or _shape_color(family, shapes), "lw": 2.2,
                     "ls": "-"}
        elif kind in (1, 2):
            style = {"color": PARAMETER_COLORS[n_param % len(PARAMETER_COLORS)], "lw": 1.6,
                     "ls": "--" if kind == 1 else "-."}
            n_param += 1
        else:
            style = {"color": "0.2", "lw": 1.4, "ls": ":"}
        label = f"{agent} ({('shape', 'parameter', 'signed parameter', 'sensor')[kind]})"
        values = run.trace[CONFIDENCE_PREFIX + agent]
        ax.plot(t[keep], values[keep], label=label, **style)
    ax.set_ylim(-1.05 if signed else -0.03, 1.05)
    if signed:
        ax.axhline(0, color="0.6", lw=0.8)
    ax.set_ylabel("confidence")
    ax.set_xlabel("time [s]")
    ax.set_xlim(*_time_limits(t))
    ax.grid(axis="y", color="0.9")
    if run.agents:
        ax.legend(loc="upper left", bbox_to_anchor=(1.07, 1.0), borderaxespad=0, fontsize=9)
    else:
        ax.text(0.5, 0.5, "no confidence.* columns in trace.csv", transform=ax.transAxes,
                ha="center", va="center", color="0.5")


def _arrow_key(force: float) -> float:
    """A round force [N] for the arrow key: 1, 2 or 5 times a power of ten."""
    if force <= 0:
        return 10.0
    power = 10 ** math.floor(math.log10(force))
    return min((m * power for m in (1, 2, 5, 10)), key=lambda v: abs(v - force))


@dataclass
class _LabelJob:
    """The impulse labels of one spatial panel, placed once the layout is known."""

    ax: Any
    path: np.ndarray  # (N, 2) [mm] the lines drawn
    labels: list[tuple[str, np.ndarray, np.ndarray]] = field(default_factory=list)  # tail, tip
    key: np.ndarray | None = None  # (2, 2) [mm] the key arrow
    key_text: Any = None


# Where an impulse label may go around its arrow's tip: (turn from the arrow [deg], gap [px]),
# in order of preference.
_LABEL_SPOTS = sorted(((a, g) for a in (0, 35, -35, 70, -70, 110, -110, 150, -150, 180)
                       for g in (3, 12, 24)), key=lambda s: abs(s[0]) / 35 + s[1] / 12)


def _place_labels(job: _LabelJob, renderer) -> None:
    """Put each impulse label next to its arrow's tip where it covers no other label, arrow,
    key or path line, or as little as possible; in display pixels, after the layout."""
    ax = job.ax
    to_px = ax.transData.transform
    arrows = [to_px(np.linspace(tail, tip, 12)) for _, tail, tip in job.labels]
    if job.key is not None:
        arrows.append(to_px(np.linspace(job.key[0], job.key[1], 6)))
    step = max(1, len(job.path) // 400)
    path = to_px(job.path[::step])
    frame = ax.get_window_extent(renderer)
    taken = [job.key_text.get_window_extent(renderer)] if job.key_text is not None else []
    for k, (label, tail, tip) in enumerate(job.labels):
        text = ax.text(*tip, label, color=FORCE_COLOR, fontsize=10, fontweight="bold",
                       ha="center", va="center", gid=f"impulse-label:{label}")
        extent = text.get_window_extent(renderer)
        half = np.array([extent.width, extent.height]) / 2
        tip_px = to_px(tip)
        shaft = tip_px - to_px(tail)
        length = float(np.hypot(*shaft))
        direction = shaft / length if length > 1e-9 else np.array([0.0, 1.0])
        best, best_cost = tip_px, math.inf
        for rank, (turn, gap) in enumerate(_LABEL_SPOTS):
            c, s_ = math.cos(math.radians(turn)), math.sin(math.radians(turn))
            d = np.array([c * direction[0] - s_ * direction[1], s_ * direction[0]
                          + c * direction[1]])
            center = tip_px + d * (float(np.abs(half * d).sum()) + gap)
            lo, hi = center - half, center + half

            def inside(points: np.ndarray, lo=lo, hi=hi) -> int:
                return int(np.all((points >= lo) & (points <= hi), axis=1).sum())

            clash = (100 * sum(b.x0 < hi[0] and b.x1 > lo[0] and b.y0 < hi[1] and b.y1 > lo[1]
                               for b in taken)
                     + 100 * (lo[0] < frame.x0 or lo[1] < frame.y0 or hi[0] > frame.x1
                              or hi[1] > frame.y1)
                     + 20 * sum(inside(a) for i, a in enumerate(arrows) if i != k)
                     + 10 * inside(arrows[k]) + 2 * (inside(path) > 0))
            cost = clash + 0.3 * rank  # crossing a line beats a label far from its arrow
            if cost < best_cost:
                best, best_cost = center, cost
            if clash == 0:
                break
        text.set_position(ax.transData.inverted().transform(best))
        taken.append(type(extent).from_extents(*(best - half), *(best + half)))


def _draw_key(ax, job: _LabelJob, at: tuple[float, float], force: float, scale: float,
              extent: float) -> None:
    """The arrow key: an arrow of `force` [N] at `at` [mm], at `scale` [mm/N], and its label."""
    x, y = at
    tip = x + force * scale
    ax.add_patch(FancyArrowPatch((x, y), (tip, y), arrowstyle="-|>", mutation_scale=12,
                                 color="0.3", lw=1.5, shrinkA=0, shrinkB=0, gid="arrow-key"))
    job.key = np.array([[x, y], [tip, y]])
    job.key_text = ax.text(tip + 0.02 * extent, y, f"{force:g} N", va="center", ha="left",
                           fontsize=9, color="0.3", clip_on=True)


def _draw_spatial(axes: Sequence, run: Run, colors: dict[str, str]) -> list[_LabelJob]:
    """The x-z panels; returns their impulse labels, to be placed once the layout is known."""
    jobs: list[_LabelJob] = []
    tr = run.trace
    t = tr["t"]
    actual = np.column_stack([tr["x"], tr["z"]]) * 1e3  # [mm]
    ref = np.column_stack([tr["x_ref"], tr["z_ref"]]) * 1e3
    windows = [lap_window(t, ref, phase, run.period) for phase in run.phases]
    laps = [np.vstack([actual[a:b], ref[a:b]]) for a, b in windows]
    every = np.vstack(laps)
    extent = max(float(np.nanmax(np.ptp(every, axis=0), initial=0.0)), MIN_EXTENT)  # [mm]
    forces = [math.hypot(*imp.force) for imp in run.impulses]
    scale = ARROW_SHARE * extent / max(forces) if forces and max(forces) > 0 else 1.0  # mm/N
    points = [every]
    for imp in run.impulses:
        p = np.array(imp.point) * 1e3
        points.append(np.vstack([p, p + np.array(imp.force) * scale * 1.25]))
    cloud = np.vstack(points)
    lo, hi = np.nanmin(cloud, axis=0), np.nanmax(cloud, axis=0)
    middle, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, MIN_EXTENT / 2)
    lo, hi = middle - half, middle + half
    pad = 0.06 * extent
    key_band = 0.12 * extent if forces else 0.0
    xlim = (lo[0] - pad, hi[0] + pad)
    ylim = (lo[1] - pad - key_band, hi[1] + pad)
    key_force = _arrow_key(float(np.median(forces)) if forces else 10.0)
    for ax, phase, (a, b) in zip(axes, run.phases, windows, strict=True):
        color = colors[phase.shape]
        job = _LabelJob(ax, np.vstack([actual[a:b], ref[a:b]]))
        jobs.append(job)
        ax.plot(ref[a:b, 0], ref[a:b, 1], color="0.45", lw=1.2, ls="--")
        ax.plot(actual[a:b, 0], actual[a:b, 1], color="black", lw=1.6)
        for imp in run.impulses:
            if run.phase_of_impulse(imp) is not phase:
                continue
            p = np.array(imp.point) * 1e3
            tip = p + np.array(imp.force) * scale
            ax.plot(*p, "o", color=FORCE_COLOR, ms=4)
            arrow = FancyArrowPatch(tuple(p), tuple(tip), arrowstyle="-|>", mutation_scale=14,
                                    color=FORCE_COLOR, lw=2, shrinkA=0, shrinkB=0,
                                    gid=f"impulse:{imp.label}")
            ax.add_patch(arrow)
            job.labels.append((imp.label, p, tip))
        key_y = ylim[0] + 0.5 * key_band + 0.2 * pad
        key_x = xlim[0] + pad
        if forces:  # the arrow key: no arrows, no key
            _draw_key(ax, job, (key_x, key_y), key_force, scale, extent)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("z [mm]")
        ax.set_title(f"{phase.number}. {phase.shape}, {phase.t0:.1f}\u2013{phase.t1:.1f} s\n"
                     f"lap shown {t[a]:.1f}\u2013{t[b - 1]:.1f} s", fontsize=10.5, color=color,
                     fontweight="bold")
        ax.grid(color="0.92")
    return jobs


def build_figure(run: Run) -> Figure:
    """Draw a run: strip chart, parameter changes, confidences, one x-z panel per phase.

    The spatial axes carry `gid` "spatial:N" (N the phase number), and every impulse arrow is
    a FancyArrowPatch with gid "impulse:fK" (the key arrow has gid "arrow-key").
    """
    shapes = _families(run)
    declared = run.start.get("family_colors") or {}
    colors = {s: _shape_color(s, shapes, declared) for s in shapes}
    n = len(run.phases)
    per_row = min(n, PANELS_PER_ROW)
    rows = math.ceil(n / per_row)
    fig = Figure(figsize=(FIG_WIDTH, FIG_HEIGHT + SPATIAL_ROW_HEIGHT * (rows - 1)), dpi=DPI,
                 layout="constrained")
    FigureCanvasAgg(fig)
    param_rows = max(_param_marks(run)[1], default=0) + 1
    grid = fig.add_gridspec(3 + rows, 1, height_ratios=[3.0, 0.18 + 0.18 * param_rows, 2.3]
                            + [3.9] * rows)
    strip = fig.add_subplot(grid[0], gid="strip")
    params = fig.add_subplot(grid[1], sharex=strip, gid="params")
    confidence = fig.add_subplot(grid[2], sharex=strip, gid="confidence")
    for ax in (strip, params):
        ax.tick_params(labelbottom=False)
    spatial = []
    for row in range(rows):
        cells = grid[3 + row].subgridspec(1, per_row)
        for col in range(per_row):
            if row * per_row + col < n:
                number = row * per_row + col + 1
                spatial.append(fig.add_subplot(cells[col], gid=f"spatial:{number}"))
    _draw_strip(strip, run, colors)
    _draw_params(params, run, colors)
    _draw_confidence(confidence, run, colors)
    jobs = _draw_spatial(spatial, run, colors)
    fig.legend(handles=[
        Line2D([], [], color="black", lw=1.6, label="actual path, one lap"),
        Line2D([], [], color="0.45", lw=1.2, ls="--", label="reference path"),
        Line2D([], [], color=FORCE_COLOR, lw=2, marker=">", markevery=[1],
               label="impulse: mean force at its point of application"),
    ], loc="outside lower center", ncols=3, fontsize=9.5, frameon=False)
    start = run.start
    details = [f"seed {start['seed']}" if "seed" in start else "",
               f"backend {start['backend']}" if "backend" in start else "",
               f"period {run.period:g} s" if run.period else ""]
    visited = " \u2192 ".join(p.shape for p in run.phases)
    name = start.get("script") or f"Run {run.folder.resolve().name}"  # the script, if logged
    fig.suptitle(f"{name}: {visited}   "
                 + ", ".join(d for d in details if d), fontsize=13)
    fig.draw_without_rendering()  # the layout: now label sizes and places are known in pixels
    renderer = fig.canvas.get_renderer()
    for job in jobs:
        _place_labels(job, renderer)
    return fig


FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}  # the figure's format by extension
# Fixed metadata: the same run gives the same bytes (no date, no version in the file).
_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None},
             "pdf": {"CreationDate": None, "Producer": None, "Creator": None}}


class FigureFormatError(ValueError):
    """A figure file name whose extension is not one of FORMATS."""


def figure_format(path: Path) -> str:
    """The format a figure is written in, from its file's extension (PNG, PDF or SVG)."""
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise FigureFormatError(f"{path}: a figure is written as .png, .pdf or .svg, not "
                                f"{path.suffix or 'a file without an extension'}")
    return fmt


def draw_run(run_dir: Path | str, out: Path | str | None = None) -> Path:
    """Read a run folder and write its figure; returns the path written. The format follows
    the extension of `out` (PNG, PDF or SVG, FigureFormatError for any other).

    `out` defaults to `run_dir/figure.png`. Raises FileNotFoundError for a missing folder or
    file, RunFormatError for a malformed one, OSError if the figure cannot be written.
    """
    path = Path(out) if out is not None else Path(run_dir) / FIGURE_FILE
    fmt = figure_format(path)  # before the work of reading and drawing
    run = load_run(run_dir)
    if not path.parent.is_dir():
        raise FileNotFoundError(f"{path.parent}: no such folder for the figure")
    fig = build_figure(run)
    with rc_context({"svg.hashsalt": "nudge"}):  # SVG ids from a fixed salt, not a random one
        fig.savefig(path, format=fmt, dpi=DPI, metadata=_METADATA[fmt])
    return path
