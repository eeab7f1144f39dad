"""Make the operator's guide's examples: one performance of each shipped gesture, as a script.

For every gesture of the shipped gesture files, the first performance of the test split
that went right is kept as an impulse script, `examples/gestures/<name>.yaml`, and replayed
with `nudge sim` (kinematic backend) to draw `docs/gestures/<name>.png`. docs/gestures.md
shows the figures; anyone can replay a script to see the same run.

Run:  python benches/gesture_gallery.py [--max-tries 8]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from nudge.cli import main as nudge
from nudge.lab.perception import Trial, gestures_of, make_setup, run_trial, trial_name, went_right

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "examples" / "gestures"
FIGURES = ROOT / "docs" / "gestures"


def slug(name: str) -> str:
    return trial_name(Trial("gesture", name, "test", 0)).split(".")[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-tries", type=int, default=8,
                        help="test performances to try per gesture")
    args = parser.parse_args()
    setup = make_setup()
    SCRIPTS.mkdir(parents=True, exist_ok=True)
    FIGURES.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        for gesture in gestures_of(setup):
            for index in range(args.max_tries):
                keep = Path(scratch) / f"{slug(gesture.name)}.{index}"
                if went_right(run_trial(Trial("gesture", gesture.name, "test", index), setup,
                                        keep=keep)):
                    break
            else:
                print(f"{gesture.name}: no clean performance in {args.max_tries} tries")
                continue
            script = SCRIPTS / f"{slug(gesture.name)}.yaml"
            shutil.copyfile(keep / "script.yaml", script)
            run = Path(scratch) / slug(gesture.name)
            assert nudge(["sim", str(script), "--out", str(run)]) == 0
            shutil.copyfile(run / "figure.png", FIGURES / f"{slug(gesture.name)}.png")
            print(f"{gesture.name}: test performance {index} -> {script.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
