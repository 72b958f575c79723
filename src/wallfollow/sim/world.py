"""``World``: walls as segments and round obstacles, the model every part of the simulator reads.

A world is plain data in the world frame (metres, radians): an ``(M, 4)`` array of wall
segments and a ``(K, 3)`` array of circles, plus an optional start pose and the default
side to follow. Building one checks it; every problem is a
``wallfollow.errors.ConfigError`` naming the source and the field. Files become worlds in
``wallfollow.sim.world_loader`` (YAML worlds, built-in names) and
``wallfollow.sim.maps`` (ROS map_server maps), which sit above this module.

Which points are inside an obstacle (the start-pose check): a point inside a circle, a
point closer than ``START_CLEARANCE_M`` to any wall or circle rim, and a point inside an
even number (>= 2) of closed polylines, i.e. inside a box that stands in a room. A
point outside every closed polyline is open space, so a free-standing box in an
unbounded world is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import ConfigError
from ..side import check_side
from .geometry import (
    min_distance_to_walls,
    point_circle_surface_distance,
    point_in_polygon,
    point_segment_distance,
    polyline_is_closed,
    segments_bounds,
)
from .lidar_grid import LidarGrid, build_lidar_grid
from .pose import Pose, as_pose
from .solid_cells import SolidCells
from .spatial_index import PAD_M, SegmentGrid, build_grid, min_distance

__all__ = ["START_CLEARANCE_M", "World", "grid_of"]

#: A start pose closer than this to a wall or a circle's rim is refused (metres).
START_CLEARANCE_M = 0.05
# ``pose_problem`` in a world of more segments than this asks the grid for the distance
# first, and passes over every segment only when the start is within reach of one.
_GRID_MIN_SEGMENTS = 1024


def _readonly(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.ascontiguousarray(a, dtype=np.float64).copy()
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class World:
    """A 2D world: wall segments and round obstacles, world frame, metres.

    Attributes:
        segments: ``(M, 4)`` float64 rows ``x0, y0, x1, y1`` (metres), read-only and
            C-contiguous (ready for a numba caster).
        circles: ``(K, 3)`` float64 rows ``cx, cy, radius`` (metres), read-only; ``K``
            may be 0.
        name: short name of the world.
        start: default start pose (``Pose``: x, y in metres, yaw in radians), or None.
        side: default side to follow, ``"right"`` or ``"left"``, or None.
        description: one line saying what the world is for.
        source: the file it came from, ``"builtin:NAME"``, or None.
        polylines: the ``(K_i, 2)`` wall polylines the segments were made from, for
            drawing and for the inside-a-box test; when not given, each segment is its
            own 2-point polyline.
        solid_cells: the occupancy grid whose walls the segments are
            (``solid_cells.SolidCells``; an occupancy map's), or None: it tells the lidar
            which side of each wall is solid.

    Raises:
        ConfigError: (``source`` = ``self.source``) for wrong shapes, non-finite
            numbers, a radius <= 0, an unknown side, a world with no walls and no
            circles, a start pose inside an obstacle (see the module docstring), or
            ``solid_cells`` whose walls (``SolidCells.boundary_segments``) are not the
            segments.
    """

    segments: NDArray[np.float64]
    circles: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    name: str = "world"
    start: Pose | None = None
    side: str | None = None
    description: str = ""
    source: str | None = None
    polylines: tuple[NDArray[np.float64], ...] = field(default=(), repr=False)
    solid_cells: SolidCells | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        src = self.source
        seg = _table(self.segments, 4, "segments", "x0, y0, x1, y1", src)
        circ = _table(self.circles, 3, "circles", "cx, cy, radius", src)
        if circ.shape[0] and (circ[:, 2] <= 0.0).any():
            k = int(np.argmax(circ[:, 2] <= 0.0))
            raise ConfigError(
                f"radius must be > 0 m, got {circ[k, 2]}", source=src, field=f"circles[{k}]"
            )
        if seg.shape[0] == 0 and circ.shape[0] == 0:
            raise ConfigError("the world has no walls and no circles", source=src, field="walls")
        set_(self, "segments", _readonly(seg))
        set_(self, "circles", _readonly(circ))
        if self.solid_cells is not None:
            if not isinstance(self.solid_cells, SolidCells):
                raise ConfigError(
                    f"expected a SolidCells or None, got {type(self.solid_cells).__name__}",
                    source=src,
                    field="solid_cells",
                )
            if not np.array_equal(self.solid_cells.boundary_segments(), self.segments):
                raise ConfigError(
                    "the walls of these cells (SolidCells.boundary_segments) must be the "
                    "world's segments, in their order",
                    source=src,
                    field="solid_cells",
                )
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(
                f"expected a non-empty string, got {self.name!r}", source=src, field="name"
            )
        if not isinstance(self.description, str):
            raise ConfigError(
                f"expected a string, got {self.description!r}", source=src, field="description"
            )
        if self.side is not None:
            check_side(self.side, source=src)
        given = bool(self.polylines)
        if given:
            polys = tuple(
                _readonly(np.asarray(p, dtype=np.float64).reshape(-1, 2)) for p in self.polylines
            )
        else:
            polys = _segment_polylines(self.segments)
        set_(self, "polylines", polys)
        set_(self, "_polylines_are_segments", not given)
        if self.start is not None:
            try:
                start = as_pose(self.start)
            except ValueError as exc:
                raise ConfigError(str(exc), source=src, field="start") from None
            set_(self, "start", start)
            problem = self.pose_problem(start)
            if problem is not None:
                raise ConfigError(problem, source=src, field="start")

    def __getstate__(self) -> dict[str, Any]:
        """What pickling keeps: a map's thousands of 2-point polylines are views of the
        segments, rebuilt from them on unpickling instead of pickled one by one."""
        state = dict(self.__dict__)
        if state["_polylines_are_segments"]:
            state["polylines"] = ()
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if state["_polylines_are_segments"]:
            object.__setattr__(self, "polylines", _segment_polylines(self.segments))

    def __repr__(self) -> str:
        return (
            f"World(name={self.name!r}, segments={self.segments.shape[0]}, "
            f"circles={self.circles.shape[0]}, start={self.start!r}, side={self.side!r}, "
            f"source={self.source!r})"
        )

    # ------------------------------------------------------------------ queries
    @cached_property
    def grid(self) -> SegmentGrid:
        """The spatial index of the segments and circles (``spatial_index.build_grid``),
        built on first use and kept: the distance queries of every step search it."""
        return build_grid(self.segments, self.circles)

    @cached_property
    def lidar_grid(self) -> LidarGrid:
        """The lidar's grid of the segments and circles (``lidar_grid.build_lidar_grid``),
        built on first use and kept: a scan casts what it files within range."""
        return build_lidar_grid(self.segments, self.circles, solid_cells=self.solid_cells)

    @property
    def num_segments(self) -> int:
        """``M``, the number of wall segments."""
        return int(self.segments.shape[0])

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` in metres of every wall and circle."""
        return segments_bounds(self.segments, self.circles)

    def distance_to_obstacles_m(self, x_m: float, y_m: float) -> float:
        """Distance in metres from ``(x_m, y_m)`` to the nearest wall or circle rim."""
        return min_distance_to_walls(x_m, y_m, self.segments, self.circles)

    def pose_problem(self, pose: Any, clearance_m: float = START_CLEARANCE_M) -> str | None:
        """Why ``pose`` cannot be a start pose, or None when it can.

        A pose is refused inside a circle, closer than ``clearance_m`` metres to a wall
        or circle rim, or inside an even number (>= 2) of closed polylines (inside a
        box that stands in a room). ``pose`` is anything ``as_pose`` accepts.
        """
        p = as_pose(pose)
        at = f"({p.x:.3f}, {p.y:.3f})"
        if self.circles.shape[0]:
            centre_d = np.hypot(self.circles[:, 0] - p.x, self.circles[:, 1] - p.y)
            inside = np.nonzero(centre_d < self.circles[:, 2])[0]
            if inside.size:
                return f"start {at} is inside circles[{int(inside[0])}]"
        if self.segments.shape[0] and not self._clear_by_grid(p.x, p.y, clearance_m):
            d = point_segment_distance(p.x, p.y, self.segments)
            i = int(np.argmin(d))
            if d[i] < clearance_m:
                return (
                    f"start {at} is {d[i]:.3f} m from a wall ({self._wall_name(i)}); "
                    f"a start must be at least {clearance_m} m from every wall"
                )
        if self.circles.shape[0]:
            d = point_circle_surface_distance(p.x, p.y, self.circles)
            k = int(np.argmin(d))
            if d[k] < clearance_m:
                return (
                    f"start {at} is {d[k]:.3f} m from circles[{k}]; "
                    f"a start must be at least {clearance_m} m from every obstacle"
                )
        containing = [
            i for i in self._closed_polylines if point_in_polygon(p.x, p.y, self.polylines[i])
        ]
        if len(containing) >= 2 and len(containing) % 2 == 0:
            by_area = sorted(containing, key=lambda i: _polygon_area(self.polylines[i]))
            box, room = by_area[0], by_area[1]
            return (
                f"start {at} is inside the box walls[{box}] "
                f"(a closed wall that stands inside walls[{room}])"
            )
        return None

    @cached_property
    def _closed_polylines(self) -> tuple[int, ...]:
        """Indices of the closed polylines, the only ones a point can be inside (a map's
        walls are thousands of open 2-point polylines)."""
        return tuple(
            i
            for i, poly in enumerate(self.polylines)
            if poly.shape[0] >= 4 and polyline_is_closed(poly)
        )

    def _clear_by_grid(self, x_m: float, y_m: float, clearance_m: float) -> bool:
        """True when the grid shows every segment at least ``clearance_m`` from the
        point, so the pass over all of them finds nothing: the grid's distance is the
        pass's to rounding, far below ``PAD_M``. False for a small world, which the pass
        answers as fast."""
        if self.segments.shape[0] <= _GRID_MIN_SEGMENTS:
            return False
        d = min_distance(x_m, y_m, self.segments, self.circles, self.grid)
        return bool(d >= clearance_m + PAD_M)

    def _wall_name(self, segment_index: int) -> str:
        """``walls[i]`` (the polyline holding segment ``segment_index``)."""
        count = 0
        for i, poly in enumerate(self.polylines):
            count += max(poly.shape[0] - 1, 0)
            if segment_index < count:
                return f"walls[{i}]"
        return f"segments[{segment_index}]"


# ---------------------------------------------------------------------- validation helpers
def _polygon_area(points: NDArray[np.float64]) -> float:
    """Unsigned shoelace area of a closed ``(K, 2)`` polyline, square metres."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _segment_polylines(segments: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Each ``(M, 4)`` segment row as its own ``(2, 2)`` polyline: views of ``segments``,
    no copies (read-only when it is)."""
    return tuple(segments.reshape(-1, 2, 2))


def _table(
    value: Any, columns: int, name: str, what: str, source: str | None
) -> NDArray[np.float64]:
    """``value`` as a finite float64 ``(N, columns)`` array (an empty input is ``(0, columns)``)."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError("expected an array of numbers", source=source, field=name) from None
    if arr.size == 0:
        arr = arr.reshape(0, columns)
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise ConfigError(
            f"expected an (N, {columns}) array of {what}, got shape {arr.shape}",
            source=source,
            field=name,
        )
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        i, j = bad[0]
        raise ConfigError(
            f"must be finite, got {arr[i, j]}", source=source, field=f"{name}[{i}][{j}]"
        )
    return arr


def grid_of(world: Any, segments: NDArray[np.float64], circles: NDArray[np.float64]) -> SegmentGrid:
    """The spatial index of ``segments`` and ``circles``: the ``World``'s own (built once
    per world) when they are its arrays, else one built for them."""
    if isinstance(world, World) and world.segments is segments and world.circles is circles:
        return world.grid
    return build_grid(segments, circles)
