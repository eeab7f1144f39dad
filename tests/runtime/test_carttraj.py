"""carttraj: constant lap speed, smooth transitions, the ISO speed bound, clamping."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nudge.runtime.carttraj import ISO_REDUCED_SPEED, CartTraj
from nudge.runtime.laps import Lap, LapLimits
from nudge.runtime.paths import Path, PathParams, UnknownFamilyError, shipped_catalog

# the paths these tests were written for (the rule files' defaults are larger)
SMALL = {"width": 0.20, "height": 0.15, "thickness": 0.04}

DT = 1e-3  # [s] 1 kHz sampling, as a controller would
A_MAX = 5.0  # [m/s^2] CartTraj's default accel_limit
FAMILIES = shipped_catalog().families
CLOSED = [name for name, fam in FAMILIES.items() if fam.closed]


def speeds(traj: CartTraj, t0: float, t1: float) -> np.ndarray:
    _, v, _ = traj.references(np.arange(t0, t1, DT))
    return np.linalg.norm(v, axis=1)


def assert_smooth(p: np.ndarray, v: np.ndarray) -> None:
    """Steps between 1 kHz samples bounded by v_max * dt and a_max * dt."""
    dp = np.linalg.norm(np.diff(p, axis=0), axis=1)
    dv = np.linalg.norm(np.diff(v, axis=0), axis=1)
    assert dp.max() <= ISO_REDUCED_SPEED * DT * (1 + 1e-6)
    assert dv.max() <= A_MAX * DT * (1 + 1e-6)
    assert np.linalg.norm(v, axis=1).max() <= ISO_REDUCED_SPEED


@pytest.mark.parametrize("family", CLOSED)
def test_closed_lap_speed_is_constant_and_length_over_period(family):
    traj = CartTraj(family, period=10.0)
    s = speeds(traj, 0.0, 10.0)
    assert s.std() < 1e-9
    assert s.mean() == pytest.approx(traj.lap.length / 10.0)
    p, v, _ = traj.references(np.arange(0.0, 10.0, DT))
    assert_smooth(p, v)


@pytest.mark.parametrize("family", CLOSED)
def test_sharp_corners_give_perimeter_over_period(family):
    path = Path.from_family(family, shipped_catalog().defaults())
    lap = Lap(path, 10.0, LapLimits(corner_radius=0.0))
    assert lap.length == pytest.approx(path.length)
    _, v, _ = lap.state(np.arange(0.0, 10.0, DT))
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), path.length / 10.0)
    np.testing.assert_allclose(lap.state(0.0)[0], path.vertices[0])


def test_pick_cruises_at_constant_speed_and_dwells_at_both_ends():
    traj = CartTraj("pick", **SMALL, period=10.0)
    lap = traj.lap
    assert not lap.slowed and lap.dwell_time == pytest.approx(1.0)
    out = np.arange(lap.ramp_time, lap.leg_time - lap.ramp_time, DT)
    back = out + lap.leg_time + lap.dwell_time
    _, v, _ = traj.references(np.concatenate([out, back]))
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), lap.speed, rtol=1e-12)
    assert lap.speed == pytest.approx(lap.length / (lap.leg_time - lap.ramp_time))
    ends = [lap.leg_time + lap.dwell_time / 2, lap.period - lap.dwell_time / 2]
    p, v, _ = traj.references(np.array(ends))
    np.testing.assert_allclose(p, [traj.path.corners[-1], traj.path.corners[0]], atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-12)
    p, v, _ = traj.references(np.arange(0.0, 10.0, DT))
    assert_smooth(p, v)


def test_too_short_period_is_slowed_and_reported():
    traj = CartTraj("rectangle", width=0.4, height=0.3, period=2.0)
    change = traj.last_change
    assert change.slowed and change.period > 2.0
    assert change.speed == pytest.approx(0.20)
    assert traj.period == pytest.approx(traj.lap.length / 0.20)
    assert speeds(traj, 0.0, 5.0).max() == pytest.approx(0.20)


CHANGES = [
    {"family": "triangle"}, {"family": "cross"}, {"family": "pick"}, {"family": "rectangle"},
    {"width": 0.35}, {"height": 0.09}, {"thickness": 0.07}, {"period": 4.0},
    {"family": "cross", "width": 0.4, "height": 0.3, "period": 3.0},
    {"family": "pick", "width": 0.1, "period": 2.0},
]


@pytest.mark.parametrize("start", ["rectangle", "triangle", "cross", "pick"])
@pytest.mark.parametrize("change", CHANGES, ids=lambda c: "-".join(map(str, c.values())))
def test_changes_keep_position_and_velocity_continuous(start, change):
    traj = CartTraj(start, thickness=0.05, period=6.0)
    t0 = 3.217
    result = traj.set_path(t0, **change)
    assert result.transition_time <= 30.0
    assert (result.transition_time > 0) == (change != {"family": start})
    ts = np.arange(t0 - 0.3, t0 + result.transition_time + 0.3, DT)
    p, v, _ = traj.references(ts)
    assert_smooth(p, v)
    # after the blend the reference is on the new lap
    lap_points, _, _ = traj.lap.state(np.linspace(0, traj.lap.period, 20000))
    gap = np.linalg.norm(lap_points - p[-1], axis=1).min()
    assert gap < 1e-3


def test_small_parameter_change_blends_quickly_from_the_closest_point():
    traj = CartTraj("rectangle", **SMALL, period=8.0)
    change = traj.set_path(2.0, width=0.22)
    assert change.transition_time <= 1.0


def test_parameters_and_period_are_clamped_and_reported():
    traj = CartTraj("cross", **SMALL)
    change = traj.set_path(1.0, width=1.0, thickness=0.001, period=500.0)
    assert traj.params == PathParams(width=0.40, height=0.15, thickness=0.02)
    assert change.clamped == {"width": (1.0, 0.40), "thickness": (0.001, 0.02),
                              "period": (500.0, 120.0)}
    change = traj.set_path(30.0, height=0.05)
    assert change.params.height == 0.08 and change.clamped == {"height": (0.05, 0.08)}


def test_unknown_family_leaves_the_reference_alone():
    traj = CartTraj("triangle", **SMALL)
    before = traj.reference(1.0)
    with pytest.raises(UnknownFamilyError, match="valid families"):
        traj.set_path(1.0, family="circle")
    assert traj.family == "triangle" and not traj.in_transition(1.0)
    np.testing.assert_array_equal(traj.reference(1.0)[0], before[0])


def test_repeating_the_current_path_is_no_transition():
    traj = CartTraj("rectangle", **SMALL)
    change = traj.set_path(1.0, width=0.20)
    assert change.transition_time == 0.0 and not traj.in_transition(1.0)


def test_exposes_path_center_and_family():
    traj = CartTraj("pick", **SMALL, center=(0.0, 0.0))
    assert traj.family == "pick" and traj.path.family == "pick"
    np.testing.assert_array_equal(traj.center, [0.0, 0.0])
    assert traj.path.closest(traj.reference(0.3)[0]).distance < 1e-9


def test_lap_speed_must_leave_headroom_under_the_iso_limit():
    with pytest.raises(ValueError, match="lap_speed_max must be in"):
        CartTraj("rectangle", lap_speed_max=0.25)
    with pytest.raises(ValueError, match="speed_limit must be in"):
        CartTraj("rectangle", speed_limit=0.3)


change_st = st.fixed_dictionaries({}, optional={
    "family": st.sampled_from(sorted(FAMILIES)),
    "width": st.floats(0.0, 0.6), "height": st.floats(0.0, 0.5),
    "thickness": st.floats(0.0, 0.3), "period": st.floats(0.5, 200.0)})


def grid(t0: float, t1: float) -> np.ndarray:
    """Samples of the global 1 kHz grid in [t0, t1)."""
    return np.arange(np.ceil(t0 / DT - 1e-9), np.ceil(t1 / DT - 1e-9)) * DT


@settings(max_examples=30, deadline=None)
@given(family=st.sampled_from(sorted(FAMILIES)), period=st.floats(0.5, 30.0),
       changes=st.lists(st.tuples(st.floats(0.01, 4.0), change_st), min_size=1, max_size=4))
def test_speed_bound_and_continuity_hold_over_random_changes(family, period, changes):
    # short gaps land inside a running transition, so blends nest or queue
    times = list(np.cumsum([gap for gap, _ in changes]))
    traj = CartTraj(family, period=period)
    pieces = [traj.references(grid(0.0, times[0]))]
    for i, (_, change) in enumerate(changes):
        result = traj.set_path(times[i], **change)
        stop = times[i + 1] if i + 1 < len(times) else \
            max(times[i], result.transition_start + result.transition_time) + 0.2
        # sampled now: a later change forgets the transitions that finished before it
        pieces.append(traj.references(grid(times[i], stop)))
    assert_smooth(np.concatenate([p for p, _, _ in pieces]),
                  np.concatenate([v for _, v, _ in pieces]))


def test_the_one_time_fast_path_equals_the_vectorised_reference():
    """carttraj's 1 kHz path (plain floats) and its array path give the same reference."""
    from nudge.runtime.carttraj import CartTraj

    for family in ("rectangle", "triangle", "cross", "pick"):
        traj = CartTraj(family, width=0.3, height=0.2, thickness=0.06, period=8.0)
        traj.set_path(3.0, family="rectangle" if family != "rectangle" else "cross")
        ts = np.linspace(0.0, 20.0, 777)
        vp, vv, va = traj.references(ts[ts < 3.0])
        for k, t in enumerate(ts[ts < 3.0]):
            p, v, a = traj.reference(t)
            np.testing.assert_allclose(p, vp[k], atol=1e-12)
            np.testing.assert_allclose(v, vv[k], atol=1e-12)
            np.testing.assert_allclose(a, va[k], atol=1e-9)
        later = ts[ts >= 3.0][:200]  # through the blend (array path first: reference prunes)
        vp, vv, va = traj.references(later)
        singles = [traj.reference(t) for t in later]
        np.testing.assert_allclose([s[0] for s in singles], vp, atol=1e-12)
        np.testing.assert_allclose([s[1] for s in singles], vv, atol=1e-12)
        np.testing.assert_allclose([s[2] for s in singles], va, atol=1e-9)


def test_a_halt_stops_the_reference_and_the_release_ramps_it_back():
    """A protective stop halts the path where it is, at once (the arm is being stopped
    anyway); after the release the reference sets off again smoothly (no jump in position or
    velocity) and then runs at lap speed."""
    traj = CartTraj("rectangle", period=8.0)
    ts = np.arange(0.0, 1.0, 0.001)
    before = [traj.reference_floats(t) for t in ts]
    traj.halt(1.0)
    held = [traj.reference_floats(t) for t in np.arange(1.0, 3.0, 0.001)]
    assert all(p == held[0][0] and v == (0.0, 0.0) for p, v, _ in held)
    assert np.allclose(held[0][0], traj.reference_floats(1.0)[0])
    traj.release(3.0)
    after = [traj.reference_floats(t) for t in np.arange(3.0, 5.0, 0.001)]
    assert np.linalg.norm(np.subtract(held[0][0], before[-1][0])) < 0.2 * 0.002
    p = np.array([r[0] for r in held[-1:] + after])
    v = np.array([r[1] for r in held[-1:] + after])
    assert_smooth(p, v)
    speed = np.linalg.norm(v[-1000:], axis=1)
    assert speed.min() == pytest.approx(traj.lap.speed, rel=1e-6)  # the ramp is over
    ramp = np.linalg.norm(np.array([r[1] for r in after[:500]]), axis=1)
    assert np.all(np.diff(ramp) >= -1e-12) and ramp[0] < 1e-3  # rises from standing


def test_a_change_asked_for_during_a_halt_waits_for_the_release():
    traj = CartTraj("rectangle", period=8.0)
    traj.halt(0.5)
    traj.set_path(1.0, family="triangle")
    assert traj.reference_floats(2.0) == traj.reference_floats(1.0)  # still standing
    traj.release(2.0)
    p = np.array([traj.reference_floats(t)[0] for t in np.arange(2.0, 6.0, 0.001)])
    v = np.array([traj.reference_floats(t)[1] for t in np.arange(2.0, 6.0, 0.001)])
    assert_smooth(p, v)
    assert traj.family == "triangle"
