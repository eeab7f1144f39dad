"""Family geometry against the conventions, the catalogue, and the path queries."""

import numpy as np
import pytest

from nudge.dsl import load_program
from nudge.rules import rules_dir
from nudge.runtime.carttraj import CartTraj
from nudge.runtime.geometry import SegmentKind, line_angle_deg, signed_angle_deg
from nudge.runtime.paths import (
    FamilyCatalog,
    Path,
    PathParams,
    shipped_catalog,
)

W, H, T = 0.20, 0.15, 0.04
PARAMS = PathParams(width=W, height=H, thickness=T)
FAMILIES = shipped_catalog().names()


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
    small = PathParams(width=0.1, height=0.08, thickness=0.02)
    big = PathParams(width=0.4, height=0.3, thickness=0.15)
    for name in FAMILIES:
        a, b = path(name, small), path(name, big)
        assert np.max(np.abs(a.vertices[:, 0])) == pytest.approx(0.05)
        assert np.max(np.abs(b.vertices[:, 1])) == pytest.approx(0.15)
        if a.closed:
            assert a.signed_area > 0 and b.signed_area > 0


DIAMOND = """
use "parameters.nudge"
family diamond "corners at the middles of the box's sides" {
    uses: width, height
    corner bottom = (0 cm, -height / 2)
    corner right = (width / 2, 0 cm)
    corner top = (0 cm, height / 2)
    corner left = (-width / 2, 0 cm)
}
"""


def test_adding_a_family_is_one_rule_file(tmp_path):
    (tmp_path / "parameters.nudge").write_text((rules_dir() / "parameters.nudge").read_text())
    (tmp_path / "diamond.nudge").write_text(DIAMOND)
    catalog = FamilyCatalog(load_program([tmp_path]))
    traj = CartTraj("diamond", catalog=catalog, width=0.3, height=0.2)
    np.testing.assert_allclose(traj.path.corners, [(0, -0.1), (0.15, 0), (0, 0.1), (-0.15, 0)])
    assert traj.path.signed_area == pytest.approx(0.3 * 0.2 / 2)
    change = traj.set_path(1.0, width=0.2)
    pos, _, _ = traj.reference(1.0 + change.transition_time + 2.0)
    assert traj.path.closest(pos).distance < 0.01


def test_an_arc_is_drawn_on_its_ellipse_and_traced_without_corners(tmp_path):
    (tmp_path / "parameters.nudge").write_text((rules_dir() / "parameters.nudge").read_text())
    (tmp_path / "oval.nudge").write_text("""
use "parameters.nudge"
family oval {
    uses: width, height
    point east = (width / 2, 0 cm)
    point north = (0 cm, height / 2)
    point west = (-width / 2, 0 cm)
    point south = (0 cm, -height / 2)
    segment ne: east -> north around (0 cm, 0 cm)
    segment nw: north -> west around (0 cm, 0 cm)
    segment sw: west -> south around (0 cm, 0 cm)
    segment se: south -> east around (0 cm, 0 cm)
}
""")
    traj = CartTraj("oval", catalog=FamilyCatalog(load_program([tmp_path])), width=0.3,
                    height=0.2, period=8.0)
    path = traj.path
    assert len(path.corners) == 0 and len(path.pieces) == 4
    x, z = path.vertices.T
    np.testing.assert_allclose((x / 0.15) ** 2 + (z / 0.1) ** 2, 1.0, atol=1e-12)
    assert path.segment_kind([0.1, 0.08]) is SegmentKind.CURVED
    ts = np.linspace(0.0, traj.period, 4000, endpoint=False)
    p, v, a = traj.references(ts)
    assert np.max(np.abs((p[:, 0] / 0.15) ** 2 + (p[:, 1] / 0.1) ** 2 - 1)) < 0.01
    # no corner kicks: the acceleration stays near v^2 times the ellipse's largest curvature
    speed = float(np.mean(np.linalg.norm(v, axis=1)))
    assert np.max(np.linalg.norm(a, axis=1)) < 1.2 * speed**2 * 0.15 / 0.1**2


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
