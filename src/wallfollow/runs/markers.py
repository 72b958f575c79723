"""The virtual wall as ``visualization_msgs/Marker`` content, free of ROS.

``wall_markers`` turns a controller's ``Command`` into three ``MarkerSpec``s (the fitted
wall, its points and the distance ``d``) and ``fill_marker`` writes one, duck-typed, into
a ROS 1 or ROS 2 ``Marker`` (or a ``rosbags`` one). The ROS nodes publish them and
``wallfollow.runs.record`` writes them into a bag, so they live here, below both.

Frames: the controller sees only the scan, so the virtual wall, its points and the
markers are in the scan's frame (``header.frame_id`` of the ``LaserScan`` message); with a
lidar mounted at the axle centre that is the robot frame of REP 103 (x forward, y left).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..control.protocol import Command, VirtualWall

__all__ = ["MarkerSpec", "fill_marker", "wall_markers"]


@dataclass(frozen=True)
class MarkerSpec:
    """The content of one ``visualization_msgs/Marker``, in the scan's frame.

    Attributes:
        ns: marker namespace (``virtual_wall``, ``wall_points``, ``wall_distance``).
        marker_id: id within the namespace.
        kind: ``"line_strip"``, ``"line_list"``, ``"points"`` or ``"delete"``.
        points_xy: ``(x, y)`` metres (z = 0); empty for ``"delete"``.
        rgba: colour, each in [0, 1].
        scale_m: line width or point size, metres.
    """

    ns: str
    marker_id: int
    kind: str
    points_xy: tuple[tuple[float, float], ...] = ()
    rgba: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    scale_m: float = 0.05


_WALL_MARGIN_M = 0.5  # draw the fitted line a little past the outermost points


def wall_markers(command: Command | None) -> tuple[MarkerSpec, ...]:
    """The virtual wall (eq. 4), the points it was fitted to, and ``d`` as markers.

    With a wall: a ``line_strip`` along ``y = a x + b`` covering the points' projections
    onto the line plus 0.5 m each way, the points, and a ``line_list`` from the origin to
    the line's nearest point (its length is ``d``). Without one: ``"delete"`` for all
    three, so a stale wall does not linger in rviz.
    """
    wall: VirtualWall | None = command.wall if command is not None else None
    if wall is None or not (math.isfinite(wall.slope) and math.isfinite(wall.intercept_m)):
        return (
            MarkerSpec("virtual_wall", 0, "delete"),
            MarkerSpec("wall_points", 0, "delete"),
            MarkerSpec("wall_distance", 0, "delete"),
        )
    a, b = float(wall.slope), float(wall.intercept_m)
    norm = math.sqrt(1.0 + a * a)
    ux, uy = 1.0 / norm, a / norm
    # Foot of the perpendicular from the origin to y = a x + b.
    fx, fy = -a * b / (1.0 + a * a), b / (1.0 + a * a)
    pts = [(float(x), float(y)) for x, y in wall.points_xy]
    ts = [(x - fx) * ux + (y - fy) * uy for x, y in pts] or [0.0]
    t0, t1 = min(ts) - _WALL_MARGIN_M, max(ts) + _WALL_MARGIN_M
    line = ((fx + t0 * ux, fy + t0 * uy), (fx + t1 * ux, fy + t1 * uy))
    return (
        MarkerSpec("virtual_wall", 0, "line_strip", line, (0.1, 0.6, 1.0, 1.0), 0.04),
        MarkerSpec("wall_points", 0, "points", tuple(pts), (1.0, 0.5, 0.0, 1.0), 0.08),
        MarkerSpec(
            "wall_distance", 0, "line_list", ((0.0, 0.0), (fx, fy)), (0.2, 0.9, 0.2, 1.0), 0.02
        ),
    )


_MARKER_TYPES = {"line_strip": "LINE_STRIP", "line_list": "LINE_LIST", "points": "POINTS"}


def fill_marker(
    msg: Any, spec: MarkerSpec, *, header: Any, point_factory: Callable[[], Any]
) -> Any:
    """Write ``spec`` into a ``visualization_msgs/Marker`` (ROS 1 or 2); returns ``msg``.

    Args:
        msg: a fresh Marker; its class supplies the ``LINE_STRIP``, ``ADD``, ... constants.
        header: the ``std_msgs/Header`` to use (the scan's: same stamp, same frame).
        point_factory: makes a ``geometry_msgs/Point``.
    """
    cls = type(msg)
    msg.header = header
    msg.ns = spec.ns
    msg.id = int(spec.marker_id)
    if spec.kind == "delete":
        msg.action = cls.DELETE
        return msg
    msg.type = getattr(cls, _MARKER_TYPES[spec.kind])
    msg.action = cls.ADD
    msg.pose.orientation.w = 1.0  # rviz rejects the all-zero quaternion
    msg.scale.x = float(spec.scale_m)
    msg.scale.y = float(spec.scale_m)
    msg.scale.z = float(spec.scale_m)
    msg.color.r, msg.color.g, msg.color.b, msg.color.a = (float(c) for c in spec.rgba)
    points = []
    for x, y in spec.points_xy:
        p = point_factory()
        p.x, p.y, p.z = float(x), float(y), 0.0
        points.append(p)
    msg.points = points
    return msg
