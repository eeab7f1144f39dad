"""Family geometry against the conventions, the registry, and the path queries."""

import numpy as np
import pytest

from nudge.runtime.carttraj import CartTraj
from nudge.runtime.geometry import SegmentKind, line_angle_deg, signed_angle_deg
from nudge.runtime.paths import (
    BOUNDS,
    FAMILIES,
    Family,
    Path,
    PathParams,
    UnknownFamilyError,
    clamp_params,
    register_family,
)

W, H, T = 0.20, 0.15, 0.04
PARAMS = PathParams(W, H, T)


def path(name: str, params: PathParams = PARAMS) -> Path:
    return Path.from_family(name, params)


def test_rectangle_corners_counter_clockwise_from_lower_left():
    p = path("rectangle")
    expected = [(-W / 2, -H / 2), (W / 2, -H / 2), (W / 2, H / 2), (-W / 2, H / 2)]
    np.testing.assert_allclose(p.corners, expected)
    assert p.closed
    assert p.signed_area == pytest.approx(W * H)
    assert p.length == pytest.approx(2 * (W + H))


def test_triangle_has_right_angle_lower_left_and_hypotenuse_to_lower_right():
    p = path("triangle")
    np.testing.assert_allclose(p.corners, [(-W / 2, -H / 2), (W / 2, -H / 2), (-W / 2, H / 2)])
    assert p.signed_area == pytest.approx(W * H / 2)  # positive: counter-clockwise
    legs = [s for s in p.segments if s.kind is not SegmentKind.DIAGONAL]
    assert [s.kind for s in legs] == [SegmentKind.HORIZONTAL, SegmentKind.VERTICAL]
    hyp = p.segments[1]
    assert hyp.kind is SegmentKind.DIAGONAL
    ends = {tuple(np.round(hyp.start, 9)), tuple(np.round(hyp.end, 9))}
    assert ends == {(round(W / 2, 9), round(-H / 2, 9)), (round(-W / 2, 9), round(H / 2, 9))}


def test_cross_has_twelve_corners_of_a_plus_sign():
    p = path("cross")
    a = T / 2
    assert len(p.corners) == 12
    expected = {(x, z) for x, z in [
        (a, H / 2), (-a, H / 2), (a, -H / 2), (-a, -H / 2), (W / 2, a), (W / 2, -a),
        (-W / 2, a), (-W / 2, -a), (a, a), (a, -a), (-a, a), (-a, -a)]}
    got = {(round(x, 9), round(z, 9)) for x, z in p.corners}
    assert got == {(round(x, 9), round(z, 9)) for x, z in expected}
    assert p.signed_area == pytest.approx(W * T + H * T - T * T)  # counter-clockwise
    kinds = [s.kind for s in p.segments]
    assert set(kinds) == {SegmentKind.HORIZONTAL, SegmentKind.VERTICAL}
    assert all(k1 != k2 for k1, k2 in zip(kinds, kinds[1:] + kinds[:1], strict=True))


def test_pick_is_an_open_rectangle_without_bottom_with_dwell():
    p = path("pick")
    np.testing.assert_allclose(p.corners, [(-W / 2, -H / 2), (-W / 2, H / 2), (W / 2, H / 2),
                                           (W / 2, -H / 2)])
    assert not p.closed
    assert len(p.segments) == 3
    assert p.length == pytest.approx(W + 2 * H)
    assert 0 < p.dwell_fraction < 0.5


def test_every_registered_family_scales_with_its_parameters():
    small, big = PathParams(0.1, 0.08, 0.02), PathParams(0.4, 0.3, 0.15)
    for name in FAMILIES:
        a, b = path(name, small), path(name, big)
        assert np.max(np.abs(a.corners[:, 0])) == pytest.approx(0.05)
        assert np.max(np.abs(b.corners[:, 1])) == pytest.approx(0.15)
        if a.closed:
            assert a.signed_area > 0 and b.signed_area > 0


def test_adding_a_family_is_one_registry_entry():
    def diamond(p: PathParams) -> np.ndarray:
        w, h = p.width / 2, p.height / 2
        return np.array([(0, -h), (w, 0), (0, h), (-w, 0)])

    register_family(Family("diamond", diamond))
    try:
        traj = CartTraj("rectangle")
        change = traj.set_path(1.0, family="diamond")
        assert change.family == "diamond" and traj.path.family == "diamond"
        assert traj.path.signed_area > 0
        pos, _, _ = traj.reference(1.0 + change.transition_time + 2.0)
        assert traj.path.closest(pos).distance < 0.01
    finally:
        del FAMILIES["diamond"]


def test_unknown_family_lists_the_valid_ones():
    with pytest.raises(UnknownFamilyError, match="valid families: cross, pick, rectangle"):
        path("hexagon")


def test_clamp_params_reports_what_moved():
    params, clamped = clamp_params(1.0, 0.01, 0.5)
    assert params == PathParams(BOUNDS.width[1], BOUNDS.height[0], BOUNDS.height[0] / 2)
    assert clamped == {"width": (1.0, 0.40), "height": (0.01, 0.08), "thickness": (0.5, 0.04)}
    assert clamp_params(0.2, 0.15, 0.04) == (PathParams(0.2, 0.15, 0.04), {})


def test_closest_point_on_right_side_of_rectangle():
    p = path("rectangle")
    hit = p.closest([0.13, 0.02])
    np.testing.assert_allclose(hit.point, [W / 2, 0.02])
    assert hit.distance == pytest.approx(0.03)
    assert hit.s == pytest.approx(W + H / 2 + 0.02)
    assert p.segment_kind([0.13, 0.02]) is SegmentKind.VERTICAL
    np.testing.assert_allclose(p.tangent_at_point([0.13, 0.02]), [0, 1])  # up: CCW
    assert p.corner_distance([0.13, 0.02]) == pytest.approx(np.hypot(0.03, H / 2 - 0.02))
    np.testing.assert_allclose(p.point_at(hit.s + p.length), hit.point)  # wraps


def test_top_side_runs_right_to_left_and_hypotenuse_down_left():
    np.testing.assert_allclose(path("rectangle").tangent_at_point([0.0, 0.1]), [-1, 0])
    tri = path("triangle")
    np.testing.assert_allclose(tri.tangent_at_point([0.01, 0.01]),
                               np.array([-W, H]) / np.hypot(W, H))
    assert tri.segment_kind([0.01, 0.01]) is SegmentKind.DIAGONAL


def test_pick_tangent_is_outbound_and_clipped():
    p = path("pick")
    np.testing.assert_allclose(p.tangent_at(0.01), [0, 1])
    np.testing.assert_allclose(p.point_at(10.0), [W / 2, -H / 2])


def test_angle_helpers():
    assert signed_angle_deg(np.array([1, 0]), np.array([0, 1])) == pytest.approx(90)
    assert signed_angle_deg(np.array([1, 0]), np.array([-1, 0])) == pytest.approx(-180)
    assert line_angle_deg(np.array([1, 1]), np.array([-1, -1])) == pytest.approx(0, abs=1e-9)
    assert line_angle_deg(np.array([1, 0]), np.array([0, -3])) == pytest.approx(90)
