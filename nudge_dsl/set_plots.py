"""Pictures of fuzzy sets: each feature's sets over its domain, in the unit the file uses.

What `near` or `very outward` means is easier seen than read from breakpoints: one figure per
feature, every set a filled curve with its name at its peak, its `very` hedge (the set
squared) dashed, the domain's ends and, on a circular feature, a note that the ends are one
point (sets that wrap show at both ends). Made with the Agg canvas directly, as `plots` does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from nudge.dsl import Feature
from nudge.dsl.fuzzy import HEDGES
from nudge.dsl.units import parse_unit

SAMPLES = 1201


def sets_figure(feature: Feature) -> Figure:
    """One feature's sets (numeric features with at least one set)."""
    lo, hi = feature.domain
    scale = parse_unit(feature.unit).scale
    xs = np.linspace(lo, hi, SAMPLES)
    shown = xs / scale
    figure = Figure(figsize=(7.0, 3.0), dpi=110, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    colors = [f"C{i % 10}" for i in range(len(feature.sets))]
    for color, fuzzy_set in zip(colors, feature.sets.values(), strict=True):
        mu = np.asarray(fuzzy_set.membership(xs), dtype=float)
        axes.fill_between(shown, mu, color=color, alpha=0.18, linewidth=0)
        axes.plot(shown, mu, color=color, linewidth=1.8, label=fuzzy_set.name)
        axes.plot(shown, mu ** HEDGES["very"], color=color, linewidth=0.9, linestyle="--")
        peak = int(np.argmax(mu))
        edge = "left" if peak < SAMPLES * 0.05 else "right" if peak > SAMPLES * 0.95 else None
        axes.annotate(fuzzy_set.name, (shown[peak], min(float(mu[peak]), 1.0)),
                      xytext=(0, 4), textcoords="offset points", ha=edge or "center",
                      fontsize=9, color=color, fontweight="bold")
    unit = feature.unit or "no unit"
    axes.set_xlim(shown[0], shown[-1])
    axes.set_ylim(0.0, 1.15)
    axes.set_xlabel(f"{feature.name} [{unit}]" + ("  (circular: the ends are one point)"
                                                  if feature.circular else ""))
    axes.set_ylabel("membership")
    title = feature.name + (f": {feature.doc}" if feature.doc else "")
    axes.set_title(title if len(title) <= 90 else title[:87] + "...", fontsize=10)
    axes.grid(True, alpha=0.3)
    handles, labels = axes.get_legend_handles_labels()
    if handles:
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], color="0.3", linestyle="--", linewidth=0.9))
        labels.append("very (squared)")
        axes.legend(handles, labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return figure


def draw_sets(features: list[Feature], out_dir: Path) -> list[Path]:
    """One PNG per feature with sets, `out_dir/<feature>.png`; the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for feature in features:
        if feature.categorical or not feature.sets:
            continue
        path = out_dir / f"{feature.name}.png"
        sets_figure(feature).savefig(path)
        written.append(path)
    return written
