"""Runs that talk while they run and read well afterwards: the progress line (on a real
pseudo-terminal), the figure's format by extension, trace.csv's floats, and the script's
labels carried to the events, `nudge explain` and the figure."""

from __future__ import annotations

import math
import os
import pty
import random
import re
import select
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nudge.cli import main
from nudge.sessions.plots import build_figure, load_run, read_trace
from nudge.sessions.recorder import TraceRecorder

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
NUDGE = [sys.executable, "-m", "nudge"]


def _on_a_terminal(args: list[str], cwd: Path) -> tuple[int, str, str]:
    """Run the command with stderr on a pseudo-terminal; (exit code, stdout, stderr)."""
    master, slave = pty.openpty()
    process = subprocess.Popen(NUDGE + args, cwd=cwd, stdout=subprocess.PIPE, stderr=slave,
                               env={**os.environ, "MUJOCO_GL": "egl"})
    os.close(slave)
    seen = b""
    while True:
        ready, _, _ = select.select([master], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(master, 4096)
            except OSError:  # the child closed its end
                break
            if not chunk:
                break
            seen += chunk
        elif process.poll() is not None:
            break
    out = process.stdout.read().decode()
    code = process.wait(timeout=120)
    os.close(master)
    return code, out, seen.decode(errors="replace")


def _long_script(tmp_path: Path, duration: int) -> Path:
    text = (EXAMPLES / "width.yaml").read_text(encoding="utf-8")
    path = tmp_path / "long.yaml"
    path.write_text(text.replace("duration: 24", f"duration: {duration}"), encoding="utf-8")
    return path


def test_a_long_run_on_a_terminal_shows_a_progress_line_and_clears_it(tmp_path: Path) -> None:
    script = _long_script(tmp_path, 400)  # a few seconds of wall time on the kinematic plant
    code, out, err = _on_a_terminal(["sim", str(script), "--backend", "kinematic"], tmp_path)
    assert code == 0, err
    assert "\r" in err and "s simulated" in err and "x real time" in err
    assert re.search(r"\r {40,}\r", err)  # cleared at the end, for what follows
    assert "s simulated" not in out  # stdout keeps only the summary
    code, out, err = _on_a_terminal(["sim", str(script), "--backend", "kinematic",
                                     "--progress", "--quiet"], tmp_path)
    assert code == 0 and "s simulated" not in err


def test_progress_is_off_on_a_pipe_and_changes_no_byte_of_the_run(tmp_path: Path, capsys
                                                                   ) -> None:
    script = str(EXAMPLES / "figure6.yaml")
    assert main(["sim", script, "--backend", "kinematic", "--out", str(tmp_path / "a"),
                 "--no-plot"]) == 0
    assert "s simulated" not in capsys.readouterr().err  # stderr is not a terminal here
    assert main(["sim", script, "--backend", "kinematic", "--out", str(tmp_path / "b"),
                 "--no-plot", "--progress"]) == 0
    assert "s simulated (" in capsys.readouterr().err
    for name in ("events.jsonl", "trace.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_trace_floats_are_floats_that_read_back_exactly() -> None:
    rng = random.Random(4)
    values = [0.0, 0, 1, -0.0, 0.342225, 1e-300, 10000.01, 123456.78, np.float64(0.1),
              *(rng.uniform(-1, 1) * 10 ** rng.randint(-8, 5) for _ in range(200))]
    rows = iter([[v] for v in values])
    recorder = TraceRecorder(("x",), lambda t: next(rows))
    for k in range(len(values)):
        recorder.tick(k * 0.01)
    cells = recorder.dumps().splitlines()[1:]
    assert cells[:4] == ["0.0", "0.0", "1.0", "-0.0"]
    for cell, value in zip(cells, values, strict=True):
        assert float(cell) == float(value) and ("." in cell or "e" in cell), cell
    steps = [round(k * 0.01 + 10_000, 6) for k in range(1, 300)]  # t after 10,000 s
    rows = iter([[t] for t in steps])
    recorder = TraceRecorder(("t",), lambda t: next(rows))
    for t in steps:
        recorder.tick(t)
    read = [float(c) for c in recorder.dumps().splitlines()[1:]]
    assert np.allclose(np.diff(read), 0.01, atol=1e-9) and len(set(read)) == len(read)


@pytest.fixture(scope="module")
def labelled_run(tmp_path_factory) -> Path:
    """A run whose script lists its impulses out of time order, each labelled: detection
    order and script order differ, so a label that followed detection would be wrong."""
    folder = tmp_path_factory.mktemp("labels")
    text = (EXAMPLES / "width.yaml").read_text(encoding="utf-8")
    lines = text.splitlines()
    first = next(i for i, line in enumerate(lines) if "label: f1" in line)
    lines[first:first + 3] = [lines[first + 2].replace("label: f3", "label: third"),
                              lines[first].replace("label: f1", "label: first"),
                              lines[first + 1].replace("label: f2", "label: second")]
    (folder / "width.yaml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert main(["sim", str(folder / "width.yaml"), "--backend", "kinematic", "--out",
                 str(folder / "run")]) == 0
    return folder / "run"


def test_script_labels_reach_the_events_explain_and_the_figure(labelled_run: Path,
                                                               capsys) -> None:
    run = load_run(labelled_run)
    assert [(i.index, i.label, i.script_impulse) for i in run.impulses] == [
        (1, "first", 2), (2, "second", 3), (3, "third", 1)]
    assert main(["explain", str(labelled_run), "--agent", "width"]) == 0
    text = capsys.readouterr().out
    assert "impulse 1 (first):" in text and "impulse 3 (third):" in text
    evaluations = [line.split()[0] for line in text.splitlines() if line.startswith("  ")
                   and not line.startswith("  features")]
    assert set(evaluations) == {"width"}
    assert main(["explain", str(labelled_run), "--agent", "widht"]) == 2
    assert "did you mean 'width'" in capsys.readouterr().err
    assert main(["explain", str(labelled_run), "--impulse", "third"]) == 0
    chosen = [line for line in capsys.readouterr().out.splitlines()
              if line.startswith("impulse ")]
    assert chosen and all(line.startswith("impulse 3 (third):") for line in chosen)
    assert main(["explain", str(labelled_run), "--impulse", "fourth"]) == 2
    assert "give a number or a name: 1, 2, 3, first, second, third" in capsys.readouterr().err
    figure = build_figure(run)
    gids = sorted(p.get_gid() for ax in figure.axes for p in ax.patches
                  if (p.get_gid() or "").startswith("impulse:"))
    assert gids == ["impulse:first", "impulse:second", "impulse:third"]


@pytest.mark.parametrize("suffix, magic", [(".pdf", b"%PDF"), (".svg", b"<?xml"),
                                           (".png", b"\x89PNG")])
def test_the_figure_format_follows_the_extension(labelled_run: Path, tmp_path: Path,
                                                 suffix: str, magic: bytes, capsys) -> None:
    out = tmp_path / f"figure{suffix.upper() if suffix == '.pdf' else suffix}"
    assert main(["plot", str(labelled_run), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(magic)
    again = tmp_path / f"again{suffix}"
    assert main(["plot", str(labelled_run), "--out", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()  # no date in the file: the same bytes


def test_an_unknown_figure_format_is_refused_before_drawing(labelled_run: Path,
                                                            tmp_path: Path, capsys) -> None:
    assert main(["plot", str(labelled_run), "--out", str(tmp_path / "f.jpg")]) == 2
    assert ".png, .pdf or .svg, not .jpg" in capsys.readouterr().err
    assert not (tmp_path / "f.jpg").exists()


def test_the_trace_of_a_run_reads_as_floats(labelled_run: Path) -> None:
    trace = read_trace(labelled_run / "trace.csv")
    assert all(trace[c].dtype == float for c in trace if c != "shape")
    cells = (labelled_run / "trace.csv").read_text().splitlines()[1].split(",")
    assert all(c == "" or "." in c or "e" in c or not c[0].isdigit() and c[0] != "-"
               for c in cells)
    assert math.isclose(trace["t"][1] - trace["t"][0], 0.01)
