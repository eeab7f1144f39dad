"""The run figure (`nudge.sessions.plots`) and `nudge plot`, on synthetic run folders.

The folders are made by plain geometry here, in the format `nudge sim --out DIR` writes, so
these tests need neither the physics nor the agents.
"""

from __future__ import annotations

import json
import struct
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from matplotlib.patches import FancyArrowPatch

from nudge.cli import main
from nudge.sessions.plots import (
    RunFormatError,
    build_figure,
    draw_run,
    lap_window,
    load_run,
    read_events,
    read_trace,
)

PERIOD = 8.0  # [s] lap time
STIFFNESS = 800.0  # [N/m] how far a push moves the synthetic arm off its reference
SHAPE_AGENTS = ("rectangle", "triangle", "cross", "pick")
PARAM_AGENTS = ("width", "height", "thick")


def corners(shape: str, w: float, h: float, thickness: float) -> np.ndarray:
    """Corners in travel order, counter-clockwise from the first (docs/trajectories.md)."""
    a = thickness / 2
    table = {
        "rectangle": [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)],
        "triangle": [(-w / 2, -h / 2), (w / 2, -h / 2), (-w / 2, h / 2)],
        "cross": [(-a, -h / 2), (a, -h / 2), (a, -a), (w / 2, -a), (w / 2, a), (a, a),
                  (a, h / 2), (-a, h / 2), (-a, a), (-w / 2, a), (-w / 2, -a), (-a, -a)],
        "pick": [(-w / 2, -h / 2), (-w / 2, h / 2), (w / 2, h / 2), (w / 2, -h / 2),
                 (w / 2, h / 2), (-w / 2, h / 2)],  # out and back, traced as one loop
    }
    return np.array(table[shape], dtype=float)


def lap_point(points: np.ndarray, u: float) -> np.ndarray:
    """The point at fraction u of the closed polyline's length, at constant speed."""
    ends = np.roll(points, -1, axis=0)
    lengths = np.linalg.norm(ends - points, axis=1)
    s = (u % 1.0) * lengths.sum()
    for p, q, length in zip(points, ends, lengths, strict=True):
        if s <= length:
            return p + (q - p) * (s / length)
        s -= length
    return points[0]


def write_run(folder: Path, *, phases: Sequence[tuple[str, float]], duration: float,
              impulses: Sequence[tuple[float, float, tuple[float, float], dict]] = (),
              params: Sequence[tuple[float, str, float, str, bool]] = (),
              start_confidence: dict | None = None, rate: float = 100.0,
              seed: int = 0) -> Path:
    """Write events.jsonl and trace.csv of a synthetic run.

    phases: (shape, start time [s]); impulses: (t_start [s], duration [s], mean force (fx, fz)
    [N], {agent: confidence step at the impulse's end}); params: (t [s], name, new value [m],
    agent, reflex).
    """
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    values = {"width": 0.30, "height": 0.20, "thickness": 0.06}
    first = dict(values)
    t = np.arange(0.0, duration + 1e-9, 1.0 / rate)
    agents = SHAPE_AGENTS + PARAM_AGENTS
    confidence = {a: 0.0 for a in agents} | (start_confidence or {})
    pending_params = sorted(params)
    points = {}  # impulse number -> where the tool was at the impulse's middle [m]
    rows = []
    events: list[dict] = []
    decay = 0.5 ** (1.0 / rate / 12.0)  # 12 s half-life
    for ti in t:
        shape, t_phase = [p for p in phases if p[1] <= ti + 1e-12][-1]
        while pending_params and pending_params[0][0] <= ti:
            tp, name, to, agent, reflex = pending_params.pop(0)
            events.append({"t": tp, "kind": "param", "name": name, "from": values[name],
                           "to": to, "agent": agent, "reflex": reflex})
            values[name] = to
        path = corners(shape, values["width"], values["height"], values["thickness"])
        ref = lap_point(path, (ti - t_phase) / PERIOD)
        force = rng.normal(0.0, 0.15, 2)
        for t0, length, mean, steps in impulses:
            if t0 <= ti <= t0 + length:
                force += np.array(mean) * np.pi / 2 * np.sin(np.pi * (ti - t0) / length)
            if abs(ti - (t0 + length)) < 0.5 / rate:
                for agent, step in steps.items():
                    confidence[agent] += step
        for agent in agents:
            low = -1.0 if agent == "thick" else 0.0
            confidence[agent] = float(np.clip(confidence[agent] * decay, low, 1.0))
        shapes = sorted((confidence[a] for a in SHAPE_AGENTS), reverse=True)
        actual = lap_point(path, (ti - t_phase - 0.04) / PERIOD) + force / STIFFNESS
        for index, (t0, length, _, _) in enumerate(impulses, start=1):
            if index not in points and ti >= t0 + length / 2:
                points[index] = [float(v) for v in actual]
        rows.append([ti, *actual, *ref, *force, shape, values["width"], values["height"],
                     values["thickness"], *(confidence[a] for a in agents),
                     min(1.0, 1.2 * shapes[1]), shapes[1]])
    header = ["t", "x", "z", "x_ref", "z_ref", "fx", "fz", "shape", "width", "height",
              "thickness", *(f"confidence.{a}" for a in agents), "confidence.confusion",
              "runner_up"]
    lines = [",".join(header)]
    for row in rows:
        lines.append(",".join(v if isinstance(v, str) else f"{v:.6g}" for v in row))
    (folder / "trace.csv").write_text("\n".join(lines) + "\n")
    for index, (t0, length, mean, _) in enumerate(impulses, start=1):
        events.append({"t": t0 + length, "kind": "impulse", "index": index, "t_start": t0,
                       "point": points[index], "force": list(mean),
                       "magnitude": float(np.hypot(*mean) * np.pi / 2), "duration": length,
                       "features": {"corner_distance": 0.05}})
        events.append({"t": t0 + length, "kind": "evaluation", "impulse": index,
                       "agent": "rectangle", "fired": [["corner_out", 0.9]], "delta": 0.2,
                       "before": 0.1, "after": 0.3})
    for (before, _), (after, t_change) in zip(phases, phases[1:], strict=False):
        events.append({"t": t_change, "kind": "shape", "from": before, "to": after})
    events.append({"t": 1.0, "kind": "agent_fault", "agent": "cross", "error": "boom"})
    events.sort(key=lambda e: e["t"])
    events.insert(0, {"t": 0.0, "kind": "start", "shape": phases[0][0], "params": first,
                      "period": PERIOD, "seed": seed, "backend": "synthetic",
                      "parameter_units": {"width": "cm", "height": "cm", "thickness": "cm"},
                      "families": list(SHAPE_AGENTS),
                      "agent_kinds": {**{a: "shape" for a in SHAPE_AGENTS},
                                      "width": "parameter", "height": "parameter",
                                      "thick": "signed", "confusion": "sensor"}})
    events.append({"t": float(t[-1]), "kind": "end", "shape": phases[-1][0], "params": values})
    (folder / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events))
    return folder


def triangle_then_rectangle(folder: Path) -> Path:
    """One triangle lap, pulled out on the hypotenuse twice, then a rectangle lap."""
    return write_run(
        folder, phases=[("triangle", 0.0), ("rectangle", 8.0)], duration=16.0,
        impulses=[(4.6, 0.3, (9.0, 7.0), {"rectangle": 0.3}),
                  (5.6, 0.3, (10.0, 8.0), {"rectangle": 0.3}),
                  (10.2, 0.3, (12.0, 0.0), {"width": 0.6, "thick": -0.3})],
        params=[(10.5, "width", 0.33, "width", False)],
        start_confidence={"triangle": 0.6, "rectangle": 0.1})


@pytest.fixture(scope="module")
def shared_run(tmp_path_factory) -> Path:
    """The triangle-then-rectangle run, for tests that only read it."""
    return triangle_then_rectangle(tmp_path_factory.mktemp("shared") / "run")


@pytest.fixture(scope="module")
def figure(shared_run):
    """Its figure, drawn once; tests only inspect it."""
    return build_figure(load_run(shared_run))


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def impulse_arrows(ax) -> list[FancyArrowPatch]:
    return [p for p in ax.patches
            if isinstance(p, FancyArrowPatch) and (p.get_gid() or "").startswith("impulse:")]


def spatial_axes(fig) -> list:
    return [ax for ax in fig.axes if (ax.get_gid() or "").startswith("spatial:")]


# ---- the figure -------------------------------------------------------------------------------

def test_draw_run_writes_a_png_of_12_by_10_inches_at_100_dpi(tmp_path):
    folder = triangle_then_rectangle(tmp_path / "run")
    path = draw_run(folder)
    assert path == folder / "figure.png"
    assert png_size(path) == (1200, 1000)


def test_draw_run_writes_where_asked(tmp_path):
    folder = triangle_then_rectangle(tmp_path / "run")
    out = tmp_path / "elsewhere.png"
    assert draw_run(folder, out) == out
    assert png_size(out) == (1200, 1000)
    assert not (folder / "figure.png").exists()


def test_one_spatial_panel_per_phase_titled_with_shape_and_time_span(figure):
    fig = figure
    panels = spatial_axes(fig)
    assert [ax.get_gid() for ax in panels] == ["spatial:1", "spatial:2"]
    assert panels[0].get_title().startswith("1. triangle, 0.0\u20138.0 s")
    assert panels[1].get_title().startswith("2. rectangle, 8.0\u201316.0 s")
    assert all(ax.get_aspect() == 1.0 for ax in panels)
    assert panels[0].get_xlabel() == "x [mm]" and panels[0].get_ylabel() == "z [mm]"


def test_each_impulse_is_one_arrow_in_its_phase_panel_from_its_point(shared_run, figure):
    run, fig = load_run(shared_run), figure
    first, second = spatial_axes(fig)
    assert [a.get_gid() for a in impulse_arrows(first)] == ["impulse:f1", "impulse:f2"]
    assert [a.get_gid() for a in impulse_arrows(second)] == ["impulse:f3"]
    [f3] = impulse_arrows(second)
    tail, tip = f3._posA_posB  # data coordinates [mm]
    assert tail == pytest.approx(np.array(run.impulses[2].point) * 1e3)
    assert tip[1] == pytest.approx(tail[1])  # f3 is horizontal
    assert tip[0] > tail[0]


def test_arrows_share_one_scale_stated_by_a_key_in_every_panel(shared_run, figure):
    run, fig = load_run(shared_run), figure
    scales = []
    for ax in spatial_axes(fig):
        keys = [p for p in ax.patches if p.get_gid() == "arrow-key"]
        assert len(keys) == 1
        assert any(t.get_text().endswith(" N") for t in ax.texts)
        for arrow in impulse_arrows(ax):
            (x0, z0), (x1, z1) = arrow._posA_posB
            imp = run.impulses[int(arrow.get_gid()[len("impulse:f"):]) - 1]
            scales.append(np.hypot(x1 - x0, z1 - z0) / np.hypot(*imp.force))
    assert np.ptp(scales) == pytest.approx(0.0, abs=1e-9)
    limits = {(ax.get_xlim(), ax.get_ylim()) for ax in spatial_axes(fig)}
    assert len(limits) == 1


def test_impulse_labels_in_the_panels_overlap_no_other_label_or_arrow(figure):
    fig = figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in spatial_axes(fig):
        labels = [t for t in ax.texts if (t.get_gid() or "").startswith("impulse-label:")]
        assert len(labels) == len(impulse_arrows(ax))
        boxes = [t.get_window_extent(renderer) for t in labels]
        for i, box in enumerate(boxes):
            assert ax.get_window_extent(renderer).contains(box.x0, box.y0)
            assert not any(box.overlaps(other) for other in boxes[i + 1:])
            for arrow in impulse_arrows(ax):
                tail, tip = ax.transData.transform(np.array(arrow._posA_posB))
                along = tail + np.linspace(0.0, 1.0, 20)[:, None] * (tip - tail)
                assert not any(box.contains(*q) for q in along)


def test_the_module_draws_without_the_physics_or_the_runtime():
    code = ("import sys, nudge.sessions.plots; "
            "bad = [m for m in ('mujoco', 'pinocchio', 'nudge.runtime', 'matplotlib.pyplot') "
            "if m in sys.modules]; print(bad); sys.exit(bool(bad))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_an_impulse_that_ends_with_the_change_it_caused_is_drawn_before_it(tmp_path):
    folder = write_run(tmp_path / "run", phases=[("triangle", 0.0), ("rectangle", 8.0)],
                       duration=10.0, impulses=[(7.7, 0.3, (8.0, 8.0), {"rectangle": 0.5})])
    first, second = spatial_axes(build_figure(load_run(folder)))
    assert len(impulse_arrows(first)) == 1 and impulse_arrows(second) == []


def test_strip_chart_labels_impulses_shape_changes_and_param_changes(figure):
    fig = figure
    by_gid = {ax.get_gid(): ax for ax in fig.axes if ax.get_gid()}
    strip_texts = [t.get_text().strip() for t in by_gid["strip"].texts]
    assert ["f1", "f2", "f3"] == [t for t in strip_texts if t.startswith("f")]
    assert "triangle" in strip_texts and "\u2192 rectangle" in strip_texts
    assert [t.get_text().strip() for t in by_gid["params"].texts] == ["width +3 cm"]
    assert by_gid["strip"].get_ylabel() == "position [mm]"


def test_every_agent_has_a_confidence_line_and_the_legend_is_outside(figure):
    fig = figure
    ax = next(a for a in fig.axes if a.get_gid() == "confidence")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["rectangle (shape)", "triangle (shape)", "cross (shape)", "pick (shape)",
                      "width (parameter)", "height (parameter)", "thick (signed parameter)",
                      "confusion (sensor)"]
    assert ax.get_ylim()[0] < -1.0  # room for the signed agent
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 > ax.get_window_extent().x1


def test_a_run_without_shape_changes_or_impulses_still_draws(tmp_path):
    folder = write_run(tmp_path / "run", phases=[("cross", 0.0)], duration=3.0)
    fig = build_figure(load_run(folder))
    [panel] = spatial_axes(fig)
    assert impulse_arrows(panel) == []
    by_gid = {ax.get_gid(): ax for ax in fig.axes if ax.get_gid()}
    assert [t.get_text() for t in by_gid["params"].texts] == ["no parameter changes"]


def test_five_phases_wrap_into_a_second_row_of_panels(tmp_path):
    shapes = ["triangle", "rectangle", "cross", "pick", "triangle"]
    folder = write_run(tmp_path / "run", phases=[(s, 4.0 * i) for i, s in enumerate(shapes)],
                       duration=20.0, rate=50.0)
    fig = build_figure(load_run(folder))
    assert len(spatial_axes(fig)) == 5
    assert fig.get_size_inches()[0] == 12.0 and fig.get_size_inches()[1] > 10.0


# ---- laps -------------------------------------------------------------------------------------

def test_the_lap_shown_is_the_last_full_period_of_the_phase(tmp_path):
    folder = write_run(tmp_path / "run", phases=[("rectangle", 0.0), ("triangle", 20.0)],
                       duration=24.0)
    run = load_run(folder)
    t = run.trace["t"]
    ref = np.column_stack([run.trace["x_ref"], run.trace["z_ref"]])
    i0, i1 = lap_window(t, ref, run.phases[0], run.period)
    assert t[i1 - 1] == pytest.approx(19.99)
    assert t[i1 - 1] - t[i0] == pytest.approx(PERIOD, abs=0.02)
    i0, i1 = lap_window(t, ref, run.phases[1], run.period)  # shorter than a period: all of it
    assert (t[i0], t[i1 - 1]) == (pytest.approx(20.0), pytest.approx(24.0))


# ---- reading ----------------------------------------------------------------------------------

def test_read_trace_gives_arrays_by_column_name(shared_run):
    trace = read_trace(shared_run / "trace.csv")
    assert trace["t"].dtype == float and len(trace["t"]) == 1601
    assert trace["shape"][0] == "triangle" and trace["shape"][-1] == "rectangle"
    assert trace["confidence.thick"].min() < 0
    assert set(trace) >= {"x_ref", "fz", "confidence.confusion", "runner_up"}


def test_read_events_keeps_every_kind_in_order(shared_run):
    events = read_events(shared_run / "events.jsonl")
    assert events[0]["kind"] == "start" and events[-1]["kind"] == "end"
    assert {"agent_fault", "evaluation", "impulse", "shape", "param"} <= {
        e["kind"] for e in events}


def test_a_bad_json_line_is_reported_with_file_and_line(tmp_path):
    folder = triangle_then_rectangle(tmp_path / "run")
    lines = (folder / "events.jsonl").read_text().splitlines()
    lines[2] = '{"t": 1.0, "kind": '
    (folder / "events.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(RunFormatError, match=r"events\.jsonl:3: not valid JSON") as caught:
        read_events(folder / "events.jsonl")
    assert caught.value.line == 3


def test_an_impulse_without_a_force_is_malformed(tmp_path):
    path = tmp_path / "events.jsonl"
    path.write_text('{"t": 0, "kind": "start", "shape": "triangle"}\n'
                    '{"t": 1, "kind": "impulse", "index": 1, "point": [0, 0]}\n')
    with pytest.raises(RunFormatError, match=r":2: impulse event lacks 'force'"):
        read_events(path)


def test_a_bad_trace_cell_is_reported_with_line_and_column(tmp_path):
    path = tmp_path / "trace.csv"
    path.write_text("t,x,z,x_ref,z_ref,fx,fz,shape,confidence.width\n"
                    "0.00,0,0,0,0,0,0,triangle,0.1\n"
                    "0.01,0,0,0,0,0,0,triangle,oops\n")
    with pytest.raises(RunFormatError, match=r"trace\.csv:3: column 'confidence.width': "
                                             r"'oops' is not a number"):
        read_trace(path)


def test_a_trace_without_a_required_column_names_it(tmp_path):
    path = tmp_path / "trace.csv"
    path.write_text("t,x,z,fx,fz\n0,0,0,0,0\n")
    with pytest.raises(RunFormatError, match=r"trace\.csv:1: header lacks column x_ref, z_ref"):
        read_trace(path)


# ---- nudge plot -------------------------------------------------------------------------------

def test_nudge_plot_prints_the_path_it_wrote(shared_run, tmp_path, capsys):
    folder = shared_run
    out = tmp_path / "f.png"
    assert main(["plot", str(folder), "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    assert png_size(out) == (1200, 1000)


def test_nudge_plot_of_a_missing_folder_exits_2_without_traceback(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nudge plot: ") and "nowhere" in err and "no such run folder" in err
    assert "Traceback" not in err


def test_nudge_plot_of_a_folder_without_its_trace_exits_2(tmp_path, capsys):
    folder = triangle_then_rectangle(tmp_path / "run")
    (folder / "trace.csv").unlink()
    assert main(["plot", str(folder)]) == 2
    assert "trace.csv: missing" in capsys.readouterr().err


def test_nudge_plot_of_a_malformed_line_exits_1_naming_file_and_line(tmp_path, capsys):
    folder = triangle_then_rectangle(tmp_path / "run")
    with (folder / "events.jsonl").open("a") as stream:
        stream.write("not json\n")
    n = len((folder / "events.jsonl").read_text().splitlines())
    assert main(["plot", str(folder)]) == 1
    err = capsys.readouterr().err
    assert f"events.jsonl:{n}: not valid JSON" in err
    assert "Traceback" not in err


def test_nudge_plot_to_a_missing_folder_exits_2_before_drawing(shared_run, tmp_path, capsys):
    assert main(["plot", str(shared_run), "--out", str(tmp_path / "no" / "f.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nudge plot: ") and "no such folder for the figure" in err


def test_the_title_names_the_script_that_was_run(tmp_path):
    """`nudge sim` and `nudge live` log the script's name; the figure's title uses it."""
    script = tmp_path / "my pulls.yaml"
    script.write_text("start: {shape: rectangle}\nduration: 2\nbackend: kinematic\n")
    out = tmp_path / "run-folder"
    assert main(["sim", str(script), "--out", str(out), "--no-plot"]) == 0
    title = build_figure(load_run(out))._suptitle.get_text()
    assert title.startswith(f"{script}:")
    assert "run-folder" not in title
