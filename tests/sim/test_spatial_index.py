"""wallfollow.sim.spatial_index: every query over the grid gives exactly the float of the
pass over every item (the brute force, compiled with numba as the episode compiles it), on
random worlds, poses and cell sizes; the grid's layout."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba.extending import register_jitable

from wallfollow.sim import geometry, robot
from wallfollow.sim.maps import boundary_segments
from wallfollow.sim.spatial_index import (
    MAX_CELLS_PER_AXIS,
    PAD_M,
    build_grid,
    escape_length,
    grid_cells,
    min_distance,
    side_and_min_distance,
    side_distance,
)
from wallfollow.sim.world import World

# The brute force as the compiled episode compiles it (numba's libm, not CPython's hypot).
for _fn in (geometry.point_segment_distance_scalar, geometry.min_distance_to_walls_loop):
    register_jitable(_fn)
BRUTE_MIN = numba.njit(geometry.min_distance_to_walls_loop)
BRUTE_SIDE = numba.njit(robot.side_wall_distance)

coord = st.floats(-20.0, 20.0, allow_nan=False)


@st.composite
def worlds(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, float | None]:
    """Random segments (axis-aligned runs, as maps have, or any direction; some of zero
    length) and circles, and a cell size (None: the default)."""
    n = draw(st.integers(1, 60))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    a = rng.uniform(-10.0, 10.0, (n, 2))
    length = rng.exponential(draw(st.sampled_from([0.05, 0.5, 3.0])), n)
    if draw(st.booleans()):
        angle = rng.integers(0, 4, n) * (math.pi / 2)
    else:
        angle = rng.uniform(0.0, 2.0 * math.pi, n)
    length[rng.random(n) < 0.05] = 0.0
    seg = np.column_stack(
        (a, a + np.column_stack((length * np.cos(angle), length * np.sin(angle))))
    )
    k = draw(st.integers(0, 4))
    circ = np.column_stack((rng.uniform(-10.0, 10.0, (k, 2)), rng.uniform(0.05, 2.0, k))).reshape(
        -1, 3
    )
    cell = draw(st.one_of(st.none(), st.floats(0.05, 6.0)))
    return np.ascontiguousarray(seg), np.ascontiguousarray(circ), cell


@settings(max_examples=150, deadline=None)
@given(w=worlds(), x=coord, y=coord, yaw=st.floats(-4.0, 4.0), side=st.sampled_from([-1.0, 1.0]))
def test_distances_equal_the_brute_force(w, x, y, yaw, side) -> None:
    seg, circ, cell = w
    grid = build_grid(seg, circ, cell)
    assert min_distance(x, y, seg, circ, grid) == BRUTE_MIN(x, y, seg, circ)
    assert side_distance(x, y, yaw, side, seg, circ, grid) == BRUTE_SIDE(x, y, yaw, side, seg, circ)
    # And the brute force in plain Python, up to CPython's hypot against libm's.
    assert min_distance(x, y, seg, circ, grid) == pytest.approx(
        geometry.min_distance_to_walls_loop(x, y, seg, circ), rel=1e-15, abs=1e-15
    )


def _escape_brute(x, y, yaw, v, w, seg, circ, radius, band, margin):
    """The escape length from a pass over every item (spatial_index.escape_length's rule)."""
    sgn = 1.0 if v > 0.0 else -1.0
    ux, uy = sgn * math.cos(yaw), sgn * math.sin(yaw)
    min_dot = far = math.inf
    for x0, y0, x1, y1 in seg:
        dx, dy = x1 - x0, y1 - y0
        d = geometry.point_segment_distance_scalar(x, y, x0, y0, x0 + dx, y0 + dy)
        if d - radius >= band:
            far = min(far, d - radius)
            continue
        len2 = dx * dx + dy * dy
        t = min(1.0, max(0.0, ((x - x0) * dx + (y - y0) * dy) / len2)) if len2 > 0.0 else 0.0
        min_dot = min(min_dot, (ux * (x - (x0 + t * dx)) + uy * (y - (y0 + t * dy))) / d)
    for cx, cy, r in circ:
        dc = math.hypot(x - cx, y - cy)
        if abs(dc - r) - radius >= band:
            far = min(far, abs(dc - r) - radius)
            continue
        min_dot = min(min_dot, (ux * (x - cx) + uy * (y - cy)) / dc)
    if not min_dot > 0.0:
        return 0.0
    h = far - margin
    kappa = abs(w / v)
    return min(h, min_dot / kappa) if kappa > 0.0 else h


@settings(max_examples=100, deadline=None)
@given(
    w=worlds(),
    x=coord,
    y=coord,
    yaw=st.floats(-4.0, 4.0),
    v=st.floats(0.05, 2.0),
    backwards=st.booleans(),
    turn=st.floats(-3.0, 3.0),
    sink=st.floats(0.0, 2e-4),
)
def test_escape_length_equals_the_brute_force(w, x, y, yaw, v, backwards, turn, sink) -> None:
    seg, circ, cell = w
    grid = build_grid(seg, circ, cell)
    # A body whose rim is within the contact band of the nearest surface.
    radius = BRUTE_MIN(x, y, seg, circ) - sink
    v = -v if backwards else v
    got = escape_length(x, y, yaw, v, turn, seg, circ, grid, radius, 1e-4, 5e-7)
    want = _escape_brute(x, y, yaw, v, turn, seg, circ, radius, 1e-4, 5e-7)
    # The length is a clearance, a difference of distances of up to ~30 m: CPython's hypot
    # against libm's leaves an ulp of those (~4e-15) in it.
    assert got == pytest.approx(want, rel=1e-12, abs=1e-14)


def test_a_world_builds_its_grid_once() -> None:
    rng = np.random.default_rng(5)
    a = rng.uniform(0.0, 30.0, (400, 2))
    seg = np.hstack((a, a + rng.uniform(-0.3, 0.3, (400, 2))))
    world = World(segments=seg, circles=np.array([[15.0, 15.0, 0.5]]))
    assert grid_cells(world.grid) > 1 and world.grid is world.grid


def test_grid_layout() -> None:
    seg = np.array([[0.0, 0.0, 10.0, 0.0], [10.0, 0.0, 10.0, 4.0], [2.0, 2.0, 2.0, 2.0]])
    circ = np.array([[5.0, 2.0, 1.0]])
    meta, start, items = build_grid(seg, circ, 1.0)
    x0, y0, cell, nx, ny, near, near_nx, near_ny = meta[:8]
    assert (x0, y0, cell) == (-PAD_M, -PAD_M, 1.0) and (nx, ny) == (11.0, 5.0)
    # Four items: at most four near cells each, not half a cell wide.
    assert near == pytest.approx(math.sqrt(10.0 * 4.0 / 16.0)) and (near_nx, near_ny) == (7.0, 3.0)
    assert meta.shape == (8 + 7 * 3,) and start.shape == (11 * 5 + 1 + 7 * 3 + 1,)
    assert start[-1] == items.shape[0]
    cells_of = {k: [] for k in range(4)}
    for c in range(int(nx * ny)):
        listed = items[start[c] : start[c + 1]]
        assert list(listed) == sorted(listed)
        for k in listed:
            cells_of[int(k)].append(c)
    assert len(cells_of[0]) == 11  # the bottom wall: the bottom row
    assert cells_of[1] == [10 + 11 * j for j in range(5)]  # x = 10: column 10 (from x0 = -PAD_M)
    assert cells_of[2] == [2 * 11 + 2]  # a point: one cell
    assert len(cells_of[3]) == 3 * 3  # the circle's box
    # A small world is one cell; a huge extent is capped.
    assert grid_cells(build_grid(seg, circ)) == 1
    wide = np.array([[0.0, 0.0, 1e4, 0.0]] + [[0.0, float(i), 0.1, float(i)] for i in range(20)])
    assert build_grid(wide, np.zeros((0, 3)))[0][3] <= MAX_CELLS_PER_AXIS + 1


@settings(max_examples=100, deadline=None)
@given(w=worlds())
def test_every_item_is_listed_in_every_cell_its_padded_box_overlaps(w) -> None:
    """The cell lists are the cells of each item's box (padded by PAD_M, clamped to the
    grid), each list in ascending item order."""
    seg, circ, cell_m = w
    meta, start, items = build_grid(seg, circ, cell_m)
    x0, y0, cell, nx, ny = meta[:5]
    nx, ny = int(nx), int(ny)
    lo = np.vstack((np.minimum(seg[:, :2], seg[:, 2:]), circ[:, :2] - circ[:, 2:])) - PAD_M
    hi = np.vstack((np.maximum(seg[:, :2], seg[:, 2:]), circ[:, :2] + circ[:, 2:])) + PAD_M
    n_cells = np.array([nx, ny])
    first = np.clip(np.floor((lo - (x0, y0)) / cell).astype(int), 0, n_cells - 1)
    last = np.clip(np.floor((hi - (x0, y0)) / cell).astype(int), 0, n_cells - 1)
    want = {
        (j * nx + i, k)
        for k in range(lo.shape[0])
        for j in range(first[k, 1], last[k, 1] + 1)
        for i in range(first[k, 0], last[k, 0] + 1)
    }
    got = set()
    for c in range(nx * ny):
        listed = items[start[c] : start[c + 1]].tolist()
        assert listed == sorted(set(listed))
        got.update((c, k) for k in listed)
    assert got == want and start[nx * ny] == len(want)


def _near_cells(grid):
    """``(x0, y0, near_m, near_nx, near_ny, reach_m, lists)`` of a grid's near cells."""
    meta, start, items = grid
    x0, y0, cell, nx, ny, near, near_nx, near_ny = meta[:8]
    first = int(nx) * int(ny) + 1
    n = int(near_nx) * int(near_ny)
    lists = [items[start[first + c] : start[first + c + 1]].tolist() for c in range(n)]
    return x0, y0, near, int(near_nx), int(near_ny), meta[8 : 8 + n], lists


@settings(max_examples=60, deadline=None)
@given(w=worlds(), u=st.floats(0.0, 1.0), v=st.floats(0.0, 1.0))
def test_a_near_cell_lists_every_item_within_its_reach(w, u, v) -> None:
    """At any point of a near cell the nearest item is within the cell's reach, and
    every item off its list is farther than that (the two facts the queries rest on)."""
    seg, circ, cell_m = w
    x0, y0, near, near_nx, near_ny, reach, lists = _near_cells(build_grid(seg, circ, cell_m))
    assert near_nx <= MAX_CELLS_PER_AXIS and near_ny <= MAX_CELLS_PER_AXIS
    m = seg.shape[0]
    for c in range(near_nx * near_ny):
        assert len(lists[c]) == len(set(lists[c]))
        x = x0 + (c % near_nx + u) * near
        y = y0 + (c // near_nx + v) * near
        dist = [geometry.point_segment_distance_scalar(x, y, *s) for s in seg]
        dist += [abs(math.hypot(x - cx, y - cy) - r) for cx, cy, r in circ]
        assert min(dist) <= reach[c]
        if reach[c] == math.inf:
            assert sorted(lists[c]) == list(range(m + circ.shape[0]))
        assert all(d > reach[c] for k, d in enumerate(dist) if k not in set(lists[c]))


def test_far_queries_and_empty_sides() -> None:
    seg = np.array([[0.0, float(i), 1.0, float(i)] for i in range(30)])
    circ = np.zeros((0, 3))
    grid = build_grid(seg, circ, 0.5)
    # A point far outside the grid, and a side with nothing on it.
    assert min_distance(100.0, -50.0, seg, circ, grid) == BRUTE_MIN(100.0, -50.0, seg, circ)
    assert side_distance(0.5, -1.0, 0.0, -1.0, seg, circ, grid) == math.inf


@settings(max_examples=150, deadline=None)
@given(w=worlds(), x=coord, y=coord, yaw=st.floats(-4.0, 4.0), side=st.sampled_from([-1.0, 1.0]))
def test_the_joint_search_gives_both_distances_of_the_brute_force(w, x, y, yaw, side) -> None:
    seg, circ, cell = w
    grid = build_grid(seg, circ, cell)
    got = side_and_min_distance(x, y, yaw, side, seg, circ, grid)
    assert got == (BRUTE_SIDE(x, y, yaw, side, seg, circ), BRUTE_MIN(x, y, seg, circ))


def test_distances_on_a_ragged_map_equal_the_brute_force() -> None:
    """Many short segments, as an occupancy map's boundary has: the searches read several
    rings of runs and pass over cells beyond the best distance."""
    rng = np.random.default_rng(7)
    solid = rng.random((60, 80)) < 0.08
    solid[:, :2] = solid[:, -2:] = True
    solid[:2, :] = solid[-2:, :] = True
    seg = np.ascontiguousarray(boundary_segments(solid, 0.05))
    circ = np.array([[1.0, 1.5, 0.2]])
    for cell in (None, 0.07, 0.3):
        grid = build_grid(seg, circ, cell)
        x0, y0, near, near_nx, near_ny, reach, _ = _near_cells(grid)
        beyond_reach = 0  # side distances the near lists do not settle: the ring search's
        for x, y, yaw in rng.uniform((0.0, 0.0, -4.0), (4.0, 3.0, 4.0), (300, 3)):
            i, j = math.floor((x - x0) / near), math.floor((y - y0) / near)
            c_reach = reach[j * near_nx + i] if 0 <= i < near_nx and 0 <= j < near_ny else -1.0
            for side in (-1.0, 1.0):
                want = (BRUTE_SIDE(x, y, yaw, side, seg, circ), BRUTE_MIN(x, y, seg, circ))
                assert side_and_min_distance(x, y, yaw, side, seg, circ, grid) == want
                assert side_distance(x, y, yaw, side, seg, circ, grid) == want[0]
                assert min_distance(x, y, seg, circ, grid) == want[1]
                beyond_reach += want[0] > c_reach
        assert 0 < beyond_reach < 600
