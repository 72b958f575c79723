"""DVWController on synthetic scans built from geometry (tests/strategies.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import strategies
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from wallfollow import Command, Controller, DVWController, DVWParams, LaserScan
from wallfollow.control import dvw_core as core

WALL_DEG = (0.0, -4.5, -6.0, -9.0, -18.0, -45.0, -60.0, -90.0)
FRONT_DEG = (-18.0, 0.0, 18.0)


def _expected_points(scan: LaserScan, side: str, fit_range_m: float = 5.0) -> int:
    """N computed from the scan through LaserScan's own lookup (not the controller's)."""
    sign = 1.0 if side == "right" else -1.0
    n = 0
    for a in WALL_DEG:
        i = scan.beam_index(sign * math.radians(a))
        if i is not None and scan.is_measurement(float(scan.ranges_m[i])) and scan.ranges_m[i] < fit_range_m:
            n += 1
    return n


def _assert_sane(cmd: Command, params: DVWParams) -> None:
    values = (cmd.v_mps, cmd.w_radps, cmd.v_left_mps, cmd.v_right_mps, cmd.d_front_m)
    assert all(math.isfinite(v) for v in values), cmd
    assert 0.0 <= cmd.v_mps <= params.v_max_mps
    assert cmd.mode in core.MODE_NAMES


def _as_tuple(cmd: Command) -> tuple[object, ...]:
    """Every number of a command (VirtualWall compares by identity, so unpack it)."""
    wall = cmd.wall
    w = None if wall is None else (wall.slope, wall.intercept_m, wall.distance_m, wall.angle_rad,
                                   wall.residual_m, wall.points_xy.tolist())  # fmt: skip
    return (cmd.v_mps, cmd.w_radps, cmd.v_left_mps, cmd.v_right_mps, cmd.mode, cmd.d_front_m, w)


def test_is_a_controller() -> None:
    assert isinstance(DVWController(), Controller)
    assert DVWController().params == DVWParams()
    assert DVWController.mode_names == core.MODE_NAMES
    with pytest.raises(TypeError):
        DVWController({"side": "left"})  # type: ignore[arg-type]


# ---------------------------------------------------------------------- geometry recovery
@pytest.mark.parametrize("side", ["right", "left"])
@settings(max_examples=150)
@given(geometry=strategies.wall_geometries(), lidar=strategies.lidars())
def test_noiseless_wall_is_recovered(side: str, geometry: tuple[float, float], lidar: strategies.Lidar) -> None:
    distance, angle = geometry
    scan = strategies.straight_wall_scan(distance, angle, side, lidar)
    n = _expected_points(scan, side)
    assume(n >= 2)
    cmd = DVWController(DVWParams(side=side)).compute_command(scan)
    assert cmd.wall is not None and cmd.mode in ("follow", "stop-turn")
    assert cmd.wall.num_points == n
    assert cmd.wall.distance_m == pytest.approx(distance, abs=1e-9)
    assert cmd.wall.angle_rad == pytest.approx(angle, abs=1e-9)
    assert cmd.wall.residual_m < 1e-9


def test_wall_points_are_robot_frame_endpoints() -> None:
    # Right wall 1 m away, parallel: every point has y = -1.
    cmd = DVWController().compute_command(strategies.straight_wall_scan(1.0, 0.0))
    assert cmd.wall is not None
    pts = cmd.wall.points_xy
    assert pts.shape == (cmd.wall.num_points, 2)
    np.testing.assert_allclose(pts[:, 1], -1.0, atol=1e-12)
    assert not pts.flags.writeable
    # The -90 degree beam sees the wall at (0, -1); -45 at (1, -1); -60 at (1/tan 60, -1).
    for x in (0.0, 1.0, 1.0 / math.tan(math.radians(60.0))):
        assert np.min(np.abs(pts[:, 0] - x)) < 1e-12


def test_fit_range_is_independent_of_the_lidar_range() -> None:
    # An 80 m lidar: the -9 degree beam sees the wall at 0.8 / sin 9 = 5.11 m, beyond 5 m.
    scan = strategies.straight_wall_scan(0.8, 0.0, range_max_m=80.0)
    assert 5.0 < scan.range_at(math.radians(-9.0)) < 80.0  # type: ignore[operator]
    cmd = DVWController().compute_command(scan)
    assert cmd.wall is not None and cmd.wall.num_points == _expected_points(scan, "right") == 4
    wider = DVWController(DVWParams(fit_range_m=6.0)).compute_command(scan)
    assert wider.wall is not None and wider.wall.num_points == 5


def test_driver_reporting_range_max_for_no_return() -> None:
    # Many drivers write range_max (here 12 m) instead of +inf for "no return".
    inf_scan = strategies.straight_wall_scan(0.9, 0.1, range_max_m=12.0)
    max_scan = strategies.straight_wall_scan(0.9, 0.1, range_max_m=12.0, no_return=12.0)
    a = DVWController().compute_command(inf_scan)
    b = DVWController().compute_command(max_scan)
    assert (a.v_mps, a.w_radps, a.d_front_m) == pytest.approx((b.v_mps, b.w_radps, b.d_front_m), abs=1e-12)


# ---------------------------------------------------------------------- same geometry, other lidar
@pytest.mark.parametrize("lidar", ["half-degree-180", "270-quarter-degree", "270-one-degree", "clockwise", "full-from-0"])
@settings(max_examples=40)
@given(first=strategies.wall_geometries(), second=strategies.wall_geometries())
def test_other_lidars_give_the_same_command(
    lidar: str, first: tuple[float, float], second: tuple[float, float]
) -> None:
    # A straight wall is exactly the same line whichever beams sample it, so the paper's
    # 1-degree 360-beam lidar and another layout agree up to rounding, over two steps
    # (so the D terms are compared as well).
    paper, other = DVWController(), DVWController()
    for distance, angle in (first, second):
        s_paper = strategies.straight_wall_scan(distance, angle, lidar="paper")
        s_other = strategies.straight_wall_scan(distance, angle, lidar=lidar)
        assume(_expected_points(s_paper, "right") >= 2 and _expected_points(s_other, "right") >= 2)
        a, b = paper.compute_command(s_paper), other.compute_command(s_other)
        assert a.mode == b.mode
        assert (a.v_mps, a.w_radps, a.d_front_m) == pytest.approx((b.v_mps, b.w_radps, b.d_front_m), abs=1e-9)


def test_metadata_change_recomputes_the_beam_lookup() -> None:
    ctrl = DVWController()
    ctrl.compute_command(strategies.straight_wall_scan(1.0, 0.0, lidar="paper"))
    ctrl.reset()
    got = ctrl.compute_command(strategies.straight_wall_scan(0.7, 0.2, lidar="270-one-degree"))
    fresh = DVWController().compute_command(strategies.straight_wall_scan(0.7, 0.2, lidar="270-one-degree"))
    assert _as_tuple(got) == _as_tuple(fresh)


def test_reset_forgets_the_derivative_memory_and_the_held_wall() -> None:
    ctrl = DVWController()
    ctrl.compute_command(strategies.straight_wall_scan(1.5, -0.3))
    ctrl.reset()
    scan = strategies.straight_wall_scan(0.8, 0.1)
    assert _as_tuple(ctrl.compute_command(scan)) == _as_tuple(DVWController().compute_command(scan))
    ctrl.reset()
    assert ctrl.compute_command(strategies.straight_wall_scan(100.0, 0.0)).mode == "no-wall"


# ---------------------------------------------------------------------- mirroring
@st.composite
def corrupted_scans(draw: st.DrawFn) -> LaserScan:
    """A straight-wall or wall-ahead scene on a common lidar, with the paper's beams
    (and some others) overwritten by messy values."""
    lidar = draw(strategies.lidars())
    distance, angle = draw(strategies.wall_geometries(max_distance_m=4.0, max_angle_deg=80.0))
    ranges = strategies.straight_wall_ranges(lidar, distance, angle)
    if draw(st.booleans()):
        ahead = draw(st.floats(0.2, 6.0))
        ranges = np.minimum(ranges, strategies.segments_ranges(lidar, [[ahead, 10.0, ahead, -10.0]]))
    scan = LaserScan(lidar.angle_min_rad, lidar.increment_rad, ranges, 0.0, 30.0)
    nominal = [scan.beam_index(s * math.radians(a)) for a in WALL_DEG + FRONT_DEG for s in (1, -1)]
    indices = st.one_of(st.sampled_from([i for i in nominal if i is not None]), st.integers(0, lidar.num_beams - 1))
    values = st.one_of(st.floats(-1.0, 8.0), st.sampled_from((math.nan, math.inf, -math.inf, 0.0, 0.29, 0.3)))
    for i, v in draw(st.lists(st.tuples(indices, values), max_size=12)):
        ranges[i] = v
    return LaserScan(lidar.angle_min_rad, lidar.increment_rad, ranges, draw(st.sampled_from((0.0, 0.05))), 30.0)


@settings(max_examples=150)
@given(st.lists(corrupted_scans(), min_size=1, max_size=8))
def test_left_on_mirrored_scan_is_the_exact_mirror(scans: list[LaserScan]) -> None:
    right, left = DVWController(DVWParams(side="right")), DVWController(DVWParams(side="left"))
    for scan in scans:
        r = right.compute_command(scan)
        m = left.compute_command(scan.mirrored())
        assert m.v_mps == r.v_mps
        assert m.w_radps == -r.w_radps
        assert (m.v_left_mps, m.v_right_mps) == (r.v_right_mps, r.v_left_mps)
        assert m.mode == r.mode
        assert m.d_front_m == r.d_front_m or (math.isnan(m.d_front_m) and math.isnan(r.d_front_m))
        assert (m.wall is None) == (r.wall is None)
        if r.wall is not None and m.wall is not None:
            assert (m.wall.slope, m.wall.intercept_m) == (-r.wall.slope, -r.wall.intercept_m)
            assert (m.wall.distance_m, m.wall.angle_rad) == (r.wall.distance_m, -r.wall.angle_rad)
            np.testing.assert_array_equal(m.wall.points_xy, r.wall.points_xy * [1.0, -1.0])


# ---------------------------------------------------------------------- any scan
def _front_blocked(scan: LaserScan, params: DVWParams) -> bool:
    """A valid (measured) front reading <= r_safe, or -inf (too close), per LaserScan."""
    for a in params.robot_front_angles_rad:
        i = scan.beam_index(a)
        if i is None:
            continue
        r = float(scan.ranges_m[i])
        if r == -math.inf or (scan.is_measurement(r) and math.isfinite(r) and r <= params.r_safe_m):
            return True
    return False


@pytest.mark.parametrize("side", ["right", "left"])
@settings(max_examples=200)
@given(scans=st.lists(st.one_of(strategies.messy_scans(), corrupted_scans()), min_size=1, max_size=8))
def test_any_scan_gives_a_finite_bounded_command(side: str, scans: list[LaserScan]) -> None:
    params = DVWParams(side=side, hold_steps=2)
    ctrl = DVWController(params)
    for scan in scans:
        cmd = ctrl.compute_command(scan)
        _assert_sane(cmd, params)
        # eq. (10): the wheels differ from v by the same dv in opposite directions
        assert cmd.v_right_mps - cmd.v_mps == pytest.approx(cmd.v_mps - cmd.v_left_mps, abs=1e-9)
        assert cmd.w_radps * params.axle_m == pytest.approx(cmd.v_right_mps - cmd.v_left_mps, abs=1e-9)
        if _front_blocked(scan, params):
            assert cmd.v_mps == 0.0
        if cmd.wall is not None:
            assert all(math.isfinite(x) for x in (cmd.wall.distance_m, cmd.wall.angle_rad, cmd.wall.residual_m))
        if cmd.mode in ("search", "no-wall"):
            assert cmd.wall is None
            assert cmd.w_radps == pytest.approx(params.side_sign * params.search_w_radps)
            assert cmd.v_mps <= params.search_v_mps


# ---------------------------------------------------------------------- degenerate scans
def _degenerate_scans() -> dict[str, LaserScan]:
    lid = strategies.LIDARS["paper"]
    n = lid.num_beams

    def full(value: float) -> LaserScan:
        return LaserScan(lid.angle_min_rad, lid.increment_rad, np.full(n, value), 0.05, 30.0)

    one_point = strategies.straight_wall_scan(0.8, 0.0)
    one_point = LaserScan(
        lid.angle_min_rad, lid.increment_rad,
        np.where(np.arange(n) == one_point.beam_index(-math.pi / 2), 0.8, np.inf), 0.05, 30.0,
    )  # fmt: skip
    return {
        "all-nan": full(math.nan),
        "all-inf": full(math.inf),
        "all-minus-inf": full(-math.inf),
        "all-zero": full(0.0),
        "all-beyond-fit-range": full(20.0),
        "one-point": one_point,
        # Beams 0..-60 see a wall 2 m ahead at x = 2 exactly; -90 sees nothing: eq. (5)
        # has a zero denominator.
        "wall-ahead-same-x": strategies.segments_scan([[2.0, 10.0, 2.0, -10.0]]),
        "single-beam-lidar": LaserScan(0.0, 0.01, np.array([1.0]), 0.0, 30.0),
    }


@pytest.mark.parametrize("name", list(_degenerate_scans()))
def test_degenerate_scan_without_a_wall_before(name: str) -> None:
    scan = _degenerate_scans()[name]
    params = DVWParams()
    ctrl = DVWController(params)
    cmd = ctrl.compute_command(scan)
    _assert_sane(cmd, params)
    assert cmd.mode == "no-wall" and cmd.wall is None
    assert cmd.w_radps == pytest.approx(-params.search_w_radps)  # arc toward the right
    assert cmd.v_mps <= params.search_v_mps


@pytest.mark.parametrize("name", list(_degenerate_scans()))
def test_degenerate_scan_holds_then_searches(name: str) -> None:
    scan = _degenerate_scans()[name]
    params = DVWParams()
    ctrl = DVWController(params)
    last = ctrl.compute_command(strategies.straight_wall_scan(1.0, 0.1))
    assert last.mode == "follow"
    for _ in range(params.hold_steps):
        cmd = ctrl.compute_command(scan)
        _assert_sane(cmd, params)
        assert cmd.mode == "hold"
        assert cmd.wall is last.wall  # the held wall is the command's wall
        # P terms of the held wall only: 0.3 * 0.1 + 0.2 * -(1.0 - 0.8)
        assert (cmd.v_right_mps - cmd.v_left_mps) / 2 == pytest.approx(0.03 - 0.04, abs=1e-12)
    for _ in range(3):
        cmd = ctrl.compute_command(scan)
        _assert_sane(cmd, params)
        assert cmd.mode == "search" and cmd.wall is None
    assert ctrl.compute_command(strategies.straight_wall_scan(1.0, 0.1)).mode == "follow"


def test_all_nan_front_stops_the_robot() -> None:
    # Unknown front beams must never make the robot faster: with none known it stops.
    scan = strategies.straight_wall_scan(0.8, 0.0)
    ranges = scan.ranges_m.copy()
    for a in FRONT_DEG:
        ranges[scan.beam_index(math.radians(a))] = math.nan
    cmd = DVWController().compute_command(LaserScan(scan.angle_min_rad, scan.angle_increment_rad, ranges, 0.0, 30.0))
    assert cmd.v_mps == 0.0 and cmd.d_front_m == pytest.approx(0.3)


# ---------------------------------------------------------------------- obstacles ahead
def test_dead_end_stops_and_turns_left_in_place() -> None:
    # Right wall at y = -0.8 and a wall 0.28 m ahead: d_o < r_safe -> v = 0, and the
    # virtual wall through the corner rises to the left -> turn left on the spot.
    scan = strategies.segments_scan([[-5.0, -0.8, 5.0, -0.8], [0.28, -5.0, 0.28, 5.0]])
    cmd = DVWController().compute_command(scan)
    assert cmd.v_mps == 0.0
    assert cmd.mode == "stop-turn"
    assert cmd.w_radps > 0.0
    assert cmd.v_left_mps == -cmd.v_right_mps


def test_thin_obstacle_seen_by_one_beam_stops_the_robot() -> None:
    # A pole 0.25 m ahead seen by the 0-degree beam only; eq. (3)'s mean alone would be
    # (0.8 / tan 18 + 0.25 + 5 cos 18) / 3 = 2.49 m (the -18 beam sees the right wall),
    # i.e. 0.47 m/s.
    scan = strategies.straight_wall_scan(0.8, 0.0)
    ranges = scan.ranges_m.copy()
    ranges[scan.beam_index(0.0)] = 0.25
    cmd = DVWController().compute_command(LaserScan(scan.angle_min_rad, scan.angle_increment_rad, ranges, 0.0, 30.0))
    assert cmd.v_mps == 0.0
    assert cmd.d_front_m == pytest.approx((0.8 / math.tan(math.radians(18)) + 0.25 + 5 * math.cos(math.radians(18))) / 3)


def test_speed_slows_linearly_toward_a_wall_ahead() -> None:
    # A wall perpendicular ahead at X (and a right wall 1.2 m away, which the -18 degree
    # beam would only reach at x = 1.2 / tan 18 = 3.69 m): d_o = X exactly -> eq. (8).
    for ahead in (0.5, 1.0, 2.0, 3.0):
        scan = strategies.segments_scan([[-5.0, -1.2, 10.0, -1.2], [ahead, -5.0, ahead, 5.0]])
        cmd = DVWController().compute_command(scan)
        assert cmd.d_front_m == pytest.approx(ahead, abs=1e-12)
        assert cmd.v_mps == pytest.approx((ahead - 0.3) / 4.7, abs=1e-12)
