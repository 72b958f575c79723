"""The baselines in the real simulator (paper-sim profile): each follows a straight
corridor wall without touching anything, and each reacts to an obstacle ahead."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallfollow.control.registry import make_controller
from wallfollow.runs.profiles import get_profile
from wallfollow.sim.lidar import Lidar
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world, world_from_dict

BASELINES = ["two-beam-pd", "switching", "fsm", "fuzzy"]


def simulate(name: str, world, start, side: str, duration_s: float):  # type: ignore[no-untyped-def]
    prof = get_profile("paper-sim")
    ctrl = make_controller(
        name, side=side, v_max_mps=prof.v_max_mps, axle_m=float(prof.robot.axle_m), dt_s=prof.dt_s
    )
    sim = Simulation(world, prof.robot, Lidar(prof.lidar), ctrl, dt_s=prof.dt_s,
                     scan_period_s=prof.scan_period_s, rng=np.random.default_rng(0), start=start,
                     side=side, d_wall_m=0.8)
    return sim.run(duration_s)


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize(("side", "start"), [("right", (2.0, 0.8, 0.0)), ("left", (2.0, 2.2, 0.0))])
def test_follows_the_straight_corridor_wall(name: str, side: str, start: tuple[float, float, float]) -> None:
    trace = simulate(name, load_world("corridor"), start, side, 20.0)
    assert trace.collisions == () and trace.end_reason == "duration"
    err = np.abs(np.asarray(trace.true_wall_error_m))
    assert np.nanmax(err) < 0.1
    x = np.asarray(trace.x_m)
    assert x[-1] - x[0] > 14.0  # 20 s on a straight wall: it kept going, fast
    assert x[-1] < 29.0  # (still on the first straight: the test is about that wall)


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize("start", [(2.0, 1.15, 0.3), (2.0, 0.5, -0.2)])
def test_converges_to_the_wall_distance_from_off_track(name: str, start: tuple[float, float, float]) -> None:
    # 1.15 m: within every baseline's "there is a wall" distance (the FSM's found_m is
    # 1.2 m; from farther out it first drives straight to find a wall, by design).
    trace = simulate(name, load_world("corridor"), start, "right", 20.0)
    assert trace.collisions == ()
    t = np.asarray(trace.t_s)
    err = np.abs(np.asarray(trace.true_wall_error_m))
    assert np.nanmax(err[t > 10.0]) < 0.1


OBSTACLE = {
    "name": "obstacle-ahead",
    "walls": [[[-2.0, 0.0], [40.0, 0.0]], [[-2.0, 4.0], [40.0, 4.0]]],
    "circles": [{"center": [9.0, 0.8], "radius": 0.3}],  # a post on the path, 0.8 m from the wall
    "side": "right",
}


@pytest.mark.parametrize("name", BASELINES)
def test_reacts_to_an_obstacle_ahead_without_touching_it(name: str) -> None:
    trace = simulate(name, world_from_dict(OBSTACLE), (2.0, 0.8, 0.0), "right", 15.0)
    assert trace.collisions == ()
    x = np.asarray(trace.x_m)
    y = np.asarray(trace.y_m)
    v = np.asarray(trace.v_mps)
    near = np.hypot(x - 9.0, y - 0.8) < 2.5
    assert near.any()
    # It slowed down or swerved near the post.
    slowed = v[near].min() < 0.6
    swerved = np.abs(y[near] - 0.8).max() > 0.3
    assert slowed or swerved
    assert np.nanmin(np.asarray(trace.clearance_m)) > 0.0
    assert math.isfinite(float(np.nanmax(np.abs(trace.w_radps))))
