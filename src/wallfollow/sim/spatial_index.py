"""A uniform grid over a world's segments and circles, and the geometry queries the step makes.

Every step asks the world two questions: the clearance of the body (in
``robot.advance``, and at the new pose) and the distance to the nearest surface on the
followed side (the true wall error); the lidar has a grid of its own
(``lidar_grid``). Answered by a pass over every
segment, each costs time in proportion to the world's size; a ROS map of a building has
thousands of short segments. The grid makes each question cost in proportion to the
geometry *near* the robot instead.

The grid (``build_grid``) is a tuple of three arrays, ``(meta, start, items)``, which
hold two indexes: the cells, and the near cells (half the size):

* ``meta``: float64 ``x0_m, y0_m, cell_m, nx, ny, near_m, near_nx, near_ny`` and then
  ``reach_m`` of each near cell: cell ``(i, j)`` covers
  ``[x0 + i cell, x0 + (i + 1) cell) x [y0 + j cell, y0 + (j + 1) cell)`` and has the
  index ``c = j nx + i``; near cell ``(i, j)`` the same with ``near_m``, ``near_nx``;
* ``start``: int64, ``nx ny + 1`` offsets of the cells and then ``near_nx near_ny + 1``
  of the near cells, and ``items``: int64 item ids, in CSR form: cell ``c`` holds
  ``items[start[c]:start[c + 1]]``, near cell ``c`` the same from ``start[nx ny + 1 +
  c]``, each list in ascending order. Item ``i < M`` is segment ``i``, item ``M + k`` is
  circle ``k``. An item is listed in every cell its bounding box (padded by ``PAD_M``)
  overlaps, so a cell lists everything that reaches into it. A near cell lists every
  item within its ``reach_m`` of it: the distance from the near cell's centre to the
  nearest item plus its half diagonal (and ``PAD_M``), which no point of the near cell
  is farther from its nearest item (``inf``: the list holds every item).

The queries are ``numba.njit(cache=True)`` kernels, called as they are by the plain
loop (``robot.advance``, ``stepper.measure``) and from the compiled episode,
so both paths run the same machine code. Each returns *exactly* the float the pass over
every item returns (``geometry.min_distance_to_walls_loop``, ``robot.side_wall_distance``):
the per-item formulas are the same, written out here so
that this file compiles on its own (numba's cache notices edits to this file only), and
only items that cannot change the minimum are left out:

* ``min_distance``, ``side_and_min_distance``: at a point in a near cell, its list
  holds the nearest item, so one pass over it gives the distance. It also holds every
  item nearer than its reach, and no item's side distance is below its distance, so the
  side distance from the list is exact when it is within the reach; else (and outside
  the near cells) the cells' ring search below goes on from what the list gave.
* ``min_distance``, ``side_distance``, ``side_and_min_distance``, ``escape_length``: the
  cells are searched in square rings around the query point's cell, and the search stops
  once the best distance found is ``PAD_M`` below the distance from the point to the
  outside of the rings searched, which bounds every item not yet seen. The distance
  queries also pass over the cells of a ring farther from the point than the best
  distance so far (plus ``PAD_M``): the item at the minimum is listed in the cell that
  holds its nearest point, which is no farther than that distance. They read a ring's
  row of cells as one run of ``cell_items`` (the cells of a row are consecutive), so a
  ring costs a few runs, not one loop per cell.

The tests (``tests/sim/test_spatial_index.py``) check the equalities bit for bit on
random worlds and cell sizes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "MAX_CELLS_PER_AXIS",
    "PAD_M",
    "build_grid",
    "escape_length",
    "grid_cells",
    "min_distance",
    "side_and_min_distance",
    "side_distance",
]

#: Padding (m) of every item's box when it is filed into cells, and the margin by which
#: a ring search's best distance must undercut the bound on everything unseen; far above
#: the rounding of coordinates of ~1e3 m and far below any physical scale.
PAD_M = 1e-6
#: The grid has at most this many cells along either axis.
MAX_CELLS_PER_AXIS = 1024
# A world of at most this many items is one cell: a pass over it is as fast as any search.
_ONE_CELL_ITEMS = 16
# The near cells are half a cell wide (shorter lists, more cells to build), but at most
# this many per item: building a near cell costs a search and a gather.
_NEAR_CELLS_PER_ITEM = 4

SegmentGrid = tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]


# ---------------------------------------------------------------------- building
def build_grid(
    segments: NDArray[np.float64], circles: NDArray[np.float64], cell_m: float | None = None
) -> SegmentGrid:
    """The grid of ``(M, 4)`` segments and ``(K, 3)`` circles (see the module docstring).

    Args:
        segments, circles: the world's arrays (``M + K >= 1``).
        cell_m: the cell size, metres (> 0); by default ``sqrt(area / (M + K))`` of the
            world's bounding box, about one item per cell, at least ``1 / MAX_CELLS_PER_AXIS``
            of the longer side, and one cell for at most 16 items.
    """
    seg = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    circ = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
    lo_x = np.concatenate((np.minimum(seg[:, 0], seg[:, 2]), circ[:, 0] - circ[:, 2])) - PAD_M
    hi_x = np.concatenate((np.maximum(seg[:, 0], seg[:, 2]), circ[:, 0] + circ[:, 2])) + PAD_M
    lo_y = np.concatenate((np.minimum(seg[:, 1], seg[:, 3]), circ[:, 1] - circ[:, 2])) - PAD_M
    hi_y = np.concatenate((np.maximum(seg[:, 1], seg[:, 3]), circ[:, 1] + circ[:, 2])) + PAD_M
    total = lo_x.shape[0]
    x0, y0 = float(lo_x.min()), float(lo_y.min())
    width, height = float(hi_x.max()) - x0, float(hi_y.max()) - y0
    longer = max(width, height)
    if cell_m is None:
        if total <= _ONE_CELL_ITEMS:
            cell_m = longer
        else:
            cell_m = math.sqrt(width * height / total)
    cell = max(float(cell_m), longer / MAX_CELLS_PER_AXIS, 1e-9)
    nx = max(1, math.ceil(width / cell))
    ny = max(1, math.ceil(height / cell))
    cell_start, cell_items = _file_items(lo_x, hi_x, lo_y, hi_y, x0, y0, cell, nx, ny)
    near = max(0.5 * cell, math.sqrt(width * height / (_NEAR_CELLS_PER_ITEM * total)), 1e-9)
    near_nx = min(max(1, math.ceil(width / near)), MAX_CELLS_PER_AXIS)
    near_ny = min(max(1, math.ceil(height / near)), MAX_CELLS_PER_AXIS)
    near = max(near, width / near_nx, height / near_ny)
    head = np.array([x0, y0, cell, float(nx), float(ny), near, float(near_nx), float(near_ny)])
    near_start, near_items, reach = _near_lists(seg, circ, head, cell_start, cell_items)
    # The near lists follow the cells' lists, their offsets after the cells' offsets.
    start = np.concatenate((cell_start, near_start + cell_items.shape[0]))
    return np.concatenate((head, reach)), start, np.concatenate((cell_items, near_items))


@njit(cache=True)
def _file_items(
    lo_x: NDArray[np.float64],
    hi_x: NDArray[np.float64],
    lo_y: NDArray[np.float64],
    hi_y: NDArray[np.float64],
    x0: float,
    y0: float,
    cell: float,
    nx: int,
    ny: int,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(cell_start, cell_items)``: item ``k`` (box ``lo_x[k]..hi_x[k]`` by
    ``lo_y[k]..hi_y[k]``) listed in every cell its box overlaps, in ascending ``k`` per
    cell; a counting sort, two passes over the items."""
    total = lo_x.shape[0]
    box = np.empty((total, 4), dtype=np.int64)  # i0, i1, j0, j1
    cell_start = np.zeros(nx * ny + 1, dtype=np.int64)
    for k in range(total):
        box[k, 0] = _cell_of(lo_x[k], x0, cell, nx)
        box[k, 1] = _cell_of(hi_x[k], x0, cell, nx)
        box[k, 2] = _cell_of(lo_y[k], y0, cell, ny)
        box[k, 3] = _cell_of(hi_y[k], y0, cell, ny)
        for j in range(box[k, 2], box[k, 3] + 1):
            for i in range(box[k, 0], box[k, 1] + 1):
                cell_start[j * nx + i + 1] += 1
    for c in range(nx * ny):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    cell_items = np.empty(cell_start[-1], dtype=np.int64)
    for k in range(total):
        for j in range(box[k, 2], box[k, 3] + 1):
            for i in range(box[k, 0], box[k, 1] + 1):
                c = j * nx + i
                cell_items[fill[c]] = k
                fill[c] += 1
    return cell_start, cell_items


def grid_cells(grid: SegmentGrid) -> int:
    """The number of cells of ``grid`` (1: every query is a pass over the world)."""
    return int(grid[0][3]) * int(grid[0][4])


@njit(cache=True)
def _near_lists(
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    meta: NDArray[np.float64],
    start: NDArray[np.int64],
    items: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """``(near_start, near_items, reach)`` of the near cells (``meta[5:8]``) over the
    grid's cells (``start``, ``items``): each near cell lists every item within
    ``reach`` of the cell: the distance from its centre to the nearest item plus its
    half diagonal (and ``PAD_M``), which bounds the distance from any point of the cell
    to its nearest item; ``inf`` where the list holds every item. The items within
    reach are among those the grid's cells within reach list."""
    x0 = meta[0]
    y0 = meta[1]
    cell = meta[2]
    nx = int(meta[3])
    ny = int(meta[4])
    near = meta[5]
    near_nx = int(meta[6])
    n = near_nx * int(meta[7])
    total = segments.shape[0] + circles.shape[0]
    half_diag = 0.5 * math.sqrt(2.0) * near * (1.0 + 1e-12)
    reach = np.empty(n)
    seen = np.full(total, -1, dtype=np.int64)
    near_start = np.zeros(n + 1, dtype=np.int64)
    near_items = np.empty(max(16, 4 * n), dtype=np.int64)
    size = 0
    for c in range(n):
        bx0 = x0 + (c % near_nx) * near
        by0 = y0 + (c // near_nx) * near
        bx1 = bx0 + near
        by1 = by0 + near
        nearest = _ring_min_distance(
            bx0 + 0.5 * near, by0 + 0.5 * near, segments, circles, meta, start, items
        )
        reach[c] = nearest + half_diag + PAD_M
        u = reach[c] + PAD_M
        i_lo = _cell_of(bx0 - u, x0, cell, nx)
        i_hi = _cell_of(bx1 + u, x0, cell, nx)
        for j in range(_cell_of(by0 - u, y0, cell, ny), _cell_of(by1 + u, y0, cell, ny) + 1):
            for p in range(start[j * nx + i_lo], start[j * nx + i_hi + 1]):
                k = items[p]
                if seen[k] == c:
                    continue
                seen[k] = c
                if _item_lower_bound(segments, circles, k, bx0, by0, bx1, by1, half_diag) <= u:
                    if size == near_items.shape[0]:
                        grown = np.empty(2 * size, dtype=np.int64)
                        grown[:size] = near_items
                        near_items = grown
                    near_items[size] = k
                    size += 1
        near_start[c + 1] = size
        if size - near_start[c] == total:
            reach[c] = math.inf
    return near_start, near_items[:size].copy(), reach


@njit(cache=True, inline="always")
def _item_lower_bound(
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    k: int,
    bx0: float,
    by0: float,
    bx1: float,
    by1: float,
    half_diag: float,
) -> float:
    """A lower bound of the distance from item ``k`` to the box ``bx0..bx1`` by
    ``by0..by1`` (half diagonal ``half_diag``): the larger of the distance between the
    item's bounding box and the box, and the distance from the item to the box's centre
    less the half diagonal."""
    cx = 0.5 * (bx0 + bx1)
    cy = 0.5 * (by0 + by1)
    m = segments.shape[0]
    if k < m:
        ax = segments[k, 0]
        ay = segments[k, 1]
        bx = segments[k, 2]
        by = segments[k, 3]
        lo_x = min(ax, bx)
        hi_x = max(ax, bx)
        lo_y = min(ay, by)
        hi_y = max(ay, by)
        centre = _segment_distance_sqrt(cx, cy, ax, ay, bx, by)
    else:
        q = k - m
        r = circles[q, 2]
        lo_x = circles[q, 0] - r
        hi_x = circles[q, 0] + r
        lo_y = circles[q, 1] - r
        hi_y = circles[q, 1] + r
        centre = abs(math.hypot(circles[q, 0] - cx, circles[q, 1] - cy) - r)
    dx = max(lo_x - bx1, bx0 - hi_x, 0.0)
    dy = max(lo_y - by1, by0 - hi_y, 0.0)
    return max(math.hypot(dx, dy), centre - half_diag)


@njit(cache=True, inline="always")
def _near_cell(px: float, py: float, meta: NDArray[np.float64]) -> int:
    """The index of the near cell holding ``(px, py)``, ``-1`` outside the near cells."""
    fx = (px - meta[0]) / meta[5]
    fy = (py - meta[1]) / meta[5]
    nx = meta[6]
    if 0.0 <= fx < nx and 0.0 <= fy < meta[7]:
        return int(fy) * int(nx) + int(fx)
    return -1


# ---------------------------------------------------------------------- ring search
@njit(cache=True, inline="always")
def _cell_of(v: float, origin: float, cell: float, n: int) -> int:
    """The cell index of coordinate ``v`` along one axis, clamped to ``0..n-1``."""
    k = math.floor((v - origin) / cell)
    if k < 0.0:
        return 0
    if k > n - 1:
        return n - 1
    return int(k)


@njit(cache=True, inline="always")
def _unseen_bound(
    px: float,
    py: float,
    ci: int,
    cj: int,
    r: int,
    x0: float,
    y0: float,
    cell: float,
    nx: int,
    ny: int,
) -> float:
    """Distance from ``(px, py)`` to the part of the grid outside the rings ``0..r``
    around cell ``(ci, cj)`` (``inf`` when they cover the grid): a lower bound of the
    distance to any item not listed in those rings."""
    lb = math.inf
    if ci - r > 0:
        lb = min(lb, px - (x0 + (ci - r) * cell))
    if ci + r < nx - 1:
        lb = min(lb, x0 + (ci + r + 1) * cell - px)
    if cj - r > 0:
        lb = min(lb, py - (y0 + (cj - r) * cell))
    if cj + r < ny - 1:
        lb = min(lb, y0 + (cj + r + 1) * cell - py)
    return lb


@njit(cache=True, inline="always")
def _segment_distance_below(
    px: float, py: float, segments: NDArray[np.float64], i: int, best: float
) -> float:
    """``geometry.min_distance_to_walls_loop``'s distance to segment ``i`` where it may
    be below ``best``, else ``inf``.

    ``hypot`` costs several times the sum of squares of the same offset; it is skipped
    only when that sum exceeds ``best ** 2`` by a relative 1e-12, far more than the
    rounding that separates the two, so the minimum over items is the same float."""
    x0 = segments[i, 0]
    y0 = segments[i, 1]
    dx = segments[i, 2] - x0
    dy = segments[i, 3] - y0
    len2 = dx * dx + dy * dy
    t = 0.0
    if len2 > 0.0:
        t = min(1.0, max(0.0, ((px - x0) * dx + (py - y0) * dy) / len2))
    ex = x0 + t * dx - px
    ey = y0 + t * dy - py
    if ex * ex + ey * ey > best * best * (1.0 + 1e-12):
        return math.inf
    return math.hypot(ex, ey)


@njit(cache=True, inline="always")
def _segment_offset(
    px: float, py: float, x0: float, y0: float, x1: float, y1: float
) -> tuple[float, float]:
    """The offset from ``(px, py)`` to the nearest point of the segment, term for term
    as ``geometry.point_segment_distance_scalar`` computes it (and, up to the clamp
    written with ``min`` and ``max``, which gives the same ``t``, as
    ``_segment_distance_below`` does)."""
    dx = x1 - x0
    dy = y1 - y0
    len2 = dx * dx + dy * dy
    if len2 > 0.0:
        t = ((px - x0) * dx + (py - y0) * dy) / len2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    else:
        t = 0.0
    return x0 + t * dx - px, y0 + t * dy - py


@njit(cache=True, inline="always")
def _segment_distance_sqrt(
    px: float, py: float, x0: float, y0: float, x1: float, y1: float
) -> float:
    """``geometry.point_segment_distance_scalar``, term for term."""
    ex, ey = _segment_offset(px, py, x0, y0, x1, y1)
    return math.sqrt(ex * ex + ey * ey)


@njit(cache=True, inline="always")
def _ring_run(
    j: int,
    r: int,
    part: int,
    px: float,
    py: float,
    reach: float,
    ci: int,
    cj: int,
    x0: float,
    y0: float,
    cell: float,
    nx: int,
    start: NDArray[np.int64],
) -> tuple[int, int]:
    """The run ``cell_items[lo:hi]`` of the cells of row ``j`` in ring ``r`` around cell
    ``(ci, cj)`` that come within ``reach`` of ``(px, py)`` (``lo >= hi``: none): on the
    ring's first and last row (``part`` 0) its cells ``ci - r .. ci + r``, on a row between
    them one end, the left (``part`` 0) or the right (``part`` 1)."""
    row_lo = y0 + j * cell
    dy = max(row_lo - py, py - (row_lo + cell), 0.0)
    if dy > reach:
        return 0, 0
    if j == cj - r or j == cj + r:
        i_lo = ci - r
        i_hi = ci + r
    else:
        i_lo = ci - r if part == 0 else ci + r
        i_hi = i_lo
    if reach < math.inf:
        half = math.sqrt(reach * reach - dy * dy)
        if x0 + (i_lo + 1) * cell < px - half:
            i_lo = max(i_lo, int(math.floor((px - half - x0) / cell)))
        if x0 + i_hi * cell > px + half:
            i_hi = min(i_hi, int(math.floor((px + half - x0) / cell)))
    i_lo = max(i_lo, 0)
    i_hi = min(i_hi, nx - 1)
    if i_lo > i_hi:
        return 0, 0
    return start[j * nx + i_lo], start[j * nx + i_hi + 1]


@njit(cache=True)
def min_distance(
    px: float,
    py: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
) -> float:
    """Distance (m) from ``(px, py)`` to the nearest segment or circle rim: exactly
    ``geometry.min_distance_to_walls_loop(px, py, segments, circles)`` (compiled)."""
    meta, start, items = grid
    c = _near_cell(px, py, meta)
    if c < 0:
        return _ring_min_distance(px, py, segments, circles, meta, start, items)
    c += int(meta[3]) * int(meta[4]) + 1
    m = segments.shape[0]
    best = math.inf
    for p in range(start[c], start[c + 1]):
        k = items[p]
        if k < m:
            d = _segment_distance_below(px, py, segments, k, best)
        else:
            q = k - m
            d = abs(math.hypot(circles[q, 0] - px, circles[q, 1] - py) - circles[q, 2])
        if d < best:
            best = d
    return best


@njit(cache=True, inline="always")
def _ring_min_distance(
    px: float,
    py: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    meta: NDArray[np.float64],
    start: NDArray[np.int64],
    items: NDArray[np.int64],
) -> float:
    """``min_distance`` by the ring search of the grid's cells."""
    x0 = meta[0]
    y0 = meta[1]
    cell = meta[2]
    nx = int(meta[3])
    ny = int(meta[4])
    m = segments.shape[0]
    ci = _cell_of(px, x0, cell, nx)
    cj = _cell_of(py, y0, cell, ny)
    best = math.inf
    r = 0
    while True:
        for j in range(max(cj - r, 0), min(cj + r, ny - 1) + 1):
            for part in range(2 if 0 < r and cj - r < j < cj + r else 1):
                lo, hi = _ring_run(
                    j, r, part, px, py, best + PAD_M, ci, cj, x0, y0, cell, nx, start
                )
                for p in range(lo, hi):
                    k = items[p]
                    if k < m:
                        d = _segment_distance_below(px, py, segments, k, best)
                    else:
                        k -= m
                        d = abs(math.hypot(circles[k, 0] - px, circles[k, 1] - py) - circles[k, 2])
                    if d < best:
                        best = d
        lb = _unseen_bound(px, py, ci, cj, r, x0, y0, cell, nx, ny)
        if lb == math.inf or best <= lb - PAD_M:
            return best
        r += 1


@njit(cache=True)
def side_and_min_distance(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    side_sign: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
) -> tuple[float, float]:
    """``(side_distance(...), min_distance(...))`` at one pose, from one search: every
    step asks both, and the two searches would read the same cells.

    In a near cell, one pass over its list gives the distance, and the side distance
    when that is within the cell's reach (every item farther than the reach is off the
    list, and an item's side distance is never below its distance); otherwise the ring
    search finds the side distance, from the distance and the list's side distance.
    The side distance is never below the distance, so the ring search for it goes on
    (over the same rings, by the same bound) after the distance is settled."""
    meta, start, items = grid
    nx_ = -side_sign * math.sin(yaw_rad)
    ny_ = side_sign * math.cos(yaw_rad)
    hx = math.cos(yaw_rad)
    hy = math.sin(yaw_rad)
    x0 = meta[0]
    y0 = meta[1]
    cell = meta[2]
    nx = int(meta[3])
    ny = int(meta[4])
    best = math.inf  # the distance
    side = math.inf
    settled = False  # best is the distance: no unseen item can undercut it
    # Ring -1 is the near cell's list (none outside the near cells).
    c = _near_cell(x_m, y_m, meta)
    first = nx * ny + 1 + c
    ci = _cell_of(x_m, x0, cell, nx)
    cj = _cell_of(y_m, y0, cell, ny)
    m = segments.shape[0]
    r = -1 if c >= 0 else 0
    while True:
        for j in range(max(cj - r, 0) if r >= 0 else 0, min(cj + r, ny - 1) + 1 if r >= 0 else 1):
            for part in range(2 if 0 < r and cj - r < j < cj + r else 1):
                if r < 0:
                    lo = start[first]
                    hi = start[first + 1]
                else:
                    # max: rounding may leave a side distance an ulp below the distance.
                    reach = max(best, side) + PAD_M
                    lo, hi = _ring_run(j, r, part, x_m, y_m, reach, ci, cj, x0, y0, cell, nx, start)
                for p in range(lo, hi):
                    k = items[p]
                    if k >= m:
                        q = k - m
                        if not settled:
                            cx = circles[q, 0]
                            cy = circles[q, 1]
                            d = abs(math.hypot(cx - x_m, cy - y_m) - circles[q, 2])
                            if d < best:
                                best = d
                        d = _side_circle(x_m, y_m, nx_, ny_, hx, hy, circles, q)
                        if d < side:
                            side = d
                        continue
                    ax = segments[k, 0]
                    ay = segments[k, 1]
                    bx = segments[k, 2]
                    by = segments[k, 3]
                    sa = (ax - x_m) * nx_ + (ay - y_m) * ny_
                    sb = (bx - x_m) * nx_ + (by - y_m) * ny_
                    if sa < 0.0 or sb < 0.0:
                        if not settled:
                            d = _segment_distance_below(x_m, y_m, segments, k, best)
                            if d < best:
                                best = d
                        if sa >= 0.0 or sb >= 0.0:
                            d = _side_clipped(x_m, y_m, ax, ay, bx, by, sa, sb)
                            if d < side:
                                side = d
                        continue
                    ex, ey = _segment_offset(x_m, y_m, ax, ay, bx, by)
                    sq = ex * ex + ey * ey
                    if not settled and sq <= best * best * (1.0 + 1e-12):
                        d = math.hypot(ex, ey)
                        if d < best:
                            best = d
                    d = math.sqrt(sq)
                    if d < side:
                        side = d
        if r < 0:
            # The list holds the nearest item, and every item nearer than the reach.
            if side <= meta[8 + c]:
                return side, best
            settled = True
        else:
            lb = _unseen_bound(x_m, y_m, ci, cj, r, x0, y0, cell, nx, ny)
            if lb == math.inf:
                return side, best
            if best <= lb - PAD_M:
                settled = True
                if side <= lb - PAD_M:
                    return side, best
        r += 1


@njit(cache=True)
def side_distance(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    side_sign: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
) -> float:
    """Distance (m) from the centre to the nearest surface on the followed side
    (``side_sign``: -1 right, +1 left): exactly ``robot.side_wall_distance`` (compiled),
    whose docstring says what counts."""
    return side_and_min_distance(x_m, y_m, yaw_rad, side_sign, segments, circles, grid)[0]


@njit(cache=True, inline="always")
def _side_clipped(
    x_m: float, y_m: float, ax: float, ay: float, bx: float, by: float, sa: float, sb: float
) -> float:
    """``robot.side_wall_distance``'s distance to the segment ``a-b`` clipped to the
    half-plane where the signed offsets ``sa``, ``sb`` of its end points (along the
    half-plane's normal) are not negative; at least one of them is not."""
    if sa < 0.0:
        t = sa / (sa - sb)
        ax = ax + t * (bx - ax)
        ay = ay + t * (by - ay)
    elif sb < 0.0:
        t = sb / (sb - sa)
        bx = bx + t * (ax - bx)
        by = by + t * (ay - by)
    return _segment_distance_sqrt(x_m, y_m, ax, ay, bx, by)


@njit(cache=True, inline="always")
def _side_circle(
    x_m: float,
    y_m: float,
    nx: float,
    ny: float,
    hx: float,
    hy: float,
    circles: NDArray[np.float64],
    k: int,
) -> float:
    """``robot.side_wall_distance``'s distance to the rim of circle ``k`` in the
    half-plane of normal ``(nx, ny)`` (heading ``(hx, hy)``; ``inf``: none of it there)."""
    cx = circles[k, 0]
    cy = circles[k, 1]
    r = circles[k, 2]
    ex = x_m - cx
    ey = y_m - cy
    dc = math.hypot(ex, ey)
    if dc == 0.0:
        return r
    qx = cx + r * ex / dc
    qy = cy + r * ey / dc
    if (qx - x_m) * nx + (qy - y_m) * ny >= 0.0:
        return abs(dc - r)
    he = hx * ex + hy * ey
    disc = he * he - (dc * dc - r * r)
    if disc < 0.0:
        return math.inf
    root = math.sqrt(disc)
    return min(abs(-he - root), abs(-he + root))


@njit(cache=True)
def escape_length(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    v_mps: float,
    w_radps: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
    body_radius_m: float,
    band_m: float,
    margin_m: float,
) -> float:
    """Path length (m) the body can safely drive from a contact, 0 if it cannot.

    It can move only if the direction of motion ``u`` points away from every surface
    within ``band_m`` of the rim: ``u . n_i > 0`` with ``n_i`` the unit vector from the
    nearest surface point to the centre. A segment and a disk are convex, so the
    distance to one is a convex function along a straight line and grows at least by
    ``h (u . n_i)`` over a path ``h``; the arc leaves the tangent line by at most
    ``h^2 kappa / 2`` (``kappa = |w / v|``), so ``h <= min(u . n_i) / kappa`` still grows
    the distance by at least half that. Farther surfaces bound ``h`` by their clearance
    less ``margin_m``. ``robot.advance`` calls it with its contact band and margin.
    """
    meta, start, items = grid
    x0 = meta[0]
    y0 = meta[1]
    cell = meta[2]
    nx = int(meta[3])
    ny = int(meta[4])
    m = segments.shape[0]
    sgn = 1.0 if v_mps > 0.0 else -1.0
    ux = sgn * math.cos(yaw_rad)
    uy = sgn * math.sin(yaw_rad)
    min_dot = math.inf
    far = math.inf
    ci = _cell_of(x_m, x0, cell, nx)
    cj = _cell_of(y_m, y0, cell, ny)
    r = 0
    while True:
        for j in range(max(cj - r, 0), min(cj + r, ny - 1) + 1):
            step = 1 if (j == cj - r or j == cj + r) else 2 * r
            for i in range(ci - r, ci + r + 1, step):
                if i < 0 or i >= nx:
                    continue
                c = j * nx + i
                for p in range(start[c], start[c + 1]):
                    k = items[p]
                    if k < m:
                        sx0 = segments[k, 0]
                        sy0 = segments[k, 1]
                        dx = segments[k, 2] - sx0
                        dy = segments[k, 3] - sy0
                        d = _segment_distance_sqrt(x_m, y_m, sx0, sy0, sx0 + dx, sy0 + dy)
                        cl = d - body_radius_m
                        if cl >= band_m:
                            far = min(far, cl)
                            continue
                        len2 = dx * dx + dy * dy
                        t = 0.0
                        if len2 > 0.0:
                            t = min(1.0, max(0.0, ((x_m - sx0) * dx + (y_m - sy0) * dy) / len2))
                        gx = (x_m - (sx0 + t * dx)) / d
                        gy = (y_m - (sy0 + t * dy)) / d
                        min_dot = min(min_dot, ux * gx + uy * gy)
                    else:
                        k -= m
                        ex = x_m - circles[k, 0]
                        ey = y_m - circles[k, 1]
                        dc = math.hypot(ex, ey)
                        cl = abs(dc - circles[k, 2]) - body_radius_m
                        if cl >= band_m:
                            far = min(far, cl)
                            continue
                        min_dot = min(min_dot, (ux * ex + uy * ey) / dc)
        lb = _unseen_bound(x_m, y_m, ci, cj, r, x0, y0, cell, nx, ny)
        if lb == math.inf:
            break
        # Unseen items are at least lb - PAD_M from the centre: not in the band, and
        # no closer than the farther surfaces found.
        unseen = lb - PAD_M - body_radius_m
        if unseen >= band_m and far <= unseen:
            break
        r += 1
    if not min_dot > 0.0:
        return 0.0
    h = far - margin_m
    kappa = abs(w_radps / v_mps)
    if kappa > 0.0:
        h = min(h, min_dot / kappa)
    return h
