"""The YAML world loader: built-in names, YAML world files and map_server maps -> ``World``.

It sits above the model (``wallfollow.sim.world``) and the map reader
(``wallfollow.sim.maps``): ``load_world`` turns a built-in name, a YAML world file or a
ROS map_server YAML into a ``World``; every problem with the input is a
``wallfollow.errors.ConfigError`` naming the file and the field. The format is
documented in ``docs/worlds.md``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import short_repr
from ..errors import ConfigError
from ..side import check_side
from .geometry import polyline_to_segments
from .maps import load_map_yaml
from .pose import Pose, as_pose
from .world import World
from .yaml_fields import check_keys, parse_coordinate, parse_text, read_yaml, start_from_mapping

__all__ = [
    "MAX_WORLD_CIRCLES",
    "MAX_WORLD_POINTS",
    "builtin_world_path",
    "list_worlds",
    "load_world",
    "split_world_start",
    "world_from_dict",
]

#: The most wall points (over all polylines) a world file may hold: every segment is
#: cast against by every lidar beam, so a world far above this would crawl.
MAX_WORLD_POINTS = 10_000
#: The most circles a world file may hold.
MAX_WORLD_CIRCLES = 1_000

_WORLD_KEYS = ("name", "description", "walls", "circles", "start", "side")
#: map_server keys: a file with one of these and no ``image`` is a map missing its image.
_MAP_ONLY_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
_CIRCLE_KEYS = ("center", "radius")


# ---------------------------------------------------------------------- fields
def _point(value: Any, source: str | None, field_: str) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ConfigError(
            f"expected a point [x_m, y_m], got {short_repr(value)}", source=source, field=field_
        )
    x = parse_coordinate(value[0], source, field_, "a number for x_m")
    y = parse_coordinate(value[1], source, field_, "a number for y_m")
    return (x, y)


def _polyline(value: Any, source: str | None, field_: str) -> NDArray[np.float64]:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(
            f"expected a polyline [[x_m, y_m], [x_m, y_m], ...], got {short_repr(value)}",
            source=source,
            field=field_,
        )
    if len(value) < 2:
        raise ConfigError(
            f"a polyline needs at least 2 points, got {len(value)}", source=source, field=field_
        )
    pts = np.array([_point(p, source, f"{field_}[{j}]") for j, p in enumerate(value)])
    for j in range(1, pts.shape[0]):
        if pts[j, 0] == pts[j - 1, 0] and pts[j, 1] == pts[j - 1, 1]:
            raise ConfigError(
                f"repeats the previous point {tuple(pts[j])}: a wall segment needs two "
                "different end points",
                source=source,
                field=f"{field_}[{j}]",
            )
    return pts


def _circle(value: Any, source: str | None, field_: str) -> tuple[float, float, float]:
    if not isinstance(value, Mapping):
        raise ConfigError(
            f"expected {{center: [x_m, y_m], radius: r_m}}, got {short_repr(value)}",
            source=source,
            field=field_,
        )
    check_keys(value, _CIRCLE_KEYS, source, field_)
    for key in _CIRCLE_KEYS:
        if key not in value:
            raise ConfigError(f"missing key {short_repr(key)}", source=source, field=f"{field_}.{key}")
    cx, cy = _point(value["center"], source, f"{field_}.center")
    r = parse_coordinate(value["radius"], source, f"{field_}.radius", "a radius in metres")
    if r <= 0.0:
        raise ConfigError(f"must be > 0 m, got {r}", source=source, field=f"{field_}.radius")
    return (cx, cy, r)


def world_from_dict(data: Any, source: str | None = None, *, default_name: str = "world") -> World:
    """Build a ``World`` from the mapping of a YAML world file (see docs/worlds.md).

    Args:
        data: the parsed YAML: ``walls`` (list of polylines, required unless
            ``circles`` is given), optional ``circles``, ``start``, ``side``, ``name``,
            ``description``.
        source: the file name for error messages and ``World.source``.
        default_name: the name when ``data`` has none (the file's stem).

    Raises:
        ConfigError: naming ``source`` and the dotted field.
    """
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"expected a mapping with the keys {', '.join(_WORLD_KEYS)}, got {type(data).__name__}",
            source=source,
        )
    check_keys(data, _WORLD_KEYS, source, "")
    if "walls" not in data and "circles" not in data:
        raise ConfigError("missing key 'walls' (a list of polylines)", source=source, field="walls")
    walls = data.get("walls", [])
    if walls is None:
        walls = []
    if not isinstance(walls, list):
        raise ConfigError(
            f"expected a list of polylines, got {type(walls).__name__}",
            source=source,
            field="walls",
        )
    points = sum(len(w) for w in walls if isinstance(w, (list, tuple)))
    if points > MAX_WORLD_POINTS:
        raise ConfigError(
            f"{points} wall points; a world may have at most {MAX_WORLD_POINTS}",
            source=source,
            field="walls",
        )
    polylines = [_polyline(w, source, f"walls[{i}]") for i, w in enumerate(walls)]
    circles_in = data.get("circles", [])
    if circles_in is None:
        circles_in = []
    if not isinstance(circles_in, list):
        raise ConfigError(
            f"expected a list of {{center, radius}} mappings, got {type(circles_in).__name__}",
            source=source,
            field="circles",
        )
    if len(circles_in) > MAX_WORLD_CIRCLES:
        raise ConfigError(
            f"{len(circles_in)} circles; a world may have at most {MAX_WORLD_CIRCLES}",
            source=source,
            field="circles",
        )
    circles = np.array([_circle(c, source, f"circles[{k}]") for k, c in enumerate(circles_in)])
    segments = (
        np.vstack([polyline_to_segments(p) for p in polylines]) if polylines else np.zeros((0, 4))
    )
    name = (
        parse_text(data["name"], source, "name", empty_ok=False) if "name" in data else default_name
    )
    description = (
        parse_text(data["description"], source, "description", empty_ok=True)
        if data.get("description") is not None
        else ""
    )
    start = start_from_mapping(data["start"], source) if data.get("start") is not None else None
    side = check_side(data["side"], source=source) if data.get("side") is not None else None
    return World(
        segments=segments,
        circles=circles.reshape(-1, 3),
        name=name,
        start=start,
        side=side,
        description=description,
        source=source,
        polylines=tuple(polylines),
    )


# ---------------------------------------------------------------------- files
def _worlds_dir() -> Any:
    return resources.files("wallfollow.sim").joinpath("worlds")


def builtin_world_path(name: str) -> Path | None:
    """The YAML file of the built-in world ``name``, or None when there is none."""
    if not name or "/" in name or "\\" in name or name.startswith("."):
        return None
    candidate = _worlds_dir().joinpath(f"{name}.yaml")
    if candidate.is_file():
        return Path(str(candidate))
    return None


def _builtin_names() -> list[str]:
    return sorted(
        entry.name[: -len(".yaml")]
        for entry in _worlds_dir().iterdir()
        if entry.name.endswith(".yaml") and entry.is_file()
    )


def list_worlds() -> list[tuple[str, str]]:
    """``(name, one-line description)`` of every built-in world, sorted by name."""
    out = []
    for name in _builtin_names():
        path = builtin_world_path(name)
        assert path is not None
        data = read_yaml(path)
        desc = data.get("description", "") if isinstance(data, Mapping) else ""
        out.append((name, str(desc).strip().splitlines()[0] if desc else ""))
    return out


def load_world(
    name_or_path: str | os.PathLike[str],
    *,
    unknown_is_free: bool = False,
    start: Any = None,
    side: str | None = None,
) -> World:
    """Load a world by built-in name or from a file.

    Args:
        name_or_path: a built-in world name (see ``list_worlds``), a YAML world file, or
            a ROS map_server YAML (recognised by its ``image`` key). An existing file
            wins over a built-in name.
        unknown_is_free: map_server maps only: treat unknown cells as free (by default
            unknown space is solid).
        start: override the start pose (``(x_m, y_m, yaw_rad)`` or anything
            ``as_pose`` accepts); required in practice for maps without one.
        side: override the default side, ``"right"`` or ``"left"``.

    Returns:
        The ``World``; ``source`` is the file path or ``"builtin:NAME"``.

    Raises:
        ConfigError: an unknown name or missing file (naming it), or any problem in
            the file (naming file and field).
    """
    raw = os.fspath(name_or_path)
    path = Path(raw)
    builtin: str | None = None
    if not path.is_file():
        found = builtin_world_path(raw)
        if found is None:
            looks_like_path = "/" in raw or os.sep in raw or path.suffix in (".yaml", ".yml")
            if looks_like_path or path.exists():
                read_yaml(path)  # raises the precise file error (missing, directory, ...)
            raise ConfigError(
                f"unknown world {raw!r}: not a file and not a built-in world "
                f"(built-in: {', '.join(_builtin_names())})",
                field="world",
            )
        builtin, path = raw, found
    source = f"builtin:{builtin}" if builtin else str(path)
    data = read_yaml(path)
    start_pose: Pose | None = None
    if start is not None:
        try:
            start_pose = as_pose(start)
        except ValueError as exc:
            raise ConfigError(f"the given start: {exc}", source=source, field="start") from None
    if side is not None:
        check_side(side, source=source)
    if isinstance(data, Mapping) and any(key in data for key in _MAP_ONLY_KEYS):
        return load_map_yaml(
            data,
            path,
            source=source,
            unknown_is_free=unknown_is_free,
            start=start_pose,
            side=side,
            default_name=builtin or path.stem,
        )
    world = world_from_dict(data, source, default_name=builtin or path.stem)
    if start_pose is None and side is None:
        return world
    return _with_overrides(world, start_pose, side)


def split_world_start(text: str) -> tuple[str, str | None]:
    """``"WORLD@X,Y,YAW"`` -> ``("WORLD", "X,Y,YAW")``; ``"WORLD"`` -> ``("WORLD", None)``.

    This is how a command line gives a world, e.g. a map without a start pose, the start
    to use (``wallfollow.sim.pose.start_from_text`` reads it). The start is the text after
    the last ``@`` when that text holds a comma and no path separator, so a folder whose
    name has an ``@`` stays part of the path.
    """
    world, at, tail = text.rpartition("@")
    if not at or "," not in tail or "/" in tail or os.sep in tail:
        return text, None
    return world, tail


def _with_overrides(world: World, start: Pose | None, side: str | None) -> World:
    """``world`` with the start and/or side replaced; the new start is checked."""
    if start is not None:
        problem = world.pose_problem(start)
        if problem is not None:
            raise ConfigError(f"the given {problem}", source=world.source, field="start")
    return World(
        segments=world.segments,
        circles=world.circles,
        name=world.name,
        start=start if start is not None else world.start,
        side=side if side is not None else world.side,
        description=world.description,
        source=world.source,
        polylines=world.polylines,
        solid_cells=world.solid_cells,
    )
