"""The lidar's grid over a world: every short segment and small circle filed in the cell
of its midpoint or centre, as contiguous columns; an occupancy map's walls by the side
their free cells lie on.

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

**Solid sides.** A world built from an occupancy map (``World.solid_cells``) knows which
side of each wall is solid. A wall seen from its solid side cannot be the first thing a
beam from a sensor in free space meets: to reach the wall from that side the beam has
entered the solid, through a wall that faces it and lies nearer. Such a world's short
walls are filed in four *sheets*, one per side their free cells lie on: the horizontal
walls with free cells above (below) by rows of cells, the vertical walls with free cells
to the right (left) by columns; a wall whose solid side changes along it goes in both
sheets of its axis. A row of cells wholly above the sensor holds only walls that face it
in the sheet of walls with free cells below, so a scan reads one sheet of each row and
one of each column, about half the walls in range, each test a comparison per row
rather than per wall (``lidar.cast_ranges_grid``). A sensor that is not inside a free
cell by more than ``FREE_MARGIN_M`` (in a wall, at a cell's edge, outside the map) reads
every sheet, which is the whole-world cast.

The grid (``build_lidar_grid``) is a tuple of eight arrays:

* ``meta``: ``(10,)`` float64 ``x0_m, y0_m, cell_m, nx, ny, reach_m, sheets, sx0_m,
  sy0_m, sres_m``: cell ``(i, j)`` covers ``[x0 + i cell, x0 + (i + 1) cell) x [y0 + j
  cell, y0 + (j + 1) cell)``; ``sheets`` is 1 (every short segment in sheet 0, by rows)
  or 4 (the sheets above, in that order); ``sx0, sy0, sres`` place the solid cells;
* ``seg_start``: ``(sheets (nx ny + 1),)`` int64, each sheet's offsets after the last's,
  and ``seg_cols``: ``(4, S)`` float64 rows ``x0, y0, x1, y1`` of the short segments: in
  sheet ``k``, cell ``c``'s are columns ``seg_start[k (nx ny + 1) + c]`` up to the next
  offset, with ``c = j nx + i`` in a sheet by rows and ``c = i ny + j`` by columns;
* ``seg_long``: ``(6, L)`` the other segments, in the same rows, then the unit normal
  towards their free side (``0, 0`` when that is not known);
* ``circ_start``, ``circ_cols`` ``(3, Ks)`` (rows ``cx, cy, r``) and ``circ_long``
  ``(3, Kl)``: the same for the circles (small: radius at most half a cell), by rows;
* ``solid``: ``(H, W)`` uint8, the solid cells (``(0, 0)`` without them).

The coordinates are copies of the world's, so a cast from the grid computes the same
floats as one from the world's arrays. A world of at most ``CULL_MIN_ITEMS`` obstacles
gets one cell, and ``cast_ranges_grid`` casts it whole (``cast_ranges_dirs``), which is
as fast.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .solid_cells import SolidCells

__all__ = ["CULL_MIN_ITEMS", "FREE_MARGIN_M", "LidarGrid", "build_lidar_grid", "lidar_grid_cells"]

#: A world of at most this many segments and circles gets a grid of one cell: the lidar
#: casts it whole, which is as fast as any cull.
CULL_MIN_ITEMS = 128
#: A sensor closer than this to the edge of its free cell (metres) reads every sheet: far
#: above the rounding of a coordinate, so the sensor is outside the solid cells for the
#: floats the cast computes with.
FREE_MARGIN_M = 1e-9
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
    NDArray[np.uint8],
]


def build_lidar_grid(
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    cell_m: float | None = None,
    *,
    solid_cells: SolidCells | None = None,
) -> LidarGrid:
    """The lidar grid of ``(M, 4)`` segments and ``(K, 3)`` circles (module docstring).

    Args:
        segments, circles: the world's arrays.
        cell_m: the cell size, metres (> 0), at least ``1 / 1024`` of the world's
            longer side; by default ``sqrt(area / (M + K))`` of its bounding box (about
            one obstacle per cell), and one cell for at most ``CULL_MIN_ITEMS``
            obstacles.
        solid_cells: the cells whose walls ``segments`` are
            (``SolidCells.boundary_segments()``), or None: with them the short walls are
            filed in four sheets by their solid side.

    Raises:
        ValueError: ``solid_cells`` whose walls are not ``segments``.
    """
    seg = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    if solid_cells is not None and not np.array_equal(solid_cells.boundary_segments(), seg):
        raise ValueError("solid_cells: their walls (boundary_segments) must be the segments")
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
    mid_x = 0.5 * (seg[:, 0] + seg[:, 2])
    mid_y = 0.5 * (seg[:, 1] + seg[:, 3])
    normals = np.zeros((seg.shape[0], 2))
    if solid_cells is None or nx * ny == 1:
        sheets = 1
        seg_start, seg_cols = _file(mid_x[short], mid_y[short], seg[short], x0, y0, cell, nx, ny)
        solid = np.zeros((0, 0), dtype=np.uint8)
        place = (0.0, 0.0, 1.0)
    else:
        sheets = 4
        solid = solid_cells.solid_array()
        place = (solid_cells.origin_x_m, solid_cells.origin_y_m, solid_cells.resolution_m)
        side = solid_cells.boundary_sides.astype(np.float64)
        horizontal = seg[:, 1] == seg[:, 3]
        normals[horizontal, 1] = side[horizontal]
        normals[~horizontal, 0] = side[~horizontal]
        starts = []
        cols = []
        for by_rows, sign in ((True, 1.0), (True, -1.0), (False, 1.0), (False, -1.0)):
            pick = short & (horizontal == by_rows) & (side != -sign)
            if by_rows:
                start, c = _file(mid_x[pick], mid_y[pick], seg[pick], x0, y0, cell, nx, ny)
            else:  # by columns: cell (i, j) is c = i ny + j
                start, c = _file(mid_y[pick], mid_x[pick], seg[pick], y0, x0, cell, ny, nx)
            starts.append(start + sum(p.shape[1] for p in cols))
            cols.append(c)
        seg_start = np.concatenate(starts)
        seg_cols = np.ascontiguousarray(np.hstack(cols))
    small = circ[:, 2] <= 0.5 * cell
    circ_start, circ_cols = _file(circ[small, 0], circ[small, 1], circ[small], x0, y0, cell, nx, ny)
    reach = max(
        0.5 * float(lengths[short].max()) if short.any() else 0.0,
        float(circ[small, 2].max()) if small.any() else 0.0,
    )
    meta = np.array([x0, y0, cell, float(nx), float(ny), reach, float(sheets), *place])
    seg_long = np.ascontiguousarray(np.hstack((seg[~short], normals[~short])).T)
    circ_long = np.ascontiguousarray(circ[~small].T)
    return meta, seg_start, seg_cols, seg_long, circ_start, circ_cols, circ_long, solid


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
