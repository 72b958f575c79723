"""Closed-loop tests of the two dvw-plus deadlocks found on scene 2 (docs/beyond.md),
in worlds built here (not the held-out scene 2): a pillar just off the followed wall,
and a robot lost far from every wall. Each test runs the fixed strategy and the old
one (the fix's knob at 0) and requires the old one to stay stuck, so the test fails if
the situation stops reproducing the deadlock as well as if the fix breaks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from dvw_plus_runs import PROFILE, run_dvw_plus

from wallfollow.control import strategies as st
from wallfollow.control.dvw_plus import DVWPlusController
from wallfollow.sim import Lidar, Simulation, World

# The deadlocks come from eq. (12) on the fitted line, so the old behaviour is built
# on it; the fix must hold there and in the preset, which steers on the nearest surface.
LINE_PD = st.DVW_PLUS.replace(measure=st.FittedLine(), steer=st.PaperPD())
NO_BLOCKED_TURN = LINE_PD.replace(speed=st.ClearanceSpeed(blocked_turn_w_radps=0.0))
NO_APPROACH = LINE_PD.replace(lost_wall=st.ArcRecovery(approach_v_mps=0.0))

# A right wall along y = 0 and a 0.3 m pillar 0.15 m off it, 0.38 m ahead of the robot:
# scene 2's pillar at the left wall, rotated into this frame, at the pose where two of
# three seeds stopped for good (robot 1.04 m from the wall, heading 3 deg away from it).
PILLAR_WORLD = World(np.array([[-10.0, 0.0, 20.0, 0.0]]), np.array([[0.38, 0.45, 0.3]]), name="pillar-by-wall")


@pytest.mark.parametrize("y0_m", [0.95, 1.04])
def test_a_pillar_on_the_corridor_edge_no_longer_deadlocks(y0_m: float) -> None:
    start = (0.0, y0_m, math.radians(3.0))
    # The old step: neither the blocked-corridor turn nor the shared stop turn.
    old = run_dvw_plus(PILLAR_WORLD, NO_BLOCKED_TURN, start, 20.0, stop_turn_w_radps=0.0)
    # The deadlock: blocked (v = 0) for all 20 s, and never turned out of it.
    assert old.x_m[-1] < 0.1 and np.all(old.v_cmd_mps == 0.0)
    assert np.abs(old.yaw_rad - start[2]).max() < math.radians(25.0)
    if y0_m == 1.04:  # eq. (12)'s angle and distance terms cancel: it does not even turn
        assert np.abs(old.w_cmd_radps).max() < 0.1
    else:  # a beam crosses onto the pillar and back: the fit, and w, flip every step
        assert np.all(np.abs(old.w_cmd_radps[-50:]) > 0.5)
        assert np.all(np.sign(old.w_cmd_radps[-50:-1]) != np.sign(old.w_cmd_radps[-49:]))
    # Either fix alone gets the robot out: the blocked-corridor turn, or the stop turn
    # away from the wall that dvw_core shares with the paper's controller; and so does
    # the preset, which steers on the nearest surface instead of the fitted line.
    for strategies, params in ((LINE_PD, {"stop_turn_w_radps": 0.0}), (NO_BLOCKED_TURN, {}), (st.DVW_PLUS, {})):
        new = run_dvw_plus(PILLAR_WORLD, strategies, start, 20.0, **params)
        assert not new.collisions
        assert new.x_m[-1] > 5.0  # past the pillar and on along the wall
        tail = new.t_s > 15.0
        assert np.abs(new.true_wall_error_m[tail]).max() < 0.1  # back at d_w after it


# An 8 m room with the robot in the middle and a 1.5 m fit range (like the tuned
# paper-robot file): no wall point is ever valid, so the arc, then the turn in place,
# never find the wall; only the approach to the nearest return does.
ROOM = World(
    np.array([[0, 0, 8, 0], [8, 0, 8, 8], [8, 8, 0, 8], [0, 8, 0, 0]], dtype=float), name="empty-room"
)


def test_lost_far_from_every_wall_the_approach_finds_one() -> None:
    start = (4.0, 4.0, 0.3)
    old = run_dvw_plus(ROOM, NO_APPROACH, start, 60.0, fit_range_m=1.5)
    assert set(old.mode_names[m] for m in old.mode) <= {"no-wall", "search", "turn-in-place"}
    for fixed in (LINE_PD, st.DVW_PLUS):
        new = run_dvw_plus(ROOM, fixed, start, 60.0, fit_range_m=1.5)
        modes = [new.mode_names[m] for m in new.mode]
        assert "approach" in modes and not new.collisions
        first = modes.index("follow")
        assert first < 400  # 8.3 s arc + 10.5 s revolution + about 10 s of approach
        tail = new.t_s > 45.0
        assert np.abs(new.true_wall_error_m[tail]).mean() < 0.15  # following the wall


# A 10 m x 6 m room with a 2 m x 1 m notch in one long wall (two inner and two outer
# corners besides the room's own), driven on both sides: the earlier preset, eq. (12)
# on the fitted line, keeps its distance to a line that also runs through the walls
# ahead, so it runs too far from the wall beside it; the nearest-surface measure keeps
# d_w.
NOTCHED_ROOM = World(
    np.array(
        [
            [0, 0, 4, 0], [4, 0, 4, 1], [4, 1, 6, 1], [6, 1, 6, 0], [6, 0, 10, 0],
            [10, 0, 10, 6], [10, 6, 0, 6], [0, 6, 0, 0],
        ],
        dtype=float,
    ),
    name="notched-room",
)  # fmt: skip


@pytest.mark.parametrize("side", ["right", "left"])
def test_the_preset_keeps_d_w_where_the_fitted_line_runs_wide(side: str) -> None:
    start = (1.5, 0.8, 0.0) if side == "right" else (8.5, 0.8, math.pi)
    errors = {}
    for name, strategies in (("line", LINE_PD), ("preset", st.DVW_PLUS)):
        p = PROFILE.dvw_params(side, {})
        sim = Simulation(
            NOTCHED_ROOM, PROFILE.robot, Lidar(PROFILE.lidar), DVWPlusController(p, strategies, dt_s=PROFILE.dt_s),
            dt_s=PROFILE.dt_s, scan_period_s=PROFILE.scan_period_s, rng=np.random.default_rng(0),
            start=start, side=side, d_wall_m=p.d_wall_m, stop_at_lap=False,
        )  # fmt: skip
        trace = sim.run(40.0)
        assert not trace.collisions
        err = trace.true_wall_error_m[np.isfinite(trace.true_wall_error_m)]
        errors[name] = (float(np.mean(np.abs(err))), float(np.mean(err)), float(trace.clearance_m.min()))
    line, preset = errors["line"], errors["preset"]
    assert line[1] > 0.1  # too far from the wall, on average (0.13 m)
    # About a third of the line's error and of its bias (what is left is the corners').
    assert preset[0] < 0.4 * line[0] and abs(preset[1]) < 0.4 * line[1]
    assert preset[2] > 0.25
