"""The lidar's grid over a world: every short segment and small circle filed once, in
the cell of its midpoint or centre, as contiguous columns.

A scan of a large map (a ROS occupancy map has thousands of wall pieces a few
centimetres long) reads the obstacles in range of the sensor. Listed in every cell they
overlap (``spatial_index.build_grid``, which the distance queries use), they come with
duplicates to drop and one indirect load per coordinate. Filed once per cell of their
midpoint and stored cell after cell as columns, the obstacles of a row of cells are one
contiguous run, which ``lidar.cast_ranges_grid`` copies into the sensor frame and casts in
passes that LLVM vectorises.

A segment is *short* when it is no longer than a cell: every point of it lies within
half its length of its midpoint, so one whose midpoint's cell lies beyond ``range_max_m
+ reach_m`` of the sensor (``reach_m``: the largest half length of a short segment and
the largest radius of a small circle) is out of range. Longer segments and larger circles
are few; they are kept apart and tested one by one.

The grid (``build_lidar_grid``) is a tuple of seven arrays:

* ``meta``: ``(6,)`` float64 ``x0_m, y0_m, cell_m, nx, ny, reach_m``: cell ``(i, j)``
  covers ``[x0 + i cell, x0 + (i + 1) cell) x [y0 + j cell, y0 + (j + 1) cell)`` and has
  the index ``c = j nx + i``;
* ``seg_start``: ``(nx ny + 1,)`` int64 and ``seg_cols``: ``(4, S)`` float64 rows ``x0, y0,
  x1, y1`` of the short segments, cell ``c``'s in columns ``seg_start[c]:seg_start[c + 1]``;
* ``seg_long``: ``(4, L)`` the other segments, in the same rows;
* ``circ_start``, ``circ_cols`` ``(3, Ks)`` (rows ``cx, cy, r``) and ``circ_long``
  ``(3, Kl)``: the same for the circles (small: radius at most half a cell).

The coordinates are copies of the world's, so a cast from the grid computes the same
floats as one from the world's arrays. A world of at most ``CULL_MIN_ITEMS`` obstacles
gets one cell, and ``cast_ranges_grid`` casts it whole (``cast_ranges_dirs``), which is
as fast.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["CULL_MIN_ITEMS", "LidarGrid", "build_lidar_grid", "lidar_grid_cells"]

#: A world of at most this many segments and circles gets a grid of one cell: the lidar
#: casts it whole, which is as fast as any cull.
CULL_MIN_ITEMS = 128
# The grid has at most this many cells along either axis.
_MAX_CELLS_PER_AXIS = 1024

LidarGrid = tuple[
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.float64],
    NDArray[np.float64],
]


def build_lidar_grid(
    segments: NDArray[np.float64], circles: NDArray[np.float64], cell_m: float | None = None
) -> LidarGrid:
    """The lidar grid of ``(M, 4)`` segments and ``(K, 3)`` circles (module docstring).

    Args:
        segments, circles: the world's arrays.
        cell_m: the cell size, metres (> 0), at least ``1 / 1024`` of the world's
            longer side; by default ``sqrt(area / (M + K))`` of its bounding box (about
            one obstacle per cell), and one cell for at most ``CULL_MIN_ITEMS``
            obstacles.
    """
    seg = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    circ = np.asarray(circles, dtype=np.float64).reshape(-1, 3)
    xs = np.concatenate((seg[:, 0], seg[:, 2], circ[:, 0] - circ[:, 2], circ[:, 0] + circ[:, 2]))
    ys = np.concatenate((seg[:, 1], seg[:, 3], circ[:, 1] - circ[:, 2], circ[:, 1] + circ[:, 2]))
    total = seg.shape[0] + circ.shape[0]
    x0 = float(xs.min()) if xs.size else 0.0
    y0 = float(ys.min()) if ys.size else 0.0
    width = float(xs.max()) - x0 if xs.size else 0.0
    height = float(ys.max()) - y0 if ys.size else 0.0
    longer = max(width, height, 1e-9)
    if cell_m is None and total <= CULL_MIN_ITEMS:
        cell = 2.0 * longer  # one cell, whatever rounds
    else:
        if cell_m is None:
            cell_m = math.sqrt(max(width * height, 1e-18) / total)
        cell = max(float(cell_m), longer / _MAX_CELLS_PER_AXIS, 1e-9)
    nx = max(1, math.floor(width / cell) + 1)
    ny = max(1, math.floor(height / cell) + 1)

    lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    short = lengths <= cell
    seg_start, seg_cols = _file(
        0.5 * (seg[short, 0] + seg[short, 2]), 0.5 * (seg[short, 1] + seg[short, 3]),
        seg[short], x0, y0, cell, nx, ny,
    )  # fmt: skip
    small = circ[:, 2] <= 0.5 * cell
    circ_start, circ_cols = _file(circ[small, 0], circ[small, 1], circ[small], x0, y0, cell, nx, ny)
    reach = max(
        0.5 * float(lengths[short].max()) if short.any() else 0.0,
        float(circ[small, 2].max()) if small.any() else 0.0,
    )
    meta = np.array([x0, y0, cell, float(nx), float(ny), reach])
    seg_long = np.ascontiguousarray(seg[~short].T)
    circ_long = np.ascontiguousarray(circ[~small].T)
    return meta, seg_start, seg_cols, seg_long, circ_start, circ_cols, circ_long


def lidar_grid_cells(grid: LidarGrid) -> int:
    """The number of cells of ``grid`` (1: the lidar casts the whole world)."""
    return int(grid[0][3]) * int(grid[0][4])


def _file(
    key_x: NDArray[np.float64],
    key_y: NDArray[np.float64],
    rows: NDArray[np.float64],
    x0: float,
    y0: float,
    cell: float,
    nx: int,
    ny: int,
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """``(start, cols)``: ``rows`` (one obstacle each) as columns ordered by the cell of
    their ``(key_x, key_y)`` (stable, so by index within a cell), and the CSR offsets."""
    i = np.clip(np.floor((key_x - x0) / cell), 0, nx - 1).astype(np.int64)
    j = np.clip(np.floor((key_y - y0) / cell), 0, ny - 1).astype(np.int64)
    c = j * nx + i
    order = np.argsort(c, kind="stable")
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    start[1:] = np.cumsum(np.bincount(c, minlength=nx * ny))
    return start, np.ascontiguousarray(rows[order].T)
