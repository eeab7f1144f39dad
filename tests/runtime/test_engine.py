"""The embedding API: the engine on the caller's clock, its plane frame, the driver."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from nudge.runtime.engine import Engine
from nudge.runtime.plane import PlaneFrame
from nudge.runtime.realtime import RealTimeDriver, Sample

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_the_documented_example_drives_the_engine_to_a_new_shape():
    """docs/examples/embed.py: a 1 kHz synthetic stream, two pulls, the rectangle."""
    done = subprocess.run([sys.executable, str(DOCS / "examples" / "embed.py")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "shape: rectangle" in done.stdout
    assert done.stdout.strip().splitlines()[-1].startswith("after 14 s: rectangle")


def test_the_reference_is_given_in_the_callers_world_frame():
    frame = PlaneFrame((1.0, 2.0, 3.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    engine = Engine(start="rectangle", period=8.0, frame=frame)
    for k in range(501):  # half a second at 1 kHz, the tool held at the plane's origin
        step = engine.step(k / 1000, position=(1.0, 2.0, 3.0), velocity=(0.0, 0.0, 0.0),
                           force=(0.0, 0.0, 0.0))
    p, v = step.reference.position, step.reference.velocity
    assert p[2] == pytest.approx(3.0) and v[2] == pytest.approx(0.0)  # in the plane z = 3
    x, z = frame.point_to_plane(p)
    assert max(abs(x), abs(z)) == pytest.approx(0.15, abs=0.06)  # on the 0.30 x 0.20 lap
    assert step.shape == "rectangle" and step.params["width"] == pytest.approx(0.3)
    assert step.events == ()  # nothing decided (nor any sensor fault) in the last step


def test_bad_samples_and_frames_are_refused():
    engine = Engine(start="rectangle")
    engine.step(1.0, position=(0.5, 0.0, 0.65), velocity=(0, 0, 0))
    with pytest.raises(ValueError, match="goes back"):
        engine.step(0.5, position=(0.5, 0.0, 0.65), velocity=(0, 0, 0))
    with pytest.raises(ValueError, match="unit vector"):
        PlaneFrame(x_axis=(0.0, 2.0, 0.0))
    with pytest.raises(ValueError, match="orthogonal"):
        PlaneFrame(x_axis=(0.0, 1.0, 0.0), z_axis=(0.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="unknown family"):
        Engine(start="hexagon")


class FakeClock:
    """A wall clock that moves only when slept on, or by a tick's cost."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


def test_the_driver_keeps_its_rate_and_skips_ahead_after_an_overrun():
    clock = FakeClock()
    engine = Engine(start="rectangle")
    times = []

    def write(step) -> None:
        times.append(step.t)
        clock.now += 0.0002 if len(times) != 50 else 0.0105  # the 50th tick takes 10.5 ms

    driver = RealTimeDriver(engine, lambda: Sample((0.5, 0.0, 0.65), (0.0, 0.0, 0.0),
                                                   (0.0, 0.0, 0.0)),
                            write, rate=1000.0, clock=clock, sleep=clock.sleep)
    stats = driver.run(duration=0.2)
    assert stats.overruns == 1 and stats.ticks == len(times)
    gaps = sorted({round(b - a, 6) for a, b in zip(times, times[1:], strict=False)})
    assert gaps == [0.001, 0.011]  # every tick on its time; one jump past the late one
    assert times[-1] == pytest.approx(0.2)
