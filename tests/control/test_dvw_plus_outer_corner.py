"""The outer-corner rule of ``NearestSurface``: a corridor about 2 d_w wide turning round
a block.

With the followed block and the outer wall equally far (``d_w`` = 0.8 m in a 1.6 m
corridor), the probe ahead of the robot reaches the corridor's end wall before it sees
the block's corner fall away, and the nearest surface alone says "a wall ahead: turn
away": the robot turned back along the corridor and never lapped the ring (the first
held-out set's ``narrow_loop``). Walking the followed side's returns from the nearest one
toward the heading finds where the block ends; a wall ahead beyond that edge is then
not the followed wall, and the robot turns round the corner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallfollow.control.strategies import DVW_PLUS, NearestSurface, beside_edge
from wallfollow.errors import ConfigError
from wallfollow.runs.episode import run
from wallfollow.runs.spec import resolve_episode
from wallfollow.sim import World


def _ring() -> World:
    """A 1.6 m ring corridor round a 8.8 m x 4.8 m block."""
    outer = [(0, 0), (12, 0), (12, 8), (0, 8), (0, 0)]
    block = [(1.6, 1.6), (1.6, 6.4), (10.4, 6.4), (10.4, 1.6), (1.6, 1.6)]
    rows = []
    for poly in (outer, block):
        rows += [(*a, *b) for a, b in zip(poly[:-1], poly[1:], strict=True)]
    return World(np.array(rows, dtype=np.float64), name="ring")


def _lap(measure: NearestSurface, profile: str) -> dict:
    episode = resolve_episode(
        _ring(), "dvw-plus", profile, start=(6.0, 0.8, math.pi), side="right", duration_s=120.0,
        strategies=DVW_PLUS.replace(measure=measure),
    )  # fmt: skip
    return run(episode).metrics


@pytest.mark.parametrize("profile", ["paper-sim", "paper-robot"])
def test_the_ring_is_lapped_with_the_rule_and_not_without(profile: str) -> None:
    m = _lap(DVW_PLUS.measure, profile)
    assert m["lap_completed"] and m["collisions"] == 0
    assert m["mean_abs_wall_error_m"] < 0.06
    off = _lap(NearestSurface(edge_reach_d_wall=0.0), profile)
    assert not off["lap_completed"]


def test_beside_edge_cuts_at_the_first_jump_toward_the_heading() -> None:
    bearing = np.radians([120.0, 100.0, 90.0, 80.0, 70.0, 60.0, 10.0, 0.0])
    # a wall beside (0.8-0.85 m) that ends at 80 deg; beyond, a wall ahead 2 m away
    r = np.array([0.92, 0.81, 0.80, 0.81, 2.1, 2.0, 2.0, 2.0])
    step = math.radians(2.5)
    assert list(beside_edge(r, bearing, 1.5, math.radians(25.0))) == [True] * 4 + [False] * 4
    # a range that grows slowly (a straight wall seen at grazing angles) is one surface
    deg = np.arange(90.0, 11.0, -1.0)  # 1-degree beams up to where r reaches 3.8 m
    assert beside_edge(0.8 / np.sin(np.radians(deg)), np.radians(deg), 1.5, step).all()
    # beams without a return in between end the surface too
    gap = np.radians([90.0, 89.0, 88.0, 70.0])
    assert list(beside_edge(np.array([0.8, 0.8, 0.8, 0.9]), gap, 1.5, step)) == [True, True, True, False]
    # returns behind the nearest one are never cut
    assert beside_edge(np.array([0.5, 3.0]), np.radians([170.0, 175.0]), 1.5, step).all()


def test_edge_fields_are_checked() -> None:
    with pytest.raises(ConfigError) as e:
        NearestSurface(edge_ratio=1.0)
    assert e.value.field == "measure.edge_ratio"
    with pytest.raises(ConfigError) as e:
        NearestSurface(edge_reach_d_wall=-0.1)
    assert e.value.field == "measure.edge_reach_d_wall"
