"""What `nudge tune` leaves in its folder besides the study: the Pareto front as a table and
a plot, and the report that puts the chosen point's test figures beside the starting point's."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from optuna.trial import FrozenTrial

from . import perception
from .tuning import OBJECTIVES, UNITS, Score, score_of

GAP_ALLOWED = 2.0  # points of success between train and test before a warning


@dataclass
class Figures:
    """One rule set's figures: on the train runs it was tuned on, and on the test split."""

    train: Score
    test: Score | None = None
    test_rows: list[perception.Row] | None = None


def _row(score: Score, weights: Mapping[str, float]) -> str:
    return (f"{score.failures:6.1f} | {score.impulses:5.2f} | {score.wrong:5.1f} | "
            f"{score.unintended:6.2f} | {score.success:6.1f} | {score.cost(weights):6.1f}")


def pareto_table(front: Sequence[FrozenTrial], start: FrozenTrial, best: FrozenTrial,
                 weights: Mapping[str, float]) -> str:
    """The front as a Markdown table, cheapest first."""
    lines = ["| trial | failures % | impulses | wrong % | unintended per 100 laps | "
             "success % | cost | |", "|---:|---:|---:|---:|---:|---:|---:|:--|"]
    for trial in sorted(front, key=lambda t: (score_of(t).cost(weights), t.number)):
        mark = "chosen" if trial.number == best.number else (
            "start" if trial.number == start.number else "")
        lines.append(f"| {trial.number} | {_row(score_of(trial), weights)} | {mark} |")
    if all(t.number != start.number for t in front):
        lines.append(f"| {start.number} | {_row(score_of(start), weights)} | start (not on "
                     "the front) |")
    return "\n".join(lines)


def pareto_plot(trials: Sequence[FrozenTrial], front: Sequence[FrozenTrial],
                start: FrozenTrial, best: FrozenTrial, weights: Mapping[str, float],
                path: Path, title: str) -> None:
    """Two views of a four-objective front (failures against impulses, wrong switches
    against unintended changes) and the search's progress (each trial's weighted cost, and
    the least so far). Every trial in grey, the front in blue, the starting point a hollow
    red star, the chosen one a green star."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pairs = (("impulses", "failures"), ("unintended", "wrong"))
    labels = {"failures": "failures (% of gesture runs)",
              "impulses": "impulses to intent (mean over successes)",
              "wrong": "went wrong on the way (% of gesture runs)",
              "unintended": "unintended changes per 100 laps"}
    figure, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    on_front = {t.number for t in front}
    rest = [t for t in trials if t.number not in on_front]
    for axis, (x, y) in zip(axes, pairs, strict=False):
        def points(group, x=x, y=y):
            return ([getattr(score_of(t), x) for t in group],
                    [getattr(score_of(t), y) for t in group])

        axis.scatter(*points(rest), s=14, color="0.75", label="trial")
        axis.scatter(*points(front), s=22, color="tab:blue", label="Pareto front (all four)")
        axis.scatter(*points([best]), s=150, marker="*", color="tab:green",
                     label=f"chosen (trial {best.number})", zorder=5)
        axis.scatter(*points([start]), s=320, marker="*", facecolors="none",
                     edgecolors="tab:red", linewidths=1.5,
                     label=f"start (trial {start.number})", zorder=6)
        axis.set_xlabel(labels[x])
        axis.set_ylabel(labels[y])
        axis.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    costs = [score_of(t).cost(weights) for t in trials]
    numbers = [t.number for t in trials]
    least = [min(costs[: k + 1]) for k in range(len(costs))]
    axes[2].scatter(numbers, costs, s=12, color="0.6", label="trial")
    axes[2].step(numbers, least, where="post", color="tab:green", label="least so far")
    axes[2].set_xlabel("trial")
    axes[2].set_ylabel("weighted cost on train (lower is better)")
    axes[2].grid(alpha=0.3)
    axes[2].legend(loc="upper right", fontsize=8)
    figure.suptitle(title + " (the front is over all four objectives, so in one view a point "
                    "of it may look beaten)", fontsize=10)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def moved_numbers(start: FrozenTrial, best: FrozenTrial, ranges: Mapping[str, list[float]]
                  ) -> list[tuple[str, float, float, list[float]]]:
    was, now = start.user_attrs["values"], best.user_attrs["values"]
    return [(label, was[label], now[label], ranges[label]) for label in now
            if now[label] != was[label]]


def report_markdown(*, rules: str, plan: dict, trials: int, front: int, start: FrozenTrial,
                    best: FrozenTrial, figures: Mapping[str, Figures],
                    moved: Sequence[tuple[str, float, float, list[float]]],
                    units: Mapping[str, str], weights: Mapping[str, float], test_plan: str | None,
                    warning: str | None) -> str:
    lines = [f"# nudge tune: {rules}", "",
             f"{trials} trials completed; {front} on the Pareto front. Each trial measured "
             f"{plan['per_gesture']} performance(s) of every gesture"
             + (f" ({plan['per_focus']} of those matching {', '.join(plan['focus'])})"
                if plan.get("focus") else "")
             + f" and {plan['laps']} laps of each disturbance protocol from the train split "
             f"({plan['backend']} backend, seed {plan['seed']}).", "",
             f"Chosen: trial {best.number}, the least weighted cost on train "
             f"(weights {', '.join(f'{k} {v:g}' for k, v in weights.items())}; impulses "
             "counted beyond the first). The starting point is trial "
             f"{start.number}, the rules the study started from.", "",
             "| figure | start, train | chosen, train | start, test | chosen, test |",
             "|---|---:|---:|---:|---:|"]
    names = [*OBJECTIVES, "success"]
    for name in names:
        unit = {"impulses": "mean to intent"}.get(name, UNITS.get(name, "%"))
        cells = []
        shown = "went right" if name == "success" else name
        for who in ("start", "chosen"):
            unmeasured = name == "unintended" and not plan["laps"]
            cells.append("not measured" if unmeasured else
                         _cell(getattr(figures[who].train, name)))
        for who in ("start", "chosen"):
            test = figures[who].test
            cells.append(_cell(getattr(test, name)) if test is not None else "not read")
        lines.append(f"| {shown} ({unit}) | " + " | ".join(cells) + " |")
    lines += ["", "Failures and wrong count gesture runs (wrong: a shape not asked for, a "
              "parameter moved that was not asked for, or a change undone on the way); went "
              "right is the share of runs that reached the intent with nothing wrong, taken "
              "gesture by gesture and averaged, so that train and test compare however often "
              "each gesture was performed.", "",
              test_plan or "The test split was not read (the run was interrupted, or "
              "--test-trials was 0).", ""]
    if warning:
        lines += [f"**Warning:** {warning}", ""]
    lines += ["## Numbers that moved", ""]
    if moved:
        edges = sum(bool(_edge(now, low, high)) for _, _, now, (low, high) in moved)
        if edges:
            lines += [f"{edges} of them ended at an end of their range: the search may have "
                      "wanted to go further. Widen those ranges where a wider one still makes "
                      "sense, and resume or start again.", ""]
        lines += ["| number | start | chosen | range | |", "|---|---:|---:|---|---|"]
        lines += [f"| `{label}` | {was:g} | {now:g} | [{low:g}, {high:g}]"
                  f"{' ' + units[label] if units.get(label) else ''} | "
                  f"{_edge(now, low, high)} |" for label, was, now, (low, high) in moved]
    else:
        lines.append("None: the rules as given are the chosen point.")
    for who in ("start", "chosen"):
        rows = figures[who].test_rows
        if rows:
            lines += ["", f"## Test split, {who}", "", "```",
                      perception.render_table(rows, title=f"{who} point on the test split"),
                      "```"]
    return "\n".join(lines) + "\n"


def _edge(value: float, low: float, high: float) -> str:
    """Whether a tuned value ended within 2 % of the width of its range from one end."""
    margin = 0.02 * (high - low)
    if value <= low + margin:
        return "at the low end"
    if value >= high - margin:
        return "at the high end"
    return ""


def _cell(value: float) -> str:
    return f"{value:.2f}" if abs(value) < 10 else f"{value:.1f}"


def report_json(path: Path, **data) -> None:
    def plain(value):
        if isinstance(value, Score):
            return asdict(value)
        if isinstance(value, Figures):
            return {"train": plain(value.train), "test": plain(value.test),
                    "test_rows": perception.rows_json(value.test_rows) if value.test_rows
                    else None}
        if isinstance(value, dict):
            return {k: plain(v) for k, v in value.items()}
        if isinstance(value, (list, tuple)):
            return [plain(v) for v in value]
        return value

    path.write_text(json.dumps(plain(data), indent=1) + "\n", encoding="utf-8")


def gap_warning(train: Score, test: Score | None) -> str | None:
    if test is None:
        return None
    gap = train.success - test.success
    if abs(gap) <= GAP_ALLOWED:
        return None
    said = (f"success differs between train ({train.success:.1f} %) and test "
            f"({test.success:.1f} %) by {gap:+.1f} points, more than the {GAP_ALLOWED:g} "
            "allowed: ")
    if gap > 0:
        return said + ("the tuned numbers fit the train operators better than operators in "
                       "general. Measure each trial on more runs (--per-gesture, --laps), or "
                       "narrow the tune ranges.")
    return said + ("the train runs were harder than the test's, so the train figures, and the "
                   "choice made on them, rest on too few runs. Measure each trial on more runs "
                   "(--per-gesture, --per-focus, --laps).")
