"""``Pose``: a planar pose in the world frame (REP 103: x, y in metres, yaw CCW from x),
and ``start_from_text``, the command line's spelling of one."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from ..errors import ConfigError

__all__ = ["START_TEXT_FORM", "Pose", "as_pose", "start_from_text"]

#: How a start pose is written on the command line: the yaw carries its unit.
START_TEXT_FORM = "X,Y,YAWdeg or X,Y,YAWrad (x, y in metres)"


class Pose(NamedTuple):
    """A planar pose: ``x`` and ``y`` in metres, ``yaw`` in radians (CCW from +x).

    A ``NamedTuple``, so it is also the ``(x_m, y_m, yaw_rad)`` tuple the API accepts.
    """

    x: float
    y: float
    yaw: float


def as_pose(pose: Any) -> Pose:
    """Accept a ``Pose``, an ``(x_m, y_m, yaw_rad)`` sequence or any object with
    ``x``, ``y`` and ``yaw`` attributes; raise ``ValueError`` for anything else or for
    non-finite numbers."""
    if isinstance(pose, Pose):
        values: tuple[Any, ...] = tuple(pose)
    elif all(hasattr(pose, k) for k in ("x", "y", "yaw")):
        values = (pose.x, pose.y, pose.yaw)
    else:
        try:
            values = tuple(pose)
        except TypeError:
            raise ValueError(f"expected (x_m, y_m, yaw_rad) or an object with x, y, yaw; got {pose!r}") from None
        if len(values) != 3:
            raise ValueError(f"expected 3 values (x_m, y_m, yaw_rad), got {len(values)}")
    try:
        x, y, yaw = (float(v) for v in values)
    except (TypeError, ValueError):
        raise ValueError(f"pose values must be numbers, got {values!r}") from None
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise ValueError(f"pose values must be finite, got {(x, y, yaw)}")
    return Pose(x, y, yaw)


def start_from_text(text: str, field: str = "--start") -> Pose:
    """``"X,Y,YAWdeg"`` or ``"X,Y,YAWrad"`` (x and y in metres) -> ``Pose`` in radians.

    A yaw without its unit is refused, with both spellings of the user's numbers: a
    map's start pose is in radians, a heading typed by hand usually in degrees, and a
    guess would be silently wrong for one of them.

    Raises:
        ConfigError: naming ``field``, for anything but two finite numbers and a finite
            yaw ending in ``deg`` or ``rad``.
    """
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 3:
        raise ConfigError(f"expected {START_TEXT_FORM}, e.g. 2,0.8,90deg; got {text!r}", field=field)
    xs, ys, yaw_text = parts
    unit = yaw_text[-3:] if yaw_text.endswith(("deg", "rad")) else ""
    try:
        x, y, yaw = float(xs), float(ys), float(yaw_text[: len(yaw_text) - len(unit)])
    except ValueError:
        raise ConfigError(f"expected {START_TEXT_FORM}, e.g. 2,0.8,90deg; got {text!r}", field=field) from None
    if not unit:
        raise ConfigError(
            f"the yaw needs its unit: write {xs},{ys},{yaw_text}deg (degrees) "
            f"or {xs},{ys},{yaw_text}rad (radians)",
            field=field,
        )
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise ConfigError(f"expected finite numbers, got {text!r}", field=field)
    return Pose(x, y, math.radians(yaw) if unit == "deg" else yaw)
