"""The DVW core functions against numbers computed by hand (eqs. 3, 5, 7, 8, 9-12),
the mode sequence of ``dvw_step``, and the numba-compiled core against the Python one."""

from __future__ import annotations

import math

import numpy as np
import pytest
import strategies
from hypothesis import given, settings
from hypothesis import strategies as st

from wallfollow import DVWParams
from wallfollow.control import dvw_core as core
from wallfollow.control.dvw import beam_tables

INF = math.inf
NAN = math.nan
COS18 = math.cos(math.radians(18.0))
R_SAFE = 0.3
CLIP = 5.0


# ---------------------------------------------------------------------- eq. (3) front
@pytest.mark.parametrize(
    ("r", "expected"),
    [
        (2.0, 2.0),  # a measurement
        (7.0, 5.0),  # a measurement beyond the clip
        (INF, 5.0),  # no return
        (35.0, 5.0),  # finite above range_max (30): nothing within range
        (-INF, 0.0),  # too close to measure
        (0.05, NAN),  # finite below range_min (0.1): unknown
        (-1.0, NAN),
        (0.0, NAN),
        (NAN, NAN),  # an error
    ],
)
def test_front_reading_rules(r: float, expected: float) -> None:
    got = core.front_reading(r, 0.1, 30.0, CLIP)
    if math.isnan(expected):
        assert math.isnan(got)
    else:
        assert got == expected


def test_front_distance_wall_straight_ahead() -> None:
    # A wall perpendicular to the heading 2 m ahead: every beam projects to 2 m.
    ranges = [2.0 / COS18, 2.0, 2.0 / COS18]
    d_o, blocked = core.front_distance(ranges, 0.0, 30.0, [0, 1, 2], [COS18, 1.0, COS18], CLIP, R_SAFE)
    assert d_o == pytest.approx(2.0, abs=1e-12)
    assert not blocked


def test_front_distance_open_space_is_clipped() -> None:
    # 5 * (cos 18 + 1 + cos 18) / 3 = 5 * 2.902113032590307 / 3
    d_o, blocked = core.front_distance([INF, INF, INF], 0.0, 30.0, [0, 1, 2], [COS18, 1.0, COS18], CLIP, R_SAFE)
    assert d_o == pytest.approx(4.836855054317178, abs=1e-12)
    assert not blocked


def test_front_distance_unknown_takes_the_smallest_known() -> None:
    # NaN is unknown: it takes the smallest known reading (2.0), projected on its beam.
    d_o, _ = core.front_distance([NAN, 2.0, 3.0], 0.0, 30.0, [0, 1, 2], [COS18, 1.0, COS18], CLIP, R_SAFE)
    assert d_o == pytest.approx((2.0 * COS18 + 2.0 + 3.0 * COS18) / 3.0, abs=1e-12)
    # A beam outside the field of view (-1) is unknown as well.
    d_o, _ = core.front_distance([2.0, 3.0], 0.0, 30.0, [-1, 0, 1], [COS18, 1.0, COS18], CLIP, R_SAFE)
    assert d_o == pytest.approx((2.0 * COS18 + 2.0 + 3.0 * COS18) / 3.0, abs=1e-12)


def test_front_distance_unknown_is_never_faster_than_no_return() -> None:
    args = (0.0, 30.0, [0, 1, 2], [COS18, 1.0, COS18], CLIP, R_SAFE)
    clear, _ = core.front_distance([4.0, INF, 4.0], *args)
    unknown, _ = core.front_distance([4.0, NAN, 4.0], *args)
    assert unknown == pytest.approx((4.0 * COS18 + 4.0 + 4.0 * COS18) / 3.0, abs=1e-12)
    assert unknown < clear  # clear: (4 cos18 + 5 + 4 cos18) / 3


def test_front_distance_all_unknown_is_r_safe() -> None:
    d_o, blocked = core.front_distance([NAN, -1.0, 0.01], 0.05, 30.0, [0, 1, 2], [COS18, 1.0, COS18], CLIP, R_SAFE)
    assert d_o == R_SAFE
    assert not blocked


@pytest.mark.parametrize("close", [0.3, 0.1, -INF])
def test_front_distance_blocked_by_one_close_beam(close: float) -> None:
    # The mean would be (5 cos18 + 0.1 + 5 cos18) / 3 = 3.2 m, far above r_safe.
    _, blocked = core.front_distance([INF, close, INF], 0.0, 30.0, [0, 1, 2], [COS18, 1.0, COS18], CLIP, R_SAFE)
    assert blocked


# ---------------------------------------------------------------------- eqs. (4)-(7) fit
def test_fit_line_hand_computed() -> None:
    # Points (0,0), (1,1), (2,1): Sx=3, Sy=2, Sxy=3, Sxx=5, N=3.
    # a = (3 - 3*2/3) / (5 - 9/3) = 1/2; b = 2/3 - 1/2 * 1 = 1/6.
    xy = [0.0, 0.0, 1.0, 1.0, 2.0, 1.0]
    a, b, ok = core.fit_line(xy, 0, 3)
    assert ok
    assert a == pytest.approx(0.5, abs=1e-15)
    assert b == pytest.approx(1.0 / 6.0, abs=1e-15)
    # Residuals y - (a x + b): -1/6, 1/3, -1/6; sum of squares 1/6; perpendicular:
    # / (1 + 1/4); mean over 3: 2/45.
    assert core.fit_residual(xy, 0, 3, a, b) == pytest.approx(math.sqrt(2.0 / 45.0), abs=1e-15)
    d, theta = core.line_distance_angle(a, b)
    assert d == pytest.approx((1.0 / 6.0) / math.sqrt(1.25), abs=1e-15)
    assert theta == pytest.approx(math.atan(0.5), abs=1e-15)


def test_fit_line_respects_start_offset() -> None:
    xy = [99.0, 99.0, 0.0, -1.0, 1.0, -0.5, 2.0, 0.0, 3.0, 0.5]
    a, b, ok = core.fit_line(xy, 2, 4)
    assert ok
    assert (a, b) == pytest.approx((0.5, -1.0), abs=1e-15)
    assert core.fit_residual(xy, 2, 4, a, b) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize(
    ("xy", "n"),
    [
        ([], 0),
        ([1.0, -1.0], 1),
        ([2.0, -1.0, 2.0, 0.0, 2.0, 1.0], 3),  # all x equal: a wall straight ahead
        # x equal up to rounding, as beams at 0, -18, -45 degrees see a wall 2 m ahead
        ([2.0, 0.0, 2.0 / COS18 * COS18, -2.0 / COS18 * math.sin(math.radians(18)),
          (2.0 / math.cos(math.pi / 4)) * math.cos(math.pi / 4), -2.0], 3),
    ],
)  # fmt: skip
def test_fit_line_degenerate(xy: list[float], n: int) -> None:
    a, b, ok = core.fit_line(xy, 0, n)
    assert not ok
    assert math.isnan(a) and math.isnan(b)


def test_line_distance_angle_of_a_slanted_wall() -> None:
    # y = x - 2: distance from the origin 2 / sqrt(2), direction 45 degrees.
    d, theta = core.line_distance_angle(1.0, -2.0)
    assert d == pytest.approx(math.sqrt(2.0), abs=1e-15)
    assert theta == pytest.approx(math.pi / 4, abs=1e-15)


# ---------------------------------------------------------------------- eq. (8) speed
@pytest.mark.parametrize(
    ("d_o", "v"),
    [
        (0.3, 0.0),  # at r_safe
        (0.1, 0.0),  # inside r_safe: clamped, not negative
        ((0.3 + 5.0) / 2.0, 0.5),  # midway between r_safe and d_effect
        (1.24, 0.2),  # (1.24 - 0.3) / 4.7 = 0.2
        (5.0, 1.0),  # at d_effect
        (7.0, 1.0),  # beyond d_effect: v_max
        (NAN, 0.0),
    ],
)
def test_speed_law(d_o: float, v: float) -> None:
    assert core.speed_law(d_o, 0.3, 5.0, 1.0) == pytest.approx(v, abs=1e-15)


def test_speed_law_scales_with_v_max() -> None:
    assert core.speed_law(2.65, 0.3, 5.0, 0.6) == pytest.approx(0.3, abs=1e-15)


# ---------------------------------------------------------------------- eqs. (9)-(12)
def test_distance_error_signs() -> None:
    # Too far from a right wall -> negative (turn right); from a left wall -> positive.
    assert core.distance_error(1.0, 0.8, -1.0) == pytest.approx(-0.2)
    assert core.distance_error(1.0, 0.8, 1.0) == pytest.approx(0.2)


def test_pd_and_wheel_speeds_hand_computed() -> None:
    # 0.3*0.1 + 0.05*0.02 + 0.2*(-0.2) + 0.35*0.05 = 0.03 + 0.001 - 0.04 + 0.0175 = 0.0085
    dv = core.pd_delta_v(0.1, 0.02, -0.2, 0.05, 0.3, 0.05, 0.2, 0.35)
    assert dv == pytest.approx(0.0085, abs=1e-15)
    v_l, v_r, w = core.wheel_speeds(1.0, 0.03, 0.3)
    assert (v_l, v_r) == pytest.approx((0.97, 1.03), abs=1e-15)
    assert w == pytest.approx(0.2, abs=1e-15)  # (v_r - v_l) / b = 0.06 / 0.3


# ---------------------------------------------------------------------- dvw_step by hand
WALL_DEG = (0.0, -4.5, -6.0, -9.0, -18.0, -45.0, -60.0, -90.0)
FRONT_DEG = (-18.0, 0.0, 18.0)
ALL_DEG = WALL_DEG + FRONT_DEG


def _tables() -> tuple[list[int], list[float], list[float], list[int], list[float]]:
    """A "lidar" of exactly the 11 paper beams: ranges[k] is the beam at ALL_DEG[k]."""
    rad = [math.radians(a) for a in ALL_DEG]
    return (
        list(range(8)),
        [math.cos(a) for a in rad[:8]],
        [math.sin(a) for a in rad[:8]],
        [8, 9, 10],
        [math.cos(a) for a in rad[8:]],
    )


def _wall_ranges(distance_m: float, angle_deg: float) -> list[float]:
    """A straight right wall (d = distance_m, theta = angle_deg) seen by the 11 beams."""
    phi = math.radians(angle_deg)
    out = []
    for a in ALL_DEG:
        s = math.sin(phi - math.radians(a))
        out.append(distance_m / s if s > 1e-12 else INF)
    return out


def _step(ranges: list[float], pvec: list[float], state: list[float]) -> list[float]:
    out = [0.0] * core.out_size(8)
    core.dvw_step(ranges, 0.0, 30.0, *_tables(), pvec, state, out)
    return out


PVEC = DVWParams().to_vector().tolist()


def test_dvw_step_pd_for_a_known_pair_of_scans() -> None:
    state = core.new_state()
    # Scan 1: right wall 1.0 m away, parallel. d1 = -(1.0 - 0.8) = -0.2, no derivative:
    # dv = 0.2 * -0.2 = -0.04, w = 2 * -0.04 / 0.3.
    out1 = _step(_wall_ranges(1.0, 0.0), PVEC, state)
    assert out1[core.O_MODE] == core.MODE_FOLLOW
    assert out1[core.O_D] == pytest.approx(1.0, abs=1e-12)
    assert out1[core.O_THETA] == pytest.approx(0.0, abs=1e-12)
    assert out1[core.O_DV] == pytest.approx(-0.04, abs=1e-12)
    assert out1[core.O_W] == pytest.approx(-0.08 / 0.3, abs=1e-12)
    # Front: -18 deg beam hits at 1 / sin 18 (projected 1 / tan 18), others clipped.
    d_o = (1.0 / math.tan(math.radians(18.0)) + 5.0 + 5.0 * COS18) / 3.0
    assert out1[core.O_D_FRONT] == pytest.approx(d_o, abs=1e-12)
    assert out1[core.O_V] == pytest.approx((d_o - 0.3) / 4.7, abs=1e-12)
    # Beams valid below 5 m: 1/sin(9) = 6.4 and the 0, -4.5, -6 beams miss -> N = 4.
    assert out1[core.O_N] == 4 and out1[core.O_N_VALID] == 4
    # Scan 2: 0.9 m, wall turning left by 0.05 rad (2.8648 deg).
    out2 = _step(_wall_ranges(0.9, math.degrees(0.05)), PVEC, state)
    # theta = 0.05, theta' = 0.05, d1 = -0.1, d1' = +0.1:
    # dv = 0.3*0.05 + 0.05*0.05 + 0.2*(-0.1) + 0.35*0.1 = 0.015 + 0.0025 - 0.02 + 0.035
    assert out2[core.O_DV] == pytest.approx(0.0325, abs=1e-12)
    v = out2[core.O_V]
    v_l, v_r, w = core.wheel_speeds(v, out2[core.O_DV], 0.3)
    assert (v_l, v_r) == pytest.approx((v - 0.0325, v + 0.0325), abs=1e-12)
    assert out2[core.O_W] == pytest.approx(0.065 / 0.3, abs=1e-12)


def test_dvw_step_modes_hold_then_search_then_reacquire() -> None:
    state = core.new_state()
    nothing = [INF] * 11
    out = _step(nothing, PVEC, state)
    assert core.MODE_NAMES[int(out[core.O_MODE])] == "no-wall"
    assert out[core.O_W] == pytest.approx(-0.5)  # arc toward the right wall
    assert out[core.O_V] == pytest.approx(0.2)  # search speed (open space allows more)

    follow = _step(_wall_ranges(1.1, 5.0), PVEC, state)
    assert follow[core.O_MODE] == core.MODE_FOLLOW
    theta = math.radians(5.0)
    held_dv = 0.3 * theta + 0.2 * -(1.1 - 0.8)  # P terms only: derivatives are 0 in hold
    for _ in range(5):  # hold_steps = 5
        out = _step(nothing, PVEC, state)
        assert out[core.O_MODE] == core.MODE_HOLD
        assert out[core.O_DV] == pytest.approx(held_dv, abs=1e-12)
        assert out[core.O_D] == follow[core.O_D] and out[core.O_N] == follow[core.O_N]
        assert out[core.O_V] == pytest.approx(core.speed_law(CLIP * (1 + 2 * COS18) / 3, 0.3, 5.0, 1.0))
    for _ in range(3):
        out = _step(nothing, PVEC, state)
        assert out[core.O_MODE] == core.MODE_SEARCH
        assert (out[core.O_V], out[core.O_W]) == pytest.approx((0.2, -0.5))
        assert math.isnan(out[core.O_D]) and out[core.O_N] == 0
    # Reacquired: derivative terms restart at 0 (no kick from the old wall).
    again = _step(_wall_ranges(0.7, -3.0), PVEC, state)
    assert again[core.O_MODE] == core.MODE_FOLLOW
    assert again[core.O_DV] == pytest.approx(0.3 * math.radians(-3.0) + 0.2 * -(0.7 - 0.8), abs=1e-12)


def test_dvw_step_hold_steps_zero_searches_at_once() -> None:
    pvec = DVWParams(hold_steps=0).to_vector().tolist()
    state = core.new_state()
    _step(_wall_ranges(0.8, 0.0), pvec, state)
    out = _step([NAN] * 11, pvec, state)
    assert out[core.O_MODE] == core.MODE_SEARCH


def test_dvw_step_stop_turn_in_front_of_a_wall() -> None:
    # Right wall 0.8 m away, and an obstacle 0.25 m ahead seen by the 0 degree beam only.
    ranges = _wall_ranges(0.8, 0.0)
    ranges[0] = ranges[9] = 0.25  # the 0-degree beam is in P_w and in P_o
    state = core.new_state()
    out = _step(ranges, PVEC, state)
    assert out[core.O_V] == 0.0
    assert out[core.O_MODE] == core.MODE_STOP_TURN
    assert out[core.O_W] != 0.0  # the 0-degree point bends the virtual wall: turn in place


def test_dvw_step_search_never_faster_than_the_speed_law() -> None:
    ranges = [INF] * 11
    ranges[9] = 0.35  # d_o = (5 cos18 + 0.35 + 5 cos18) / 3 -> v ~ 0.62 > 0.2
    ranges[8] = ranges[10] = 0.4  # now d_o = (0.4 cos18 * 2 + 0.35) / 3 = 0.37 -> v ~ 0.015
    out = _step(ranges, PVEC, core.new_state())
    d_o = (0.4 * COS18 * 2 + 0.35) / 3.0
    assert out[core.O_V] == pytest.approx((d_o - 0.3) / 4.7, abs=1e-12)
    assert out[core.O_V] < 0.2


# ---------------------------------------------------------------------- numba == Python
@pytest.fixture(scope="module")
def compiled() -> object:
    numba = pytest.importorskip("numba")
    return core.compile_core(numba.njit)


def _python_and_numba(compiled: object, params: DVWParams, scans: list) -> None:  # type: ignore[type-arg]
    pvec = params.to_vector()
    st_py, st_nb = core.new_state(), np.zeros(core.STATE_SIZE)
    n_wall = len(params.wall_beam_angles_rad)
    for scan in scans:
        tables = beam_tables(params, scan)
        out_py = [0.0] * core.out_size(n_wall)
        out_nb = np.zeros(core.out_size(n_wall))
        core.dvw_step(
            scan.ranges_m.tolist(), scan.range_min_m, scan.range_max_m,
            *(t.tolist() for t in tables), pvec.tolist(), st_py, out_py,
        )  # fmt: skip
        compiled.dvw_step(  # type: ignore[attr-defined]
            scan.ranges_m, scan.range_min_m, scan.range_max_m, *tables, pvec, st_nb, out_nb
        )
        n = int(out_py[core.O_N_VALID])
        used = core.OUT_SCALARS + 2 * n  # the rest of the points area is scratch
        np.testing.assert_allclose(out_nb[:used], np.array(out_py[:used], dtype=float), rtol=1e-12, atol=1e-12)
        assert out_nb[core.O_MODE] == out_py[core.O_MODE]
        np.testing.assert_allclose(st_nb, np.array(st_py, dtype=float), rtol=1e-12, atol=1e-12)


def test_numba_compiled_core_matches_python(compiled: object) -> None:
    scans = [strategies.straight_wall_scan(d, math.radians(a)) for d, a in ((0.8, 0), (1.2, 10), (0.5, -20))]
    scans += [strategies.straight_wall_scan(1.0, 0.2, lidar="270-quarter-degree", range_max_m=12.0)]
    empty = strategies.straight_wall_scan(100.0, 0.0)  # nothing within 5 m: hold, then search
    scans += [empty] * 7 + [strategies.straight_wall_scan(0.6, 0.3)]
    scans += [strategies.segments_scan([[2.0, 5.0, 2.0, -5.0]])]  # a wall straight ahead
    _python_and_numba(compiled, DVWParams(), scans)
    _python_and_numba(compiled, DVWParams(side="left", hold_steps=2), [s.mirrored() for s in scans])


def test_numba_compiled_core_matches_python_through_the_stop_brake(compiled: object) -> None:
    # Moving toward a far right wall, then a wall 0.25 m ahead: the brake steps, then the
    # stop turn, then moving again and a second brake, on a drive with a delay and limits.
    far = strategies.straight_wall_scan(1.5, 0.0)
    ahead = strategies.segments_scan([[0.25, 5.0, 0.25, -5.0], [-5.0, -1.5, 5.0, -1.5]])
    scans = [far] * 3 + [ahead] * 8 + [far] * 2 + [ahead] * 3
    _python_and_numba(compiled, DVWParams(v_max_mps=0.6, drive_delay_s=0.2, wheel_speed_max_mps=0.8, wheel_accel_max_mps2=1.0), scans)


@settings(max_examples=60, deadline=None)
@given(st.lists(strategies.messy_scans(), min_size=1, max_size=4))
def test_numba_compiled_core_matches_python_on_messy_scans(compiled: object, scans: list) -> None:  # type: ignore[type-arg]
    _python_and_numba(compiled, DVWParams(hold_steps=1), scans)


def test_compile_core_leaves_the_module_pure() -> None:
    calls = []

    def fake_jit(fn):  # type: ignore[no-untyped-def]
        calls.append(fn.__name__)
        return fn

    ns = core.compile_core(fake_jit)
    assert "dvw_step" in calls and "fit_line" in calls
    assert ns.dvw_step is not core.dvw_step  # a clone, bound to the compiled helpers
    assert core.dvw_step.__globals__["fit_line"] is core.fit_line
