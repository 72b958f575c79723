"""Solid cells: an occupancy grid's obstacles as the walls that bound them, and which side
of each wall is solid.

An occupancy map's walls (``boundary_segments``) are the edges between a solid and a
free cell, merged along grid lines. Each such wall has a solid side, which a plain list
of segments forgets. ``SolidCells`` keeps the cells, so that the lidar knows it: a wall
seen from its solid side cannot be the first thing a beam from free space meets,
because the beam entered the solid before it reached that wall, through a wall that
faces it (``lidar_grid``, ``docs/lidar.md``).

Cell ``(i, j)`` = ``solid[j, i]`` (map order, row 0 at the bottom) covers ``[x0 + i r,
x0 + (i + 1) r] x [y0 + j r, y0 + (j + 1) r]`` with ``r`` the resolution and ``(x0,
y0)`` the origin; outside the grid counts as solid, so the walls close the map. The grid
is axis-aligned (a map rotated by a yaw has no ``SolidCells``: its walls are plain
segments).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ConfigError

__all__ = ["SolidCells", "boundary_segments"]


def _runs(edges: NDArray[np.bool_]) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """``(line, start, stop)`` of every run of True along axis 1 (``stop`` exclusive)."""
    padded = np.zeros((edges.shape[0], edges.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = edges
    step = np.diff(padded, axis=1)
    line, start = np.nonzero(step == 1)
    _, stop = np.nonzero(step == -1)
    return line, start, stop


def _edges(
    solid: NDArray[np.bool_],
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]]:
    """``(horiz, below, vert, left)``: the cell edges between a solid and a free cell,
    horizontal ones ``(h + 1, w)`` (line ``t`` lies between rows ``t - 1`` and ``t``) and
    vertical ones ``(w + 1, h)`` (line ``u`` between columns ``u - 1`` and ``u``), and
    whether the solid cell of each edge lies below it (left of it). Outside counts as
    solid."""
    h, w = solid.shape
    padded = np.ones((h + 2, w + 2), dtype=bool)
    padded[1:-1, 1:-1] = solid
    below = padded[:-1, 1:-1]
    horiz = below != padded[1:, 1:-1]
    left = padded[1:-1, :-1].T
    vert = left != padded[1:-1, 1:].T
    return horiz, below, vert, left


def boundary_segments(
    obstacles: NDArray[np.bool_], resolution_m: float, origin: Any = (0.0, 0.0, 0.0)
) -> NDArray[np.float64]:
    """Wall segments along every obstacle/free cell edge, merged along grid lines.

    Args:
        obstacles: ``(H, W)`` bool in map order (row 0 = bottom, as
            ``OccupancyGrid.data`` reshaped to ``(height, width)``); cell ``(i, j)`` =
            ``obstacles[j, i]`` covers ``[i, i+1] x [j, j+1]`` cells from the origin.
            Outside the grid counts as solid.
        resolution_m: cell size in metres.
        origin: ``(x_m, y_m, yaw_rad)`` pose of the grid's lower-left corner.

    Returns:
        ``(M, 4)`` float64 world-frame segments: horizontal runs first (by line from the
        bottom, then left to right), then vertical runs (by line from the left).
    """
    horiz, _, vert, _ = _edges(np.asarray(obstacles, dtype=bool))
    t, x0, x1 = _runs(horiz)
    u, y0, y1 = _runs(vert)
    local = np.vstack(
        (
            np.column_stack((x0, t, x1, t)),
            np.column_stack((u, y0, u, y1)),
        )
    ).astype(np.float64) * float(resolution_m)
    ox, oy, oyaw = (float(v) for v in origin)
    c, s = math.cos(oyaw), math.sin(oyaw)
    out = np.empty_like(local)
    out[:, 0] = ox + c * local[:, 0] - s * local[:, 1]
    out[:, 1] = oy + s * local[:, 0] + c * local[:, 1]
    out[:, 2] = ox + c * local[:, 2] - s * local[:, 3]
    out[:, 3] = oy + s * local[:, 2] + c * local[:, 3]
    return out


def _run_sides(edges: NDArray[np.bool_], solid_low: NDArray[np.bool_]) -> NDArray[np.int8]:
    """For every run of ``_runs(edges)``, in its order: +1 when the solid cell of each of
    its edges lies on the low side of the line (below, left), -1 when on the high side
    for each, 0 when it changes along the run."""
    line, start, stop = _runs(edges)
    low = np.zeros(edges.shape, dtype=np.int64)
    low[solid_low & edges] = 1
    counts = np.zeros((edges.shape[0], edges.shape[1] + 1), dtype=np.int64)
    counts[:, 1:] = np.cumsum(low, axis=1)
    lows = counts[line, stop] - counts[line, start]
    return np.where(lows == stop - start, 1, np.where(lows == 0, -1, 0)).astype(np.int8)


@dataclass(frozen=True, eq=False)
class SolidCells:
    """An axis-aligned grid of solid and free square cells (module docstring).

    Attributes:
        solid: ``(H, W)`` bool, map order (row 0 at the bottom), read-only.
        resolution_m: the cells' side, metres (> 0).
        origin_x_m, origin_y_m: the lower-left corner of cell ``(0, 0)``, metres.

    Raises:
        ConfigError: (field ``solid_cells...``) for an empty or non-2D grid, a
            resolution that is not a positive finite number, or an origin that is not
            finite.
    """

    solid: NDArray[np.bool_]
    resolution_m: float
    origin_x_m: float = 0.0
    origin_y_m: float = 0.0

    def __post_init__(self) -> None:
        cells = np.array(self.solid, dtype=bool)
        if cells.ndim != 2 or cells.size == 0:
            raise ConfigError(
                f"expected a non-empty 2-D grid of cells, got shape {cells.shape}",
                field="solid_cells.solid",
            )
        cells.flags.writeable = False
        object.__setattr__(self, "solid", cells)
        for name in ("resolution_m", "origin_x_m", "origin_y_m"):
            value = getattr(self, name)
            try:
                number = float(value)
            except (TypeError, ValueError):
                number = math.nan
            if not math.isfinite(number) or (name == "resolution_m" and number <= 0.0):
                what = "a number > 0" if name == "resolution_m" else "a finite number"
                raise ConfigError(f"expected {what}, got {value!r}", field=f"solid_cells.{name}")
            object.__setattr__(self, name, number)

    def boundary_segments(self) -> NDArray[np.float64]:
        """The walls of the cells (``boundary_segments``), in its order (read-only, built
        once)."""
        return self._walls

    @cached_property
    def _walls(self) -> NDArray[np.float64]:
        walls = boundary_segments(
            self.solid, self.resolution_m, (self.origin_x_m, self.origin_y_m, 0.0)
        )
        walls.flags.writeable = False
        return walls

    @cached_property
    def boundary_sides(self) -> NDArray[np.int8]:
        """For each of ``boundary_segments()``, in its order, the side its free cells lie
        on, along the axis across it: ``+1`` for free cells above a horizontal wall (to
        the right of a vertical one), ``-1`` below (to the left), and ``0`` for a wall
        whose solid side changes along it (two cells that touch at a corner)."""
        horiz, below, vert, left = _edges(self.solid)
        return np.concatenate((_run_sides(horiz, below), _run_sides(vert, left)))

    def solid_array(self) -> NDArray[np.uint8]:
        """``solid`` as a C-contiguous uint8 array, the form a compiled kernel reads."""
        return np.ascontiguousarray(self.solid, dtype=np.uint8)
