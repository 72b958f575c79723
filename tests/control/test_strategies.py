"""Unit and property tests of control/strategies.py and the strategy-composed step."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from wallfollow import DVWController, DVWParams, LaserScan
from wallfollow.control import strategies as st
from wallfollow.control.dvw_plus import DVWPlusController
from wallfollow.control.registry import make_controller
from wallfollow.errors import ConfigError

SHARED = {"side": "right", "v_max_mps": 1.0, "axle_m": 0.3}


def plus(
    strategies: st.Strategies = st.DVW_PLUS, params: DVWParams | None = None, dt_s: float = 0.1
) -> DVWPlusController:
    """A composed controller at the paper's 0.1 s step."""
    return DVWPlusController(params if params is not None else DVWParams(), strategies, dt_s=dt_s)


def _wall_scan(d_m: float = 0.8, stamp_s: float | None = None, side: str = "right", tilt_rad: float = 0.0) -> LaserScan:
    """360-beam 5 m scan of an infinite straight wall at distance d on one side."""
    ang = np.deg2rad(np.arange(-180.0, 180.0))
    s = -1.0 if side == "right" else 1.0
    # Wall: points p with n . p = d, n = (sin(tilt) * -s ... ) -> normal pointing to the wall side.
    nx, ny = -math.sin(tilt_rad) * s * -1.0, s * math.cos(tilt_rad)
    with np.errstate(divide="ignore", invalid="ignore"):
        proj = np.cos(ang) * nx + np.sin(ang) * ny
        r = np.where(proj > 1e-9, d_m / proj, np.inf)
    r = np.where(r <= 5.0, r, np.inf)
    return LaserScan(float(ang[0]), float(np.deg2rad(1.0)), r, 0.05, 5.0, stamp_s=stamp_s)


# ---------------------------------------------------------------------- fits
@settings(max_examples=100, deadline=None)
@given(
    d=hs.floats(0.3, 4.0),
    theta=hs.floats(-1.4, 1.4),
    xs=hs.lists(hs.floats(-3.0, 3.0), min_size=2, max_size=12, unique=True),
)
def test_tls_recovers_a_line(d: float, theta: float, xs: list[float]) -> None:
    # Line y = tan(theta) x - d / cos(theta): a right wall at distance d, direction theta.
    a = math.tan(theta)
    b = -d / math.cos(theta)
    ys = [a * x + b for x in xs]
    if max(xs) - min(xs) < 1e-3:
        return
    fit = st.tls_fit(xs, ys, None, -1.0)
    assert fit.ok
    assert fit.distance_m == pytest.approx(d, abs=1e-7)
    assert fit.angle_rad == pytest.approx(theta, abs=1e-7)
    assert fit.residual_m == pytest.approx(0.0, abs=1e-7)


def test_ols_and_paper_fit_are_the_same_arithmetic() -> None:
    xs = [0.1, 0.5, 1.2, 2.0]
    ys = [-0.8, -0.82, -0.79, -0.81]
    f = st.LeastSquaresFit().fit(xs, ys, -1.0)
    from wallfollow.control import dvw_core

    flat = [v for p in zip(xs, ys, strict=True) for v in p]
    a, b, ok = dvw_core.fit_line(flat, 0, 4)
    assert ok and f.slope == a and f.intercept_m == b


@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_wall_dead_ahead_turns_away_from_the_wall_side(side: float) -> None:
    xs = [1.5, 1.5, 1.5]
    ys = [-0.5, 0.0, 0.5]
    assert not st.ols_fit(xs, ys).ok  # eq. (5) is singular here
    fit = st.tls_fit(xs, ys, None, side)
    assert fit.ok
    assert fit.angle_rad == pytest.approx(-side * math.pi / 2)
    assert fit.distance_m == pytest.approx(1.5)
    assert math.isfinite(fit.slope)


def test_huber_ignores_a_stray_point() -> None:
    xs = [0.0, 0.3, 0.6, 1.0, 1.5, 2.0, 2.6, 0.8]
    ys = [-0.8] * 7 + [-0.3]  # the last point: an obstacle edge 0.5 m off the wall
    plain = st.TotalLeastSquaresFit(huber_delta_m=0.0).fit(xs, ys, -1.0)
    robust = st.TotalLeastSquaresFit(huber_delta_m=0.05, iterations=5).fit(xs, ys, -1.0)
    assert abs(robust.distance_m - 0.8) < 0.5 * abs(plain.distance_m - 0.8)
    assert abs(robust.angle_rad) < 0.5 * abs(plain.angle_rad)


def test_too_few_points_is_no_fit() -> None:
    assert not st.tls_fit([1.0], [2.0], None, -1.0).ok
    assert not st.tls_fit([1.0, 1.0], [2.0, 2.0], None, -1.0).ok
    assert not st.TotalLeastSquaresFit().fit([], [], -1.0).ok


# ---------------------------------------------------------------------- speed
def _points_scan(ranges: dict[float, float]) -> LaserScan:
    """A 360-beam, 1-degree scan that sees nothing but the given ``{degrees: range}``."""
    r = np.full(360, np.inf)
    for deg, rng in ranges.items():
        r[round(deg) + 180] = rng
    return LaserScan(-math.pi, math.radians(1.0), r, 0.05, 5.0)


def test_corridor_ignores_the_followed_wall_and_sees_what_is_ahead() -> None:
    # A right wall at y = -0.8 seen by four beams; the corridor is |y| <= 0.32.
    wall = {a: 0.8 / math.sin(math.radians(-a)) for a in (-60.0, -45.0, -30.0, -15.0)}
    beside = _points_scan(wall)
    free, y = st.corridor_clearance(beside, *st.cone_beams(beside, 90.0), 0.32, 5.0)
    assert free == 5.0 and math.isnan(y)
    ahead = _points_scan({**wall, 2.0: 2.5})  # a point 2.5 m away, 0.087 m to the left
    free, y = st.corridor_clearance(ahead, *st.cone_beams(ahead, 90.0), 0.32, 5.0)
    assert free == pytest.approx(2.5 * math.cos(math.radians(2.0)))
    assert y == pytest.approx(2.5 * math.sin(math.radians(2.0)))
    behind = _points_scan({179.0: 1.0})  # behind the robot: x < 0 never blocks
    assert st.corridor_clearance(behind, *st.cone_beams(behind, 180.0), 0.32, 5.0)[0] == 5.0
    # The cone: beams beyond +-cone_deg are not read at all.
    side = _points_scan({80.0: 0.3})
    assert st.corridor_clearance(side, *st.cone_beams(side, 75.0), 0.32, 5.0)[0] == 5.0
    assert st.corridor_clearance(side, *st.cone_beams(side, 85.0), 0.32, 5.0)[0] == pytest.approx(
        0.3 * math.cos(math.radians(80.0))
    )


_KW = dict(v_max_mps=1.0, r_safe_m=0.3, ttc_s=1.2, decel_mps2=1.5, accel_mps2=1.5, lat_accel_mps2=1.2, axle_m=0.3)


@settings(max_examples=100, deadline=None)
@given(free=hs.floats(0.0, 6.0), extra=hs.floats(0.0, 3.0), dv=hs.floats(-0.5, 0.5), v_prev=hs.floats(0.0, 1.0))
def test_clearance_speed_is_bounded_and_monotone(free: float, extra: float, dv: float, v_prev: float) -> None:
    v1 = st.clearance_speed(free, dv, v_prev, 0.1, **_KW)
    v2 = st.clearance_speed(free + extra, dv, v_prev, 0.1, **_KW)
    assert 0.0 <= v1 <= v2 <= 1.0
    assert v1 <= v_prev + 0.15 + 1e-12  # the acceleration limit
    assert v1 * abs(2 * dv / 0.3) <= 1.2 + 1e-9  # the lateral-acceleration limit
    if free <= 0.3:
        assert v1 == 0.0


def test_clearance_speed_reaches_v_max_on_a_straight_wall() -> None:
    ctrl = plus(st.PAPER.replace(speed=st.ClearanceSpeed()))
    v = [ctrl.compute_command(_wall_scan(stamp_s=0.1 * k)).v_mps for k in range(20)]
    assert v[0] == pytest.approx(0.15)  # accelerating from rest at 1.5 m/s^2
    assert v[-1] == pytest.approx(1.0)  # the paper's law stops at 0.803 here
    paper = DVWController(DVWParams()).compute_command(_wall_scan())
    assert paper.v_mps == pytest.approx(0.803, abs=1e-3)


def test_clearance_speed_stops_for_an_obstacle_in_the_corridor() -> None:
    scan = _wall_scan()
    r = scan.ranges_m.copy()
    r[180] = 0.25  # straight ahead, inside r_safe
    blocked = LaserScan(scan.angle_min_rad, scan.angle_increment_rad, r, 0.05, 5.0)
    ctrl = plus()
    assert ctrl.compute_command(blocked).v_mps == 0.0
    r2 = scan.ranges_m.copy()
    r2[180] = -math.inf  # too close to measure
    assert plus().compute_command(
        LaserScan(scan.angle_min_rad, scan.angle_increment_rad, r2, 0.05, 5.0)).v_mps == 0.0


def test_an_error_reading_does_not_open_the_corridor() -> None:
    scan = _wall_scan()
    r = scan.ranges_m.copy()
    r[178:183] = 1.0  # a box 1 m ahead
    r[180] = math.nan  # and the beam in its middle failed
    ctrl = plus(st.PAPER.replace(speed=st.ClearanceSpeed(accel_mps2=100.0)))
    cmd = ctrl.compute_command(LaserScan(scan.angle_min_rad, scan.angle_increment_rad, r, 0.05, 5.0))
    assert cmd.d_front_m == pytest.approx(1.0, abs=0.01)


# ---------------------------------------------------------------------- derivative
def test_filtered_rate() -> None:
    assert st.filtered_rate(1.0, 0.0, 0.0, 0.1, 0.0) == pytest.approx(10.0)
    assert st.filtered_rate(1.0, 0.0, 0.0, 0.1, 0.1) == pytest.approx(5.0)
    r = 0.0
    for _ in range(200):
        r = st.filtered_rate(1.0, 0.9, r, 0.1, 0.3)
    assert r == pytest.approx(1.0)


def _drift_scans(n: int, period_s: float) -> list[LaserScan]:
    """Scans of a wall drifting at a constant rate: d = 0.6 + 0.2 t m, tilt = 0.1 t rad."""
    out = []
    for k in range(n):
        t = k * period_s
        out.append(_wall_scan(0.6 + 0.2 * t, stamp_s=round(t, 9), tilt_rad=0.1 * t))
    return out


def test_rate_with_no_filter_equals_the_papers_step_difference_at_its_step() -> None:
    paper = DVWController(DVWParams())
    rate = plus(st.PAPER.replace(derivative=st.FilteredRate(tau_s=0.0)))
    for scan in _drift_scans(10, 0.1):
        a = paper.compute_command(scan)
        b = rate.compute_command(scan)
        assert b.w_radps == pytest.approx(a.w_radps, abs=1e-9)
        assert b.v_mps == a.v_mps


def test_rate_does_not_depend_on_the_scan_rate() -> None:
    """The same drifting wall scanned at 10 Hz and at 5 Hz (each 5 Hz scan used for two
    0.1 s control steps): the rate's command at a common scan time is the same, the
    paper's differs (its D term doubles at half the scan rate, then reads 0)."""

    def run(strategies: st.Strategies | None, period_s: float, n: int) -> list[float]:
        ctrl = DVWController(DVWParams()) if strategies is None else plus(strategies)
        repeats = round(period_s / 0.1)
        return [ctrl.compute_command(s).w_radps for s in _drift_scans(n, period_s) for _ in range(repeats)]

    rate = st.PAPER.replace(derivative=st.FilteredRate(tau_s=0.0))
    fast, slow = run(rate, 0.1, 12), run(rate, 0.2, 6)
    for k in (4, 5, 8, 9):  # t = 0.4, 0.5, 0.8, 0.9 s; slow holds the 0.4 / 0.8 s scan
        ref = fast[k - (k % 2)]
        assert slow[k] == pytest.approx(ref, abs=1e-9)
    pf, ps = run(None, 0.1, 12), run(None, 0.2, 6)
    assert abs(ps[4] - pf[4]) > 1e-3  # the paper's D term doubles on a fresh scan
    assert ps[4] != ps[5]  # and reads 0 on the repeated one


# ---------------------------------------------------------------------- lost wall
def test_arc_recovery_phases() -> None:
    kw = dict(hold_s=0.3, arc_v_mps=0.5, arc_radius_m=0.8, timeout_s=2.0, turn_w_radps=0.6)
    assert st.arc_recovery(0.2, 1.0, -1.0, **kw)[0] == "hold"
    phase, v, w = st.arc_recovery(1.0, 1.0, -1.0, **kw)
    assert phase == "search" and v == 0.5 and w == pytest.approx(-0.5 / 0.8)
    assert st.arc_recovery(1.0, 0.2, -1.0, **kw)[1] == 0.2  # the speed strategy's limit wins
    assert st.arc_recovery(2.4, 1.0, 1.0, **kw) == ("turn-in-place", 0.0, 0.6)
    assert st.arc_recovery(1e6, 1.0, 1.0, **kw) == ("turn-in-place", 0.0, 0.6)  # approach_v 0: for good


def test_arc_recovery_turns_one_revolution_then_approaches() -> None:
    kw = dict(hold_s=0.3, arc_v_mps=0.5, arc_radius_m=0.8, timeout_s=2.0, turn_w_radps=0.5, approach_v_mps=0.3)
    rev_s = 2 * math.pi / 0.5
    assert st.arc_recovery(2.3 + rev_s - 0.01, 1.0, -1.0, **kw) == ("turn-in-place", 0.0, -0.5)
    assert st.arc_recovery(2.3 + rev_s + 0.01, 1.0, -1.0, **kw) == ("approach", 0.3, 0.0)
    assert st.arc_recovery(2.3 + rev_s + 0.01, 0.1, -1.0, **kw)[1] == 0.1
    assert st.arc_recovery(1e6, 1.0, -1.0, **{**kw, "approach_v_mps": 0.0})[0] == "turn-in-place"


def test_approach_holds_the_nearest_return_at_45_degrees_on_the_wall_side() -> None:
    w, drive = st.approach_turn(math.radians(-45.0), -1.0, 0.6)
    assert w == pytest.approx(0.0, abs=1e-12) and drive
    w, drive = st.approach_turn(math.radians(-30.0), -1.0, 0.6)
    assert w == pytest.approx(2 * math.radians(15.0)) and drive  # turn left: bring it back to -45
    w, drive = st.approach_turn(math.radians(90.0), -1.0, 0.6)
    assert w == 0.6 and not drive  # far off: turn in place first, at most turn_w
    w, drive = st.approach_turn(math.radians(45.0), 1.0, 0.6)  # left wall: +45 deg
    assert w == pytest.approx(0.0, abs=1e-12) and drive
    assert st.approach_turn(math.nan, -1.0, 0.6) == (0.0, True)  # nothing in range: straight on


def test_blocked_turn_rules() -> None:
    # Eq. (12) barely turns and the blocker is on the right: turn left at w_min, and keep it.
    assert st.blocked_turn(0.01, -0.3, -1.0, 0.0, 0.5) == (0.5, 1.0)
    assert st.blocked_turn(-0.6, -0.3, -1.0, 1.0, 0.5) == (0.5, 1.0)  # latched: never back toward it
    assert st.blocked_turn(0.9, -0.3, -1.0, 1.0, 0.5) == (0.9, 1.0)  # agrees and turns harder: keep it
    assert st.blocked_turn(0.0, 0.3, -1.0, 0.0, 0.5) == (-0.5, -1.0)  # blocker on the left: turn right
    # Dead ahead: eq. (12)'s own direction if it turns, else away from the wall side.
    assert st.blocked_turn(-0.7, 0.0, -1.0, 0.0, 0.5) == (-0.7, -1.0)
    assert st.blocked_turn(0.0, 0.02, -1.0, 0.0, 0.5) == (0.5, 1.0)
    assert st.blocked_turn(0.0, 0.02, 1.0, 0.0, 0.5) == (-0.5, -1.0)
    assert st.blocked_turn(0.01, -0.3, -1.0, 0.0, 0.0) == (0.01, 0.0)  # w_min 0: eq. (12) untouched


def test_blocked_corridor_turns_the_controller_away_from_the_blocker() -> None:
    # A right wall at 1.0 m and a point 0.28 m ahead, 0.3 m to the right: v = 0.
    scan = _wall_scan(1.0)
    ranges = scan.ranges_m.copy()
    k = scan.beam_index(math.atan2(-0.3, 0.28))
    ranges[k] = math.hypot(0.28, 0.3)
    blocked = LaserScan(scan.angle_min_rad, scan.angle_increment_rad, ranges, 0.05, 5.0)
    # Eq. (12) on the fitted line barely turns here; the blocked turn makes it turn.
    line_pd = st.DVW_PLUS.replace(measure=st.FittedLine(), steer=st.PaperPD())
    for strategies in (st.DVW_PLUS, line_pd):
        cmd = plus(strategies).compute_command(blocked)
        assert cmd.v_mps == 0.0 and cmd.mode == "stop-turn" and cmd.w_radps >= 0.5
    off = line_pd.replace(speed=st.ClearanceSpeed(blocked_turn_w_radps=0.0))
    assert plus(off, DVWParams(stop_turn_w_radps=0.0)).compute_command(blocked).w_radps < 0.5
    # The shared stop turn alone also turns it away from the (right) wall.
    assert plus(off).compute_command(blocked).w_radps == pytest.approx(0.5)


def test_controller_recovery_is_bounded_and_ends_turning_in_place() -> None:
    ctrl = plus()
    ctrl.compute_command(_wall_scan(stamp_s=0.0))
    empty = LaserScan(-math.pi, math.radians(1.0), np.full(360, np.inf), 0.05, 5.0)
    modes = [ctrl.compute_command(empty) for _ in range(120)]
    names = [c.mode for c in modes]
    assert names[:3] == ["hold"] * 3
    assert names[3] == "search" and modes[3].w_radps < 0  # an arc to the right wall side
    assert names[-1] == "turn-in-place" and modes[-1].v_mps == 0.0 and modes[-1].w_radps < 0
    assert names.count("search") == 80  # timeout 8 s at 0.1 s


# ---------------------------------------------------------------------- composition
def _as_tuple(cmd):  # type: ignore[no-untyped-def]
    wall = None if cmd.wall is None else (
        cmd.wall.slope, cmd.wall.intercept_m, cmd.wall.distance_m, cmd.wall.angle_rad,
        cmd.wall.points_xy.tobytes(), cmd.wall.residual_m,
    )  # fmt: skip
    return (cmd.v_mps, cmd.w_radps, cmd.v_left_mps, cmd.v_right_mps, cmd.mode, wall, cmd.d_front_m)


def test_paper_strategies_are_the_paper_bit_for_bit() -> None:
    a = DVWController(DVWParams())
    b = plus(st.PAPER)
    empty = LaserScan(-math.pi, math.radians(1.0), np.full(360, np.inf), 0.05, 5.0)
    for scan in [*_drift_scans(6, 0.1), *[empty] * 8, *_drift_scans(3, 0.1)]:  # follow, hold, search, follow
        assert _as_tuple(b.compute_command(scan)) == _as_tuple(a.compute_command(scan))


def _any_360_ranges(seed: int) -> np.ndarray:
    """360 ranges: about half the beams a special value (inf, -inf, NaN or 0), the rest
    floats in [-1, 8], some exactly -1, 8 or the scan's limits 0.05 and 5. numpy draws
    them from a Hypothesis seed: 360 Hypothesis draws per scan took nearly all of the
    property's time."""
    rng = np.random.default_rng(seed)
    value = rng.uniform(-1.0, 8.0, 360)
    edge = rng.random(360) < 0.05
    value[edge] = rng.choice([-1.0, 8.0, 0.05, 5.0], int(edge.sum()))
    special = rng.choice([math.inf, -math.inf, math.nan, 0.0], 360)
    return np.where(rng.random(360) < 0.5, special, value)


@settings(max_examples=100, deadline=None)
@given(
    ranges=hs.lists(
        hs.builds(_any_360_ranges, hs.integers(0, 2**64 - 1)),
        min_size=1, max_size=8,
    ),
    side=hs.sampled_from(["right", "left"]),
)
def test_paper_strategies_are_the_paper_on_any_scans(ranges: list[np.ndarray], side: str) -> None:
    a = DVWController(DVWParams(side=side))
    b = plus(st.PAPER, DVWParams(side=side))
    for r in ranges:
        scan = LaserScan(-math.pi, math.radians(1.0), np.array(r), 0.05, 5.0)
        assert _as_tuple(b.compute_command(scan)) == _as_tuple(a.compute_command(scan))


def test_swapping_only_the_lost_wall_changes_nothing_while_a_wall_is_fitted() -> None:
    """Swapping only the lost-wall strategy changes nothing while a wall is fitted."""
    paper = DVWController(DVWParams())
    composed = plus(st.PAPER.replace(speed=st.PaperSpeed(), lost_wall=st.ArcRecovery()))
    for scan in _drift_scans(6, 0.1):
        ca, cb = paper.compute_command(scan), composed.compute_command(scan)
        assert cb.v_mps == ca.v_mps
        assert cb.w_radps == pytest.approx(ca.w_radps, abs=1e-12)
        assert cb.mode == ca.mode


@settings(max_examples=150, deadline=None)
@given(
    ranges=hs.lists(
        hs.one_of(hs.floats(-1.0, 8.0), hs.sampled_from([math.inf, -math.inf, math.nan, 0.0])),
        min_size=3, max_size=400,
    ),
    fov=hs.floats(0.5, 2 * math.pi),
    side=hs.sampled_from(["right", "left"]),
)
def test_dvw_plus_command_is_always_finite_and_bounded(ranges: list[float], fov: float, side: str) -> None:
    n = len(ranges)
    inc = fov / n
    scan = LaserScan(-fov / 2, inc, np.array(ranges), 0.05, 5.0)
    ctrl = make_controller("dvw-plus", side=side, v_max_mps=1.0, axle_m=0.3, dt_s=0.1)
    for _ in range(3):
        cmd = ctrl.compute_command(scan)
        assert math.isfinite(cmd.v_mps) and math.isfinite(cmd.w_radps)
        assert 0.0 <= cmd.v_mps <= 1.0
        assert cmd.v_left_mps == pytest.approx(cmd.v_mps - cmd.w_radps * 0.15)
        assert cmd.mode in DVWPlusController.mode_names


def test_dvw_plus_mirrors_exactly() -> None:
    right = plus(params=DVWParams(side="right"))
    left = plus(params=DVWParams(side="left"))
    for scan in _drift_scans(6, 0.1):
        cr = right.compute_command(scan)
        cl = left.compute_command(scan.mirrored())
        assert cl.v_mps == pytest.approx(cr.v_mps, abs=1e-12)
        assert cl.w_radps == pytest.approx(-cr.w_radps, abs=1e-12)
        assert cl.mode == cr.mode


# ---------------------------------------------------------------------- config
def test_strategies_round_trip_and_errors() -> None:
    d = st.DVW_PLUS.to_dict()
    assert st.Strategies.from_dict(d) == st.DVW_PLUS
    assert st.Strategies.from_dict({}) == st.PAPER and st.PAPER.is_paper and not st.DVW_PLUS.is_paper
    with pytest.raises(ConfigError) as e:
        st.Strategies.from_dict({"fit": {"kind": "ransac"}}, source="x.yaml")
    assert e.value.field == "fit.kind" and e.value.source == "x.yaml"
    with pytest.raises(ConfigError) as e:
        st.Strategies.from_dict({"speed": {"kind": "clearance", "ttc": 1.0}})
    assert e.value.field == "speed.ttc"
    with pytest.raises(ConfigError) as e:
        st.Strategies.from_dict({"speed": {"kind": "clearance", "ttc_s": -1.0}})
    assert e.value.field == "speed.ttc_s"
    with pytest.raises(ConfigError) as e:
        st.Strategies.from_dict({"gains": {"kind": "x"}})
    assert e.value.field == "gains"
    with pytest.raises(ConfigError):
        st.TotalLeastSquaresFit(iterations=1.5)
    with pytest.raises(ConfigError):
        st.ClearanceSpeed(cone_deg=120.0)
    with pytest.raises(ConfigError):
        st.Strategies(fit=st.PaperSpeed())  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        DVWPlusController(DVWParams(), {"fit": "tls"}, dt_s=0.1)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        DVWPlusController({"side": "left"}, dt_s=0.1)  # type: ignore[arg-type]
    for bad in (0.0, -0.1, math.nan, math.inf, True, "0.1"):
        with pytest.raises(ConfigError) as e:
            DVWPlusController(DVWParams(), st.DVW_PLUS, dt_s=bad)  # type: ignore[arg-type]
        assert e.value.field == "dt_s"


def test_dt_s_changes_nothing_in_paper_mode_and_drives_the_rate_of_unstamped_scans() -> None:
    scans = [_wall_scan(0.6 + 0.02 * k, tilt_rad=0.01 * k) for k in range(6)]  # no stamps

    def commands(name: str, dt_s: float) -> list[tuple[float, float, str]]:
        ctrl = make_controller(name, **SHARED, dt_s=dt_s)
        return [(c.v_mps, c.w_radps, c.mode) for c in map(ctrl.compute_command, scans)]

    assert commands("dvw", 0.05) == commands("dvw", 0.1) == commands("dvw", 0.2)
    fast, slow = commands("dvw-plus", 0.05), commands("dvw-plus", 0.1)
    assert fast[0][1] == slow[0][1]  # no rate yet on the first scan
    assert fast[0][0] == pytest.approx(0.5 * slow[0][0])  # the accel limit counts dt_s too
    assert all(abs(f[1] - s[1]) > 1e-6 for f, s in zip(fast[2:], slow[2:], strict=True))
    # The same change in half the time is twice the rate: check it on the D term alone.
    only_d = DVWParams(kp_theta=0.0, kp_d=0.0)
    rate = st.PAPER.replace(derivative=st.FilteredRate(tau_s=0.0))
    a = plus(rate, only_d, dt_s=0.05)
    b = plus(rate, only_d, dt_s=0.1)
    wa = [a.compute_command(sc).w_radps for sc in scans[:2]][1]
    wb = [b.compute_command(sc).w_radps for sc in scans[:2]][1]
    assert wa == pytest.approx(2.0 * wb, rel=1e-9) and wb != 0.0
    with pytest.raises(ConfigError) as e:
        make_controller("dvw-plus", **SHARED, dt_s=0.0)
    assert e.value.field == "dt_s"


def test_the_runner_passes_the_profiles_control_step(monkeypatch: pytest.MonkeyPatch) -> None:
    import dataclasses

    from wallfollow.control import registry
    from wallfollow.runs.episode import run
    from wallfollow.runs.profiles import get_profile
    from wallfollow.runs.spec import resolve_episode

    seen: list[float] = []
    real = registry.make_controller

    def spy(name: str, **kwargs: object):  # type: ignore[no-untyped-def]
        seen.append(kwargs["dt_s"])  # type: ignore[arg-type]
        return real(name, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(registry, "make_controller", spy)
    prof = dataclasses.replace(get_profile("paper-sim"), dt_s=0.05)
    result = run(resolve_episode("pillar", "dvw-plus", prof, seed=0, duration_s=0.5))
    assert seen == [0.05] and len(result.trace.t_s) == 10


def test_registry_builds_dvw_plus() -> None:
    ctrl = make_controller("dvw-plus", side="left", v_max_mps=0.6, axle_m=0.3, dt_s=0.1)
    assert isinstance(ctrl, DVWPlusController)
    assert ctrl.strategies == st.DVW_PLUS and ctrl.params.side == "left" and ctrl.params.v_max_mps == 0.6
    ctrl.reset()
    assert "DVWPlusController" in repr(ctrl)
    rate = st.PAPER.replace(derivative=st.FilteredRate())
    assert make_controller("dvw-plus", **SHARED, strategies=rate, dt_s=0.1).strategies == rate  # type: ignore[union-attr]


def test_paper_dvw_takes_no_strategies() -> None:
    for strategies in (st.PAPER, st.DVW_PLUS):
        with pytest.raises(ConfigError) as e:
            make_controller("dvw", **SHARED, strategies=strategies, dt_s=0.1)
        assert e.value.field == "strategies"


# ---------------------------------------------------------------------- measure and steer
def _points(scan: LaserScan, side: float) -> tuple[np.ndarray, np.ndarray]:
    idx, cos, sin = st.side_beams(scan, side)
    r = scan.ranges_m[idx]
    ok = np.isfinite(r)
    return r[ok] * cos[ok], r[ok] * sin[ok]


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("tilt_deg", [-20.0, 0.0, 15.0])
def test_nearest_surface_of_a_straight_wall_is_its_distance_and_direction(side: str, tilt_deg: float) -> None:
    s = -1.0 if side == "right" else 1.0
    tilt = math.radians(tilt_deg)
    xs, ys = _points(_wall_scan(0.8, side=side, tilt_rad=tilt), s)
    d, theta = st.nearest_surface(xs, ys, 0.0, s, 6, 0.25)
    assert d == pytest.approx(0.8, abs=2e-3)
    # The wall's direction relative to the heading: the paper's theta for that wall.
    expected = st.ols_fit(xs[np.abs(xs) < 3.0].tolist(), ys[np.abs(xs) < 3.0].tolist()).angle_rad
    assert theta == pytest.approx(expected, abs=1e-2)


def test_the_probe_ahead_sees_an_inner_corner_first() -> None:
    # A right wall at y = -0.8 and a wall across the way at x = 1.2.
    ang = np.deg2rad(np.arange(-180.0, 180.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        to_side = np.where(np.sin(ang) < -1e-9, -0.8 / np.sin(ang), np.inf)
        to_front = np.where(np.cos(ang) > 1e-9, 1.2 / np.cos(ang), np.inf)
    r = np.minimum(to_side, to_front)
    scan = LaserScan(float(ang[0]), float(np.deg2rad(1.0)), np.where(r <= 5.0, r, np.inf), 0.05, 5.0)
    xs, ys = _points(scan, -1.0)
    d0, th0 = st.nearest_surface(xs, ys, 0.0, -1.0, 6, 0.25)
    assert d0 == pytest.approx(0.8, abs=1e-3) and th0 == pytest.approx(0.0, abs=1e-2)
    d, th = st.nearest_surface(xs, ys, 0.6, -1.0, 6, 0.25)
    # From 0.6 m ahead the wall across is nearer (0.6 m) and runs at +90 degrees: turn left.
    assert d == pytest.approx(0.6, abs=1e-3) and th == pytest.approx(0.5 * math.pi, abs=1e-2)


def test_a_thin_wall_seen_end_on_is_as_far_as_its_end() -> None:
    # A door leaf along x, from (-1.2, -1.1) back to (-2.1, -1.1): it points past the
    # probe, whose perpendicular distance to its extended line is 1.1 m, though its end
    # is 1.63 m away; the robot must not swerve from a wall that ends behind it.
    xs = np.linspace(-2.1, -1.2, 19)
    ys = np.full_like(xs, -1.1)
    d, th = st.nearest_surface(xs[::-1].copy(), ys, 0.0, -1.0, 6, 0.25)
    assert d == pytest.approx(math.hypot(1.2, 1.1), abs=1e-6)
    assert th == pytest.approx(math.atan2(-1.1, -1.2) + 0.5 * math.pi, abs=1e-6)
    # Beside its middle (within 45 degrees of its normal) the line's distance stands.
    d, _ = st.nearest_surface(xs[::-1].copy(), ys, -1.9, -1.0, 6, 0.25)
    assert d == pytest.approx(1.1, abs=1e-6)
    d, _ = st.nearest_surface(xs[::-1].copy(), ys, -0.7, -1.0, 6, 0.25)  # 0.5 m past its end
    assert d == pytest.approx(1.1, abs=1e-6)
    # end_on_deg 90 keeps the extended line always (the ablation's "- end-on rule").
    d, _ = st.nearest_surface(xs[::-1].copy(), ys, 0.0, -1.0, 6, 0.25, math.tan(math.radians(90.0)))
    assert d == pytest.approx(1.1, abs=1e-6)
    with pytest.raises(ConfigError) as e:
        st.NearestSurface(end_on_deg=91.0)
    assert e.value.field == "measure.end_on_deg"
    with pytest.raises(ConfigError):
        st.NearestSurface(end_on_deg=0.0)


def test_nearest_surface_measure_moves_its_probe_with_the_speed() -> None:
    # Heading 10 degrees away from a right wall: the probe ahead is farther from it.
    scan = _wall_scan(0.8, tilt_rad=math.radians(10.0))
    law = st.NearestSurface(lookahead_m=0.2, lookahead_s=0.5).bind(DVWParams(), 0.1)
    line = st.LineFit(False, math.nan, math.nan, math.nan, math.nan, math.nan)
    slow = law.measure(scan, line, 0.0)
    fast = law.measure(scan, line, 1.0)
    assert slow.ok and fast.ok
    assert slow.distance_m == pytest.approx(0.8 + 0.2 * math.sin(math.radians(10.0)), abs=3e-3)
    assert fast.distance_m == pytest.approx(0.8 + 0.7 * math.sin(math.radians(10.0)), abs=3e-3)
    assert not law.measure(LaserScan(-math.pi, math.radians(1.0), np.full(360, np.inf), 0.05, 5.0), line, 0.0).ok
    assert st.FittedLine().bind(DVWParams(), 0.1).measure(scan, line, 1.0).ok is False


def test_nearest_surface_probe_leads_by_the_drive_delay() -> None:
    # A drive that acts 0.2 s late: the probe leads by another 0.2 s of way per m/s.
    scan = _wall_scan(0.8, tilt_rad=math.radians(10.0))
    line = st.LineFit(False, math.nan, math.nan, math.nan, math.nan, math.nan)
    late = DVWParams(drive_delay_s=0.2)
    led = st.NearestSurface(lookahead_m=0.2, lookahead_s=0.3, delay_lead=1.0).bind(late, 0.1)
    got = led.measure(scan, line, 1.0)
    assert got.probe_x_m == pytest.approx(0.7)
    assert got.distance_m == pytest.approx(0.8 + 0.7 * math.sin(math.radians(10.0)), abs=3e-3)
    # Without the lead, or on an ideal drive, the probe is the speed's alone.
    assert st.NearestSurface(lookahead_m=0.2, lookahead_s=0.3).bind(late, 0.1).measure(
        scan, line, 1.0
    ).probe_x_m == pytest.approx(0.5)
    ideal = st.NearestSurface(lookahead_m=0.2, lookahead_s=0.3, delay_lead=1.0).bind(DVWParams(), 0.1)
    assert ideal.measure(scan, line, 1.0).probe_x_m == pytest.approx(0.5)
    with pytest.raises(ConfigError) as e:
        st.NearestSurface(delay_lead=-1.0)
    assert e.value.field == "measure.delay_lead"


def test_fixed_gain_softens_its_distance_gain_with_the_drive_delay() -> None:
    assert st.delay_softened_gain(4.0, 5.0, 0.0) == 4.0
    assert st.delay_softened_gain(4.0, 5.0, 0.2) == pytest.approx(2.0)
    assert st.delay_softened_gain(4.0, 0.0, 0.2) == 4.0
    law = st.FixedGainPD(k_d_per_m2=4.0, delay_soften_per_s=5.0)
    # dv = (axle / 2) k_d d1 at v_ref, theta 0: the late drive gets half the gain.
    assert law.bind(DVWParams(), 0.1).delta_v(0.0, 0.0, 0.1, 0.0, 1.0) == pytest.approx(0.15 * 0.4)
    assert law.bind(DVWParams(drive_delay_s=0.2), 0.1).delta_v(0.0, 0.0, 0.1, 0.0, 1.0) == pytest.approx(
        0.15 * 0.2
    )
    with pytest.raises(ConfigError) as e:
        st.FixedGainPD(delay_soften_per_s=-0.1)
    assert e.value.field == "steer.delay_soften_per_s"


def test_clearance_speed_lowers_its_lateral_limit_with_the_drive_delay() -> None:
    # A free corridor and a hard turn (dv 0.3 m/s: w = 2 dv / axle): the lateral term
    # decides, lat_accel / w on an ideal drive, half of it on a 0.2 s late drive.
    scan = LaserScan(-math.pi, math.radians(1.0), np.full(360, np.inf), 0.05, 5.0)
    spd = st.ClearanceSpeed(lat_accel_mps2=1.2, accel_mps2=100.0, lat_delay_soften_per_s=5.0)
    ideal, late = DVWParams(), DVWParams(drive_delay_s=0.2)
    w = 2.0 * 0.3 / ideal.axle_m
    for params, want in ((ideal, 1.2 / w), (late, 0.6 / w)):
        law = spd.bind(params, 0.1)
        law.finish(params.v_max_mps, 0.0, False)  # at speed: the accel limit is not the one
        v, _ = law.speed(scan, 0.3)
        assert v == pytest.approx(min(want, params.v_max_mps))
    # 0 keeps the limit whatever the delay.
    plain = st.ClearanceSpeed(lat_accel_mps2=1.2, accel_mps2=100.0).bind(late, 0.1)
    plain.finish(late.v_max_mps, 0.0, False)
    assert plain.speed(scan, 0.3)[0] == pytest.approx(min(1.2 / w, late.v_max_mps))
    assert st.DVW_PLUS.speed.lat_delay_soften_per_s == 5.0
    with pytest.raises(ConfigError) as e:
        st.ClearanceSpeed(lat_delay_soften_per_s=-0.1)
    assert e.value.field == "speed.lat_delay_soften_per_s"


def test_dvw_plus_preset_on_a_late_drive_takes_a_longer_probe_and_softer_gain() -> None:
    # The 0.2 s delay of paper-robot: a 0.6 s probe and a gain of 2, on an ideal drive
    # a 0.45 s probe and a gain of 4.
    late = DVWParams(drive_delay_s=0.2)
    m, g = st.DVW_PLUS.measure, st.DVW_PLUS.steer
    assert isinstance(m, st.NearestSurface) and isinstance(g, st.FixedGainPD)
    assert m.lookahead_s + m.delay_lead * late.drive_delay_s == pytest.approx(0.6)
    assert st.delay_softened_gain(g.k_d_per_m2, g.delay_soften_per_s, late.drive_delay_s) == pytest.approx(2.0)
    assert (m.lookahead_s, g.k_d_per_m2) == (0.45, 4.0)


def test_path_turn_scales_the_distance_gain_with_the_speed() -> None:
    assert st.path_turn(0.0, 0.1, 1.0, 3.0, 2.5) == pytest.approx(0.3)
    assert st.path_turn(0.0, 0.1, 0.5, 3.0, 2.5) == pytest.approx(0.15)
    assert st.path_turn(0.2, 0.0, 0.5, 3.0, 2.5) == pytest.approx(0.5)
    p = DVWParams()
    sched = st.SpeedScheduledPD(k_d_per_m2=3.0, k_theta_per_s=2.5, v_min_mps=0.2).bind(p, 0.1)
    fixed = st.FixedGainPD(k_d_per_m2=3.0, k_theta_per_s=2.5, v_ref_mps=1.0).bind(p, 0.1)
    # dv = w axle / 2; the D inputs are not read.
    assert sched.delta_v(0.0, 9.0, 0.1, 9.0, 0.5) == pytest.approx(0.15 * 0.15)
    assert sched.delta_v(0.0, 0.0, 0.1, 0.0, 0.0) == pytest.approx(0.15 * 0.06)  # at v_min
    assert fixed.delta_v(0.0, 0.0, 0.1, 0.0, 0.5) == pytest.approx(0.15 * 0.3)
    paper = st.PaperPD().bind(p, 0.1)
    assert paper.delta_v(0.1, 0.01, -0.2, 0.02, 0.7) == 0.3 * 0.1 + 0.05 * 0.01 + 0.2 * -0.2 + 0.35 * 0.02


def test_measure_and_steer_reject_bad_numbers() -> None:
    for bad in ({"lookahead_m": -0.1}, {"lookahead_s": math.nan}, {"window_beams": 0}, {"window_m": 0.0}):
        with pytest.raises(ConfigError) as e:
            st.NearestSurface(**bad)  # type: ignore[arg-type]
        assert e.value.field == f"measure.{next(iter(bad))}"
    with pytest.raises(ConfigError) as e:
        st.SpeedScheduledPD(k_d_per_m2=0.0)
    assert e.value.field == "steer.k_d_per_m2"
    with pytest.raises(ConfigError) as e:
        st.Strategies.from_dict({"steer": {"kind": "scheduled", "gain": 1.0}})
    assert e.value.field == "steer.gain"
    d = {"measure": {"kind": "nearest", "lookahead_s": 0.6}, "steer": {"kind": "fixed", "v_ref_mps": 0.6}}
    got = st.Strategies.from_dict(d)
    assert got.measure == st.NearestSurface(lookahead_s=0.6) and got.steer == st.FixedGainPD(v_ref_mps=0.6)
