"""The target kind: ``PassClearance`` past obstacles beyond the robot's track, in worlds
built here (not the held-out worlds where the problem showed): a round pillar 1 m off
the followed wall, which the robot passes on the wall side, and a counter 1 m off it in
front of a dead-end bay, which the robot turns round. Each closed-loop test also runs
the rule switched off and requires the old behaviour to show, so the test fails if
the world stops reproducing the problem as well as if the rule breaks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from dvw_plus_runs import PROFILE, run_dvw_plus

from wallfollow import DVWParams, LaserScan
from wallfollow.control import strategies as st
from wallfollow.errors import ConfigError
from wallfollow.sim import Lidar, World

NO_TARGET = st.DVW_PLUS.replace(target=st.WallDistance())
NO_ROUND = st.DVW_PLUS.replace(target=st.PassClearance(round_width_m=0.0))


def _pass(u: list[float], w: list[float], w_robot: float = 0.8, **kw: float) -> tuple[float, float]:
    ua, wa = np.array(u), np.array(w)
    args = {"clearance_m": 0.5, "half_width_m": 0.32, "lead_m": 0.8, "slope": 0.3, **kw}
    return st.pass_target(ua, wa, w_robot, np.ones(len(ua), dtype=bool), 0.8, np.zeros(len(ua), dtype=bool), **args)


def _wall(u0: float, u1: float) -> tuple[list[float], list[float]]:
    """Points of the followed wall (w = 0) from u0 to u1, every 5 cm."""
    u = np.arange(u0, u1, 0.05).tolist()
    return u, [0.0] * len(u)


def test_a_pillar_beyond_the_track_lowers_the_target_at_a_slope() -> None:
    wu, ww = _wall(-1.0, 5.0)
    # A pillar face 1.0 m off the wall (0.2 m beyond the track), 0.6 m long.
    face_u = [0.0, 0.2, 0.4, 0.6]
    for ahead, want, slope in ((0.2, 0.5, 0.0), (1.5, 0.5 + 0.3 * (1.5 - 0.8), -0.3), (4.0, 0.8, 0.0)):
        t, sl = _pass(wu + [u + ahead for u in face_u], ww + [1.0] * 4)
        assert t == pytest.approx(want) and sl == slope
    # Past it, the target comes back at the slope.
    t, sl = _pass(wu + [u - 1.8 for u in face_u], ww + [1.0] * 4)
    assert t == pytest.approx(0.5 + 0.3 * (1.2 - 0.8)) and sl == 0.3
    # A pillar 1.4 m off the wall leaves 0.6 m: nothing to do.
    assert _pass(wu + face_u, ww + [1.4] * 4) == (0.8, 0.0)
    # Points on the followed side of the heading never count (a door's far jamb).
    u, w = np.array(wu + face_u), np.array(ww + [1.0] * 4)
    beyond = np.zeros(len(u), dtype=bool)
    assert st.pass_target(u, w, 0.8, beyond, 0.8, beyond, clearance_m=0.5, half_width_m=0.32, lead_m=0.8, slope=0.3) == (
        0.8,
        0.0,
    )


def test_a_gap_too_narrow_or_a_wall_across_is_not_passed() -> None:
    wu, ww = _wall(-1.0, 5.0)
    face_u = [0.0, 0.2, 0.4, 0.6]
    # 0.6 m between the wall and the obstacle: its middle leaves less than 0.32 m.
    assert _pass(wu + face_u, ww + [0.6] * 4) == (0.8, 0.0)
    # 0.9 m: the middle of the gap, 0.45 m.
    assert _pass(wu + face_u, ww + [0.9] * 4)[0] == pytest.approx(0.45)
    # A wall across the way 1.5 m ahead (an inner corner): every lowered path ends at it.
    across_w = np.arange(0.0, 2.0, 0.05).tolist()
    assert _pass(wu + [1.5] * len(across_w), ww + across_w) == (0.8, 0.0)
    # The pillar is passed, but not when the way on behind it ends at a wall across.
    assert _pass(wu + face_u + [2.0] * len(across_w), ww + [1.0] * 4 + across_w) == (0.8, 0.0)
    assert _pass(wu + face_u + [4.0] * len(across_w), ww + [1.0] * 4 + across_w)[0] == pytest.approx(0.5)


def test_a_gap_narrower_than_twice_the_room_is_not_passed() -> None:
    wu, ww = _wall(-1.0, 5.0)
    face_u = [0.0, 0.2, 0.4, 0.6]
    # 0.9 m between the wall and the obstacle: its middle keeps 0.45 m to each side.
    assert _pass(wu + face_u, ww + [0.9] * 4)[0] == pytest.approx(0.45)
    assert _pass(wu + face_u, ww + [0.9] * 4, room_m=0.5) == (0.8, 0.0)
    assert _pass(wu + face_u, ww + [1.0] * 4, room_m=0.5)[0] == pytest.approx(0.5)
    # 0.7 m (0.1 m beyond a track 0.6 m off the wall): passed in its middle when only
    # the half width counts, not with a room.
    assert _pass(wu + face_u, ww + [0.7] * 4, 0.6)[0] == pytest.approx(0.35)
    assert _pass(wu + face_u, ww + [0.7] * 4, 0.6, room_m=0.5) == (0.8, 0.0)
    # 1.2 m: passed clearance_m from the obstacle.
    assert _pass(wu + face_u, ww + [1.2] * 4, room_m=0.5)[0] == pytest.approx(0.7)
    # The room holds along the path too: a second obstacle 0.45 m beyond that level
    # (more than the half width, less than the room) 1.5 m on closes it.
    u, w = wu + face_u + [1.5, 1.52], ww + [1.2] * 4 + [1.15, 1.15]
    assert _pass(u, w)[0] == pytest.approx(0.7)
    assert _pass(u, w, room_m=0.5) == (0.8, 0.0)


def test_a_column_reaching_onto_the_track_is_turned_round() -> None:
    # A right wall along y = 0 and a column (r = 0.45 m) 0.7 m off it, its centre 0.35 m
    # beyond the track; the robot on the track 1.5 m before its face, the probe 0.5 m ahead.
    world = World(np.array([[-10.0, 0.0, 30.0, 0.0]]), np.array([[1.5, 1.15, 0.45]]))
    scan = Lidar(PROFILE.lidar).scan(world, (0.0, 0.8, 0.0))
    m = st.Measurement(True, 0.8, 0.0, 0.5)
    p = PROFILE.dvw_params("right")
    got = st.PassClearance().bind(p, 0.1).target(scan, m)
    # it steers on the column, nearer to the probe than the wall: turn away from it
    assert got.target_m == 0.8 and got.distance_m < 0.75 and got.angle_rad > 0.3
    # Without the rule its near side, on the wall side of the track, reads as a wall
    # across the way, and the target is the plain one.
    plain = st.PassClearance(apart_m=0.0).bind(p, 0.1).target(scan, m)
    assert plain == st.Target(0.8, 0.0, 0.8)
    # A wall across the way at the same place (an inner corner) is still the measure's.
    corner = World(np.array([[-10.0, 0.0, 1.05, 0.0], [1.05, 0.0, 1.05, 5.0]]), np.zeros((0, 3)))
    scan = Lidar(PROFILE.lidar).scan(corner, (0.0, 0.8, 0.0))
    assert st.PassClearance().bind(p, 0.1).target(scan, m) == st.Target(0.8, 0.0, 0.8)


def test_wall_frame_of_a_tilted_wall_seen_from_the_probe() -> None:
    # A right wall 0.8 m from the probe 0.5 m ahead, the heading 10 degrees toward it.
    theta = math.radians(10.0)
    m = st.Measurement(True, 0.8, theta, 0.5)
    foot = np.array([0.5, 0.0]) + 0.8 * np.array([math.cos(theta - 0.5 * math.pi), math.sin(theta - 0.5 * math.pi)])
    along = np.array([math.cos(theta), math.sin(theta)])
    pts = np.array([foot + k * along for k in (-1.0, 0.0, 2.0)])
    u, w, w_robot = st.wall_frame(pts[:, 0], pts[:, 1], m, -1.0)
    assert u == pytest.approx([-1.0, 0.0, 2.0]) and w == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    assert w_robot == pytest.approx(0.8 + 0.5 * math.sin(theta))  # heading toward the wall


def test_the_paper_target_is_the_measurement_and_d_wall() -> None:
    m = st.Measurement(True, 0.7, 0.1, 0.3)
    scan = LaserScan(-math.pi, math.radians(1.0), np.full(360, np.inf), 0.05, 5.0)
    assert st.WallDistance().bind(DVWParams(d_wall_m=0.9), 0.1).target(scan, m) == st.Target(0.7, 0.1, 0.9)


def test_pass_clearance_rejects_bad_numbers_and_round_trips() -> None:
    bad_values = (
        {"clearance_m": 0.0}, {"half_width_m": -1.0}, {"lead_m": -0.1}, {"slope": math.nan},
        {"room_m": -0.1}, {"room_m": 0.6}, {"apart_m": math.inf},
    )  # fmt: skip
    for bad in bad_values:
        with pytest.raises(ConfigError) as e:
            st.PassClearance(**bad)
        assert e.value.field == f"target.{next(iter(bad))}"
    assert st.PassClearance(lead_m=0.0, round_width_m=0.0).round_width_m == 0.0
    got = st.Strategies.from_dict({"target": {"kind": "pass", "clearance_m": 0.6}})
    assert got.target == st.PassClearance(clearance_m=0.6) and got.measure == st.FittedLine()
    assert st.Strategies.from_dict(st.DVW_PLUS.to_dict()).target == st.PassClearance()
    assert st.PAPER.target == st.WallDistance()

# A right wall along y = 0 and a round pillar (r = 0.35 m) 1 m off it, 6 m ahead: its
# near side is 0.2 m beyond the track the robot keeps at d_w = 0.8 m.
PILLAR_WORLD = World(np.array([[-10.0, 0.0, 30.0, 0.0]]), np.array([[6.0, 1.35, 0.35]]), name="pillar-1m-off")


def test_a_pillar_a_metre_off_the_wall_is_passed_on_the_wall_side() -> None:
    start = (0.0, 0.8, 0.0)
    old = run_dvw_plus(PILLAR_WORLD, NO_TARGET, start, 15.0)
    # Without the rule the robot drives up to the pillar's edge and stops there.
    assert old.x_m[-1] < 6.0 and old.v_cmd_mps[-20:].max() < 0.05
    assert old.clearance_m.min() < 0.25
    new = run_dvw_plus(PILLAR_WORLD, st.DVW_PLUS, start, 15.0)
    assert not new.collisions and new.x_m[-1] > 13.0
    assert new.clearance_m.min() > 0.27  # 0.3 m each side in the middle of the gap
    assert new.v_cmd_mps[20:].min() > 0.9  # never slowed down
    assert new.y_m.max() < 0.85  # between the wall and the pillar
    tail = new.x_m > 10.0
    assert np.abs(new.true_wall_error_m[tail]).max() < 0.05  # back at d_w after it


# A right wall along y = 0 and a 4 m counter 1 m off it, 6 m ahead, in front of a dead-end
# bay: the 1 m gap behind it is closed 0.5 m past its far end, so the way past it on
# the wall side leads nowhere.
BAY_WORLD = World(
    np.array([[-10.0, 0.0, 30.0, 0.0], [6, 1.0, 10, 1.0], [10, 1.0, 10, 1.8], [10, 1.8, 6, 1.8], [6, 1.8, 6, 1.0],
              [10.5, 0.0, 10.5, 1.0], [10.5, 1.0, 10, 1.0]], dtype=float),
    name="counter-before-a-bay",
)  # fmt: skip


def test_an_obstacle_with_no_way_past_is_turned_round() -> None:
    start = (0.0, 0.8, 0.0)
    in_bay = lambda tr: (tr.x_m > 6.3) & (tr.x_m < 10.2) & (tr.y_m < 1.0)  # noqa: E731
    old = run_dvw_plus(BAY_WORLD, NO_ROUND, start, 30.0)
    # Without the turn round, the corridor stops the robot at the counter's corner, the
    # body 0.16 m from it, for good.
    assert old.x_m[-1] < 6.0 and old.v_cmd_mps[-20:].max() < 0.01 and old.clearance_m.min() < 0.2
    new = run_dvw_plus(BAY_WORLD, st.DVW_PLUS, start, 30.0)
    assert not new.collisions and new.x_m[-1] > 20.0
    assert new.clearance_m.min() > 0.35 and not in_bay(new).any()
    assert new.v_cmd_mps[20:].min() > 0.25  # it turns before the counter, never stops
    beside = (new.x_m > 7.0) & (new.x_m < 9.0)
    assert new.y_m[beside] == pytest.approx(2.6, abs=0.1)  # d_w from the counter's far face


# A right wall along y = 0 and a round column (r = 0.45 m) 0.7 m off it, 6 m ahead: its
# centre is 0.35 m beyond the track, its near side 0.1 m on the wall side of it, and the
# 0.7 m gap leaves 0.15 m to each side of the body in its middle.
COLUMN_WORLD = World(np.array([[-10.0, 0.0, 30.0, 0.0]]), np.array([[6.0, 1.15, 0.45]]), name="column-0.7m-off")


def test_a_gap_too_narrow_for_the_clearance_is_not_squeezed_through() -> None:
    start = (0.0, 0.8, 0.0)
    # Without the room and the column rule the robot passes in the middle of the gap.
    old = run_dvw_plus(COLUMN_WORLD, st.DVW_PLUS.replace(target=st.PassClearance(room_m=0.0, apart_m=0.0)), start, 20.0)
    assert not old.collisions and old.x_m[-1] > 12.0 and old.clearance_m.min() < 0.2
    new = run_dvw_plus(COLUMN_WORLD, st.DVW_PLUS, start, 20.0)
    assert not new.collisions and new.x_m[-1] > 12.0
    assert new.clearance_m.min() > 0.25
    assert new.y_m.max() > 1.9  # round the column's far side
    tail = new.x_m > 10.0
    assert np.abs(new.true_wall_error_m[tail]).max() < 0.1  # back at d_w after it
