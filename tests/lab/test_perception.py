"""The simulated operator population and the perception benchmark, on the kinematic backend.

The benchmark itself is not a test: these pin the behaviour on a few fixed seeds per gesture
(two performances of each, from the train split) and check the machinery (gesture files,
seeds, splits, workers, ablations, protocols, the replayable script of a trial)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from nudge.cli import main
from nudge.lab.gestures import GestureError, load_gestures, parse_gestures
from nudge.lab.perception import (
    Trial,
    gestures_of,
    make_setup,
    run_trial,
    run_trials,
    sample_params,
    summarise,
    went_right,
)
from nudge.rules import rules_dir
from nudge.runtime.paths import shipped_catalog
from nudge.sessions.script import load_script
from nudge.sessions.session import run_script

SETUP = make_setup()
GESTURES = gestures_of(SETUP)
PINNED = (0, 1)  # train performances pinned per gesture


def test_the_shipped_gesture_files_cover_every_family_and_parameter():
    catalog = shipped_catalog()
    assert {g.target_shape for g in GESTURES if g.kind == "shape"} == set(catalog.names())
    moved = {(name, way) for g in GESTURES for name, way in g.moves.items()}
    assert {(p, way) for p in catalog.parameters for way in (1, -1)} <= moved
    assert any(g.spec.stress for g in GESTURES)


@pytest.mark.parametrize("gesture", [g.name for g in GESTURES])
@pytest.mark.parametrize("index", PINNED)
def test_pinned_performances_reach_the_intent_and_nothing_else(gesture, index):
    outcome = run_trial(Trial("gesture", gesture, "train", index), SETUP)
    assert went_right(outcome), (gesture, index, outcome)
    assert 1 <= outcome.impulses <= 3
    assert outcome.changes >= 1


def test_a_trial_is_the_same_every_time_and_on_any_number_of_workers():
    trials = [Trial("gesture", "rectangle -> cross", "test", i) for i in range(3)]
    one = run_trials(trials, SETUP, workers=1)
    two = run_trials(trials, SETUP, workers=2)
    assert one == two
    assert len({json.dumps(o.style, sort_keys=True) for o in one}) == 3  # three operators


def test_train_and_test_draw_different_operators():
    trial = Trial("gesture", "rectangle -> cross", "train", 0)
    other = Trial("gesture", "rectangle -> cross", "test", 0)
    assert trial.rng(0).random() != other.rng(0).random()
    assert trial.rng(0).random() == trial.rng(0).random()
    assert trial.rng(0).random() != trial.rng(1).random()  # --seed moves the population


def test_sizes_leave_room_for_the_asked_move_and_fit_both_families():
    catalog = shipped_catalog()
    rng = np.random.default_rng(3)
    for _ in range(40):
        params = sample_params(catalog, "rectangle", {"width": 1}, rng, target="cross")
        assert params["width"] <= catalog.parameters["width"].bounds[1] - 0.02 + 1e-12
        assert params["thickness"] <= min(params["width"], params["height"]) / 2 + 1e-12


def test_without_reflexes_a_firm_push_along_a_side_changes_nothing_at_once():
    ablated = make_setup(mechanisms=["reflexes"])
    trial = Trial("gesture", "width up, push", "train", 0)
    with_reflexes = run_trial(trial, SETUP)
    without = run_trial(trial, ablated)
    assert with_reflexes.impulses == 1
    assert not without.success or without.impulses > 1


def test_an_agent_can_be_left_out_and_an_unknown_one_is_named(tmp_path):
    run_trial(Trial("gesture", "width up, pulls", "train", 0),
              make_setup(without=["confusion"]), keep=tmp_path)
    start = json.loads((tmp_path / "events.jsonl").read_text().splitlines()[0])
    assert "confusion" not in start["agents"] and "width" in start["agents"]
    with pytest.raises(ValueError, match="no agent 'nobody' to leave out"):
        gestures_of(make_setup(without=["nobody"]))


def test_a_resting_hand_is_logged_as_a_lean_and_changes_nothing(tmp_path):
    outcome = run_trial(Trial("lean", "lean", "test", 0), SETUP, keep=tmp_path)
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert outcome.fired >= 2 and outcome.changes == 0
    assert sum(e["kind"] == "lean" for e in events) >= 1
    assert not (tmp_path / "script.yaml").exists()  # no script profile describes a lean


def test_heavy_sensor_noise_makes_no_impulse():
    outcome = run_trial(Trial("noise", "noise", "train", 1), SETUP)
    assert outcome.changes == 0


def test_a_kept_trial_replays_with_nudge_sim_as_the_same_run(tmp_path):
    run_trial(Trial("gesture", "rectangle -> triangle", "test", 2), SETUP, keep=tmp_path)
    script = load_script(tmp_path / "script.yaml")
    replayed = run_script(script, backend="kinematic")
    kept = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    changes = [(e["t"], e["from"], e["to"]) for e in kept if e["kind"] == "shape"]
    assert changes and changes == [(e["t"], e["from"], e["to"])
                                   for e in replayed.events.of_kind("shape")]


def test_the_summary_counts_a_wrong_switch():
    outcome = run_trial(Trial("gesture", "rectangle -> cross", "train", 0), SETUP)
    outcome.wrong_shape, outcome.success = 1, False
    row = summarise([outcome], GESTURES)[0]
    assert row.wrong_shape == 1.0 and row.success == 0.0 and row.impulses is None


# ---- gesture files -------------------------------------------------------------------------

def _one(text: str) -> str:
    with pytest.raises(GestureError) as error:
        parse_gestures(text, "g.gestures.yaml", shipped_catalog())
    return str(error.value)


def test_a_misspelt_vertex_names_the_field_and_suggests():
    message = _one("gestures:\n  - name: x\n    from: rectangle\n    want: {shape: cross}\n"
                   "    places:\n      - {at: upper_rigth, push: in}\n")
    assert message.startswith("g.gestures.yaml: gestures.0.places.0.at:")
    assert "did you mean 'upper_right'" in message


def test_an_unknown_direction_word_is_refused_with_the_choices():
    message = _one("gestures:\n  - name: x\n    from: rectangle\n    want: {width: up}\n"
                   "    places:\n      - {segment: top, push: sideways}\n")
    assert "gestures.0.places.0.push" in message and "normal out" in message


def test_a_want_that_is_not_up_or_down_is_refused():
    message = _one("gestures:\n  - name: x\n    from: rectangle\n    want: {width: more}\n"
                   "    places:\n      - {segment: top, push: along}\n")
    assert "want.width: say 'up' or 'down'" in message


def test_segments_must_be_neighbours_and_families_known():
    assert "not next to each other" in _one(
        "gestures:\n  - name: x\n    from: cross\n    want: {thickness: up}\n"
        "    places:\n      - {segment: [c1, c5], push: normal out}\n")
    assert "unknown family 'rectangel'" in _one(
        "gestures:\n  - name: x\n    from: rectangel\n    want: {width: up}\n"
        "    places:\n      - {segment: top, push: along}\n")


def test_gesture_names_are_unique_in_a_folder(tmp_path):
    text = (rules_dir() / "diamond.gestures.yaml").read_text()
    (tmp_path / "a.gestures.yaml").write_text(text)
    (tmp_path / "b.gestures.yaml").write_text(text)
    with pytest.raises(GestureError, match="used twice"):
        load_gestures(tmp_path, shipped_catalog())


# ---- the command ----------------------------------------------------------------------------

def test_nudge_bench_perception_prints_the_table_and_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    code = main(["bench", "perception", "--gesture", "width down, push", "--trials", "2",
                 "--laps", "0", "--workers", "1", "--json", str(out)])
    text = capsys.readouterr().out
    assert code == 0
    assert "width down, push" in text and "perception on the test split" in text
    data = json.loads(out.read_text())
    rows = data["splits"]["test"]
    assert rows[0]["name"] == "width down, push" and rows[0]["trials"] == 2
    assert len(data["outcomes"]) == 2


def test_nudge_bench_refuses_bad_input_without_a_traceback(tmp_path, capsys):
    assert main(["bench", "perception", "--rules", str(tmp_path / "nowhere")]) == 2
    assert "no such folder" in capsys.readouterr().err
    assert main(["bench", "perception", "--variant", "nope"]) == 2
    assert "there are: paper" in capsys.readouterr().err
    bad = tmp_path / "rules"
    bad.mkdir()
    for path in Path(rules_dir()).glob("*.nudge"):
        (bad / path.name).write_text(path.read_text())
    (bad / "my.gestures.yaml").write_text("gestures:\n  - name: x\n    from: square\n"
                                          "    want: {width: up}\n    places:\n"
                                          "      - {segment: top, push: along}\n")
    assert main(["bench", "perception", "--rules", str(bad), "--trials", "1"]) == 1
    assert "gestures.0.from: unknown family 'square'" in capsys.readouterr().err
