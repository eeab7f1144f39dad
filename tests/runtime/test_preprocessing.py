"""Preprocessing: impulse detection on synthetic half-sine nudges, and their features."""

import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from nudge.runtime.carttraj import CartTraj
from nudge.runtime.features import FEATURE_NAMES, NO_PREVIOUS_S, shipped_geometry
from nudge.runtime.paths import Path, PathParams
from nudge.runtime.preprocessing import ForcePreprocessor, Impulse, TrackballPreprocessor

# the paths these tests were written for (the rule files' defaults are larger)
SMALL = {"width": 0.20, "height": 0.15, "thickness": 0.04}

RATE = 500.0  # [Hz]
W, H = 0.20, 0.15
RECT = Path.from_family("rectangle", PathParams(width=W, height=H, thickness=0.04))
# the shipped features' corner reach: 3 cm, or 0.3 of the shortest side on a small path
REACH = min(0.03, 0.3 * min(W, H))
SPEED = 0.1  # [m/s] travel speed of the synthetic arm


@dataclass
class Push:
    t0: float  # [s]
    point: tuple[float, float]  # [m]
    direction: tuple[float, float]  # force direction (normalised here)
    peak: float = 15.0  # [N]
    duration: float = 0.3  # [s]

    def force(self, t: float) -> np.ndarray:
        u = (t - self.t0) / self.duration
        d = np.asarray(self.direction, float) / np.hypot(*self.direction)
        return self.peak * np.sin(np.pi * u) * d if 0.0 < u < 1.0 else np.zeros(2)


def run(pushes: list[Push], path: Path = RECT, *, t_total: float | None = None,
        noise: float = 0.3, seed: int = 0, pre: ForcePreprocessor | None = None,
        deflection: float = 0.0) -> tuple[list[Impulse], np.ndarray, np.ndarray]:
    """Feed 500 Hz samples; the arm sits at the next push's point moving along the path."""
    pre = pre or ForcePreprocessor()
    rng = np.random.default_rng(seed)
    t_total = t_total or max(p.t0 + p.duration for p in pushes) + 0.5
    ts = np.arange(0.0, t_total, 1.0 / RATE)
    out, clean = [], []
    for t in ts:
        push = next((p for p in pushes if t < p.t0 + p.duration + 0.2), pushes[-1])
        f = sum((p.force(t) for p in pushes), np.zeros(2))
        clean.append(f)
        point = np.asarray(push.point, float)
        velocity = path.tangent_at_point(point) * SPEED + deflection * f  # pushed off path
        imp = pre.update(t, f + rng.normal(0.0, noise, 2), point + rng.normal(0, 1e-4, 2),
                         velocity + rng.normal(0, 1e-3, 2), path)
        if imp is not None:
            out.append(imp)
    return out, ts, np.array(clean)


def clean_mean(imp: Impulse, ts: np.ndarray, clean: np.ndarray) -> np.ndarray:
    return clean[(ts >= imp.t_start - 1e-9) & (ts < imp.t_end - 1e-9)].mean(axis=0)


# point, force direction, expected features (rectangle 0.20 x 0.15, counter-clockwise)
CASES = {
    "pull out at upper right corner": ((W / 2, H / 2), (W, H), {
        "radial_angle": 0.0, "quadrant": "upper_right", "corner_distance": 0.0,
        "box_corner_distance": 0.0}),
    "pull out at lower left corner": ((-W / 2, -H / 2), (-W, -H), {
        "radial_angle": 0.0, "quadrant": "lower_left", "corner_distance": 0.0,
        "vertical_angle": 90 + np.degrees(np.arctan2(H, W))}),
    "push in at upper left corner": ((-W / 2, H / 2), (W, -H), {
        "radial_angle": -180.0, "quadrant": "upper_left", "box_corner_distance": 0.0,
        "force_axis": "horizontal", "axis_angle": np.degrees(np.arctan2(H, W))}),
    "push in at lower right corner": ((W / 2, -H / 2), (-W, H), {
        "radial_angle": -180.0, "quadrant": "lower_right"}),
    "push along the motion on top": ((0.03, H / 2), (-1, 0), {
        "velocity_angle": 0.0, "side": "top", "side_kind": "horizontal",
        "vertical_angle": 90.0, "quadrant": "upper_right", "normal_angle": 90.0}),
    "push against the motion on bottom": ((-0.03, -H / 2), (-1, 0), {
        "velocity_angle": -180.0, "side": "bottom", "side_kind": "horizontal",
        "quadrant": "lower_left"}),
    "pull out on the right side": ((W / 2, 0.02), (1, 0), {
        "radial_angle": -np.degrees(np.arctan2(0.02, W / 2)),
        "velocity_angle": -90.0, "side": "right", "side_kind": "vertical",
        "vertical_angle": -90.0, "corner_distance": np.hypot(0, H / 2 - 0.02) / REACH,
        "normal_angle": 0.0, "force_axis": "horizontal", "axis_angle": 0.0,
        "velocity_skew": 0.0}),
    "push in on the left side": ((-W / 2, 0.0), (1, 0), {
        "radial_angle": -180.0, "velocity_angle": 90.0, "side": "left",
        "side_kind": "vertical", "hypotenuse_distance": 0.06 / H, "normal_angle": -180.0}),
}


def check(features: dict, expected: dict) -> None:
    for name, value in expected.items():
        got = features[name]
        if isinstance(value, str):
            assert got == value, name
        elif name.endswith(("angle", "skew")):  # degrees
            assert abs((got - value + 180.0) % 360.0 - 180.0) < 3.0, (name, got, value)
        else:
            assert got == pytest.approx(value, abs=0.03), name


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_one_half_sine_nudge_gives_one_impulse_with_the_right_features(case):
    point, direction, expected = CASES[case]
    pushes = [Push(0.5, point, direction)]
    imps, ts, clean = run(pushes, seed=list(CASES).index(case))
    assert len(imps) == 1
    imp = imps[0]
    assert set(imp.features) == set(FEATURE_NAMES) | set(shipped_geometry().features)
    truth = clean_mean(imp, ts, clean)
    assert np.linalg.norm(np.subtract(imp.mean_force, truth)) <= 0.05 * np.linalg.norm(truth)
    assert imp.magnitude == pytest.approx(imp.features["magnitude"])
    assert imp.impulse == pytest.approx(2 / np.pi * 15.0 * 0.3, rel=0.05)  # [N s]
    assert 0.25 <= imp.duration <= 0.3 and imp.features["duration"] == imp.duration
    assert imp.t_start == pytest.approx(0.5, abs=0.03)
    np.testing.assert_allclose(imp.point, point, atol=1e-3)
    assert imp.features["previous_side"] == "none" and imp.previous is None
    assert imp.features["since_previous"] == NO_PREVIOUS_S
    check(imp.features, expected)


def test_noise_alone_gives_no_impulse():
    imps, _, _ = run([Push(1.0, (W / 2, 0.0), (1, 0), peak=0.0)], t_total=20.0, noise=0.5)
    assert imps == []


def test_a_short_spike_is_rejected_as_noise():
    imps, _, _ = run([Push(1.0, (W / 2, 0.0), (1, 0), peak=20.0, duration=0.03)])
    assert imps == []


def test_two_nudges_close_together_give_two_impulses():
    pushes = [Push(0.5, (W / 2, 0.0), (1, 0)), Push(0.95, (W / 2, 0.0), (1, 0))]
    imps, _, _ = run(pushes)
    assert len(imps) == 2
    second = imps[1]
    assert second.features["previous_side"] == "same"
    assert second.features["axis_change"] == "same"
    assert second.features["since_previous"] == pytest.approx(0.15 + 0.03, abs=0.03)
    assert second.previous is not None and second.previous.t_end == imps[0].t_end
    assert second.previous.previous is None  # one level kept, not a chain


def test_alternating_left_right_pulls_are_opposite_sides():
    pushes = [Push(0.5 + 2 * i, (W / 2, 0.0) if i % 2 == 0 else (-W / 2, 0.0),
                   (1, 0) if i % 2 == 0 else (-1, 0)) for i in range(3)]
    imps, _, _ = run(pushes)
    assert [i.features["side"] for i in imps] == ["right", "left", "right"]
    assert [i.features["previous_side"] for i in imps] == ["none", "opposite", "opposite"]
    assert all(i.features["radial_angle"] == pytest.approx(0.0, abs=3) for i in imps)


def test_top_then_right_is_adjacent_and_alternates_axis():
    pushes = [Push(0.5, (0.0, H / 2), (0, 1)), Push(2.0, (W / 2, 0.0), (1, 0))]
    second = run(pushes)[0][1]
    assert second.features["previous_side"] == "adjacent"
    assert second.features["axis_change"] == "alternate"


def test_previous_impulse_is_forgotten_after_the_memory_window():
    pushes = [Push(0.5, (W / 2, 0.0), (1, 0)), Push(4.0, (W / 2, 0.0), (1, 0))]
    imps, _, _ = run(pushes, pre=ForcePreprocessor(memory=2.0))
    assert imps[1].features["previous_side"] == "none"
    assert imps[1].features["axis_change"] == "none"
    assert imps[1].features["since_previous"] == NO_PREVIOUS_S and imps[1].previous is None


def test_a_long_push_is_truncated_once():
    imps, _, _ = run([Push(0.5, (W / 2, 0.0), (1, 0), duration=4.0)])
    assert len(imps) == 1
    assert imps[0].truncated and imps[0].duration == pytest.approx(2.0, abs=0.01)


def test_velocity_angle_uses_the_path_not_the_deflected_velocity():
    # the push drags the arm along the force: 15 N * 0.02 (m/s)/N = 0.3 m/s, > travel speed
    pushes = [Push(0.5, (W / 2, 0.0), (1, 0))]
    imp = run(pushes, deflection=0.02)[0][0]
    assert imp.features["velocity_angle"] == pytest.approx(-90.0, abs=3)
    assert imp.direction == pytest.approx((0.0, 1.0), abs=1e-9)


def test_triangle_hypotenuse_features():
    tri = Path.from_family("triangle", PathParams(width=W, height=H, thickness=0.04))
    along = (-W, H)  # parallel to the hypotenuse, the triangle's direction of travel there
    imp = run([Push(0.5, (0.0, 0.0), along)], tri)[0][0]
    assert imp.features["side_kind"] == "diagonal"
    assert imp.features["hypotenuse_distance"] == pytest.approx(0.0, abs=0.01)
    assert imp.features["hypotenuse_angle"] == pytest.approx(0.0, abs=3)
    assert imp.features["velocity_angle"] == pytest.approx(0.0, abs=3)
    out = run([Push(0.5, (0.0, 0.0), (H, W))], tri)[0][0]  # perpendicular, outward
    assert out.features["hypotenuse_angle"] == pytest.approx(90.0, abs=3)
    # the centre lies on the hypotenuse: outward falls back to the path's outward normal
    assert out.features["radial_angle"] == pytest.approx(0.0, abs=3)
    back = run([Push(0.5, (0.0, 0.0), (-H, -W))], tri, seed=5)[0][0]
    assert abs(back.features["radial_angle"]) == pytest.approx(180.0, abs=3)
    assert out.features["box_corner_distance"] == pytest.approx(np.hypot(W, H) / 2 / REACH,
                                                                abs=1e-3)


def test_cross_corner_distance_uses_the_current_path():
    cross = Path.from_family("cross", PathParams(width=W, height=H, thickness=0.04))
    imp = run([Push(0.5, (0.02, 0.02), (-1, -1))], cross)[0][0]
    assert imp.features["corner_distance"] == pytest.approx(0.0, abs=0.01)
    assert imp.features["box_corner_distance"] > 0.5


def test_open_path_direction_follows_the_leg_travelled():
    pick = Path.from_family("pick", PathParams(width=W, height=H, thickness=0.04))
    pre = ForcePreprocessor()
    for t in np.arange(0, 0.2, 1 / RATE):  # the arm comes back along the top: -x
        pre.update(t, [0, 0], [0, H / 2], [-SPEED, 0], pick)
    imp = None
    for t in np.arange(0.2, 1.0, 1 / RATE):
        f = Push(0.3, (0, H / 2), (-1, 0)).force(t)
        imp = pre.update(t, f, [0, H / 2], [-SPEED, 0] + 0.02 * f, pick) or imp
    assert imp is not None and imp.features["velocity_angle"] == pytest.approx(0.0, abs=1)


def test_trackball_gives_the_same_features_as_the_equivalent_force():
    gain = 25.0  # [N per reading unit]
    force_pre, tb = ForcePreprocessor(), TrackballPreprocessor(gain=gain, axes=(0, 2))
    push, point = Push(0.5, (W / 2, H / 2), (1, 1)), np.array([W / 2, H / 2])
    velocity = RECT.tangent_at_point(point) * SPEED
    rng = np.random.default_rng(3)
    got = {"force": None, "trackball": None}
    for t in np.arange(0.0, 1.3, 1 / RATE):
        f = push.force(t) + rng.normal(0, 0.3, 2)
        twist = [f[0] / gain, 0.0, f[1] / gain, 0.0, 0.0, 0.0]  # 6-DOF mouse reading
        got["force"] = force_pre.update(t, f, point, velocity, RECT) or got["force"]
        got["trackball"] = tb.update(t, twist, point, velocity, RECT) or got["trackball"]
    a, b = got["force"], got["trackball"]
    assert a is not None and b is not None
    assert (a.source, b.source) == ("force", "trackball")
    np.testing.assert_allclose(tb.equivalent_force([0.1, 9.0, -0.2]), [2.5, -5.0])
    for name in FEATURE_NAMES:
        fa, fb = a.features[name], b.features[name]
        assert fa == fb if isinstance(fa, str) else fa == pytest.approx(fb, abs=1e-9), name


def test_impulse_on_a_moving_reference_from_carttraj():
    traj = CartTraj("rectangle", **SMALL, period=7.0)
    pre, got, pushed = ForcePreprocessor(), [], None
    for t in np.arange(0.0, 7.0, 1 / RATE):
        p, v, _ = traj.reference(t)
        on_top = p[1] > H / 2 - 1e-6 and abs(p[0]) < 0.03
        if pushed is None and on_top:
            pushed = Push(t, tuple(p), (-1, 0))  # along the motion on the top side
        f = pushed.force(t) if pushed else np.zeros(2)
        imp = pre.update(t, f, p + 1e-3 * f, v + 0.01 * f, traj.path)
        if imp is not None:
            got.append(imp)
    assert len(got) == 1
    assert got[0].features["side"] == "top" and got[0].features["side_kind"] == "horizontal"
    assert got[0].features["velocity_angle"] == pytest.approx(0.0, abs=3)


def test_impulse_is_frozen_and_thresholds_are_validated():
    imp = run([Push(0.5, (W / 2, 0.0), (1, 0))])[0][0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        imp.magnitude = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="off_threshold <= on_threshold"):
        ForcePreprocessor(on_threshold=1.0, off_threshold=2.0)


def test_previous_features_carry_the_previous_impulses_values():
    """`previous X` in a rule file: the value X had at the previous impulse (the shipped
    `previous_radial_angle`, `previous_corner_distance`), missing at the first one."""
    pushes = [Push(0.5, (W / 2, H / 2), (-W, -H)), Push(2.0, (-W / 2, -H / 2), (W, H))]
    first, second = run(pushes)[0]
    assert first.features["previous_radial_angle"] is None
    assert first.features["previous_quadrant"] == "none"
    assert second.features["previous_radial_angle"] == pytest.approx(
        first.features["radial_angle"])
    assert second.features["previous_corner_distance"] == pytest.approx(
        first.features["corner_distance"])
    assert abs(second.features["previous_radial_angle"]) > 170  # it pushed in
    assert second.features["previous_quadrant"] == "opposite"


def test_noise_that_crosses_the_threshold_with_no_mean_force_is_no_impulse():
    """A noisy sensor (1 N per axis) crosses 3 N often and seldom stays under 1.5 N long
    enough to end a window: such windows have no mean force, and are dropped."""
    imps, _, _ = run([Push(1.0, (W / 2, 0.0), (1, 0), peak=0.0)], t_total=30.0, noise=1.0)
    assert imps == []


def test_a_lean_is_not_anyones_previous_impulse():
    pushes = [Push(0.5, (W / 2, 0.0), (1, 0)), Push(1.5, (W / 2, 0.0), (1, 0), duration=4.0),
              Push(6.0, (-W / 2, 0.0), (-1, 0))]
    imps, _, _ = run(pushes)
    assert [i.truncated for i in imps] == [False, True, False]
    assert imps[2].previous is not None and imps[2].previous.t_end == imps[0].t_end
    assert imps[2].features["previous_side"] == "opposite"
