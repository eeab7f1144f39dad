"""`nudge plot-sets`: every feature's sets drawn over its domain, in the file's unit."""

from __future__ import annotations

import numpy as np

from nudge.cli import main
from nudge.dsl import check_paths
from nudge.dsl.set_plots import sets_figure
from nudge.rules import rules_dir


def test_every_feature_with_sets_gets_a_png(tmp_path, capsys):
    assert main(["plot-sets", str(rules_dir() / "features.nudge"), "--out",
                 str(tmp_path)]) == 0
    program = check_paths([rules_dir()], warnings=False).program
    wanted = {f.name for f in program.features.values() if f.sets and not f.categorical
              and f.decl.span.path.name == "features.nudge"}
    written = {p.stem for p in tmp_path.glob("*.png")}
    assert written == wanted
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in tmp_path.glob("*.png"))
    assert len(capsys.readouterr().out.splitlines()) == len(wanted)


def test_a_circular_feature_is_drawn_in_degrees_with_its_wrapped_sets():
    program = check_paths([rules_dir()], warnings=False).program
    figure = sets_figure(program.features["radial_angle"])
    axes = figure.axes[0]
    assert axes.get_xlim() == (-180.0, 180.0)  # deg, as the file writes it, not rad
    assert "[deg]" in axes.get_xlabel() and "circular" in axes.get_xlabel()
    inward = next(line for line in axes.get_lines() if line.get_label() == "inward")
    y = np.asarray(inward.get_ydata())
    assert y[0] == 1.0 and y[-1] == 1.0  # centred on 180 deg: whole at both ends
    very = axes.get_lines()[axes.get_lines().index(inward) + 1]
    assert np.allclose(np.asarray(very.get_ydata()), y ** 2)


def test_a_file_with_errors_is_refused_with_its_diagnostics(tmp_path, capsys):
    bad = tmp_path / "bad.nudge"
    bad.write_text("feature f in [0, 1] {\n    low = left_shoulder(0.4, 0.2)\n}\n")
    assert main(["plot-sets", str(bad), "--out", str(tmp_path / "out")]) == 1
    assert "E104" in capsys.readouterr().err


def test_a_file_with_no_sets_to_draw_says_so(tmp_path, capsys):
    assert main(["plot-sets", str(rules_dir() / "width.nudge"), "--out",
                 str(tmp_path / "out")]) == 1
    assert "no fuzzy sets to draw" in capsys.readouterr().err
    assert not list((tmp_path / "out").glob("*.png")) if (tmp_path / "out").exists() else True
