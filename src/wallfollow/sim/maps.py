"""ROS map_server occupancy maps (YAML + PGM/PNG image) -> ``World``.

The image is read the way ``nav2_map_server`` (ROS 2) reads it, which for the default
``trinary`` mode is also what ROS 1 ``map_server`` does:

* ``shade`` = mean of the colour channels, in ``[0, 1]`` (a grey image counts as three
  equal channels). In ``trinary`` mode an alpha channel is averaged in with the colours
  (``alpha`` = 1 opaque); in ``scale`` and ``raw`` it is not.
* ``occ = 1 - shade`` (``p = (255 - value) / 255``), or ``occ = shade`` when ``negate``.
* ``trinary``: ``occ > occupied_thresh`` -> 100 (occupied), ``occ < free_thresh`` -> 0
  (free), else -1 (unknown).
* ``scale``: like trinary, except that a pixel that is not fully opaque is unknown and
  the band between the thresholds maps linearly onto 1..99.
* ``raw``: the cell value is ``round(255 * shade)`` when that is in ``0..100``, else
  unknown (-1); ``negate`` does not apply.

Cells are then classified as ROS consumers (AMCL) do: value 0 is free, 100 is occupied,
anything else (-1, 1..99) is unknown. Unknown cells are obstacles unless
``unknown_is_free``. Outside the image counts as solid, so the robot cannot leave the map.

Row 0 of the image is the *top* of the map; ``origin = [x, y, yaw]`` is the pose of the
lower-left corner of the lower-left pixel, and ``yaw`` rotates the whole grid about it.

Walls: every edge between an obstacle cell and a free cell becomes a wall segment, and
runs of such edges along one grid line are merged into one long segment. Ranges cast
against these segments are exact to the cell geometry (each cell is a solid square),
and the number of segments grows with the length of the boundaries, not the map area.
The runs are the fewest segments that cover exactly those edges: a segment inside the
edges lies on one grid line and cannot bridge a gap, so each run takes one. A staircase
(a diagonal wall drawn in cells) therefore keeps a segment per step; any fewer segments
would be a different wall.
"""

from __future__ import annotations

import io
import math
import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import short_repr, unknown_key
from ..errors import ConfigError
from ..side import check_side
from ..yaml_safe import read_regular_file
from .geometry import point_segment_distance
from .pose import Pose, as_pose
from .solid_cells import SolidCells, boundary_segments
from .world import START_CLEARANCE_M, World
from .yaml_fields import MAX_COORD_M, parse_number, parse_text, read_yaml, start_from_mapping

__all__ = [
    "MAP_MODES",
    "MAX_MAP_EDGES",
    "MAX_MAP_FILE_BYTES",
    "MAX_MAP_PIXELS",
    "MAX_RESOLUTION_M",
    "OCC_FREE",
    "OCC_OCCUPIED",
    "OCC_UNKNOWN",
    "MapParams",
    "OccupancyMap",
    "boundary_edge_count",
    "boundary_segments",
    "load_map",
    "load_map_yaml",
    "obstacle_mask",
    "occupancy_map",
    "occupancy_values",
    "parse_map_params",
    "read_map_image",
]

MAP_MODES = ("trinary", "scale", "raw")
#: Images with more pixels than this (a 4096 x 4096 map: 205 m square at 5 cm) are
#: refused from their header, before they are decoded.
MAX_MAP_PIXELS = 4096 * 4096
#: Maps with more cell edges between a solid and a free cell than this are refused
#: before the walls are built: a noisy image would give millions of wall segments.
MAX_MAP_EDGES = 500_000
#: The largest image file read, bytes (a 16-bit RGBA image at ``MAX_MAP_PIXELS``).
MAX_MAP_FILE_BYTES = 8 * MAX_MAP_PIXELS + 4096
#: The largest ``resolution``, metres per cell.
MAX_RESOLUTION_M = 100.0
OCC_FREE = 0
OCC_OCCUPIED = 100
OCC_UNKNOWN = -1

_MAP_SERVER_KEYS = (
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
)
_EXTRA_KEYS = ("name", "description", "start", "side")
_REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
_IMAGE_FORMATS = ["PPM", "PNG", "BMP"]  # PPM covers PGM (P2/P5), PPM and PBM


@dataclass(frozen=True)
class MapParams:
    """The map_server YAML keys.

    Attributes:
        image: path of the image file (resolved against the YAML's directory).
        resolution_m: cell size, metres per pixel (> 0).
        origin: pose of the lower-left corner of the lower-left pixel (metres, radians).
        negate: swap the meaning of black and white (thresholds unchanged).
        occupied_thresh: ``occ`` above this is occupied, in ``[0, 1]``.
        free_thresh: ``occ`` below this is free, in ``[0, 1]``, < ``occupied_thresh``.
        mode: ``"trinary"`` (default), ``"scale"`` or ``"raw"``.
    """

    image: Path
    resolution_m: float
    origin: Pose
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"


def parse_map_params(
    data: Mapping[str, Any], yaml_path: Path, source: str | None = None
) -> MapParams:
    """Validate the map_server keys of ``data`` (extra keys ``name``, ``description``,
    ``start`` and ``side`` are allowed and ignored here).

    Raises:
        ConfigError: unknown or missing keys, wrong types, a resolution <= 0, an origin
            that is not 3 numbers, thresholds outside ``[0, 1]`` or not
            ``free_thresh < occupied_thresh``, an unknown mode.
    """
    source = source if source is not None else str(yaml_path)
    valid = _MAP_SERVER_KEYS + _EXTRA_KEYS
    for key in data:
        if key not in valid:
            raise ConfigError(
                unknown_key(key, valid),
                source=source,
                field=str(key),
            )
    for key in _REQUIRED_KEYS:
        if key not in data:
            raise ConfigError(
                f"missing key {short_repr(key)} (map_server requires {', '.join(_REQUIRED_KEYS)})",
                source=source,
                field=key,
            )
    image = data["image"]
    if not isinstance(image, str) or not image.strip():
        raise ConfigError(
            f"expected an image file name, got {short_repr(image)}", source=source, field="image"
        )
    image_path = Path(image)
    if not image_path.is_absolute():
        image_path = yaml_path.parent / image_path  # map_server: relative to the YAML file
    resolution = parse_number(data["resolution"], source, "resolution")
    if not 0.0 < resolution <= MAX_RESOLUTION_M:
        raise ConfigError(
            f"must be > 0 and <= {MAX_RESOLUTION_M:g} m per pixel, got {resolution}",
            source=source,
            field="resolution",
        )
    origin = data["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise ConfigError(
            f"expected [x_m, y_m, yaw_rad] (3 numbers), got {short_repr(origin)}",
            source=source,
            field="origin",
        )
    ox, oy, oyaw = (parse_number(v, source, f"origin[{i}]") for i, v in enumerate(origin))
    for i, v in enumerate((ox, oy)):
        if abs(v) > MAX_COORD_M:
            raise ConfigError(f"|{v}| is over {MAX_COORD_M:g} m", source=source, field=f"origin[{i}]")
    negate = data["negate"]
    if isinstance(negate, bool):
        negate_b = negate
    elif isinstance(negate, int) and negate in (0, 1):
        negate_b = bool(negate)
    else:
        raise ConfigError(f"expected 0 or 1, got {short_repr(negate)}", source=source, field="negate")
    occ = parse_number(data["occupied_thresh"], source, "occupied_thresh")
    free = parse_number(data["free_thresh"], source, "free_thresh")
    for key, v in (("occupied_thresh", occ), ("free_thresh", free)):
        if not 0.0 <= v <= 1.0:
            raise ConfigError(f"must be in [0, 1], got {v}", source=source, field=key)
    if not free < occ:
        raise ConfigError(
            f"must be smaller than occupied_thresh ({occ}), got {free}",
            source=source,
            field="free_thresh",
        )
    mode = data.get("mode", "trinary")
    if mode not in MAP_MODES:
        raise ConfigError(
            f"expected one of {', '.join(MAP_MODES)}, got {short_repr(mode)}", source=source, field="mode"
        )
    return MapParams(image_path, resolution, Pose(ox, oy, oyaw), negate_b, occ, free, str(mode))


# ---------------------------------------------------------------------- pure functions
def occupancy_values(
    pixels: NDArray[Any],
    *,
    max_value: int,
    has_alpha: bool,
    mode: str = "trinary",
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.196,
) -> NDArray[np.int8]:
    """OccupancyGrid values of an image, in image order (row 0 = top).

    Args:
        pixels: ``(H, W)`` grey, or ``(H, W, C)`` with ``C`` = 1 (grey), 2 (grey +
            alpha), 3 (RGB) or 4 (RGBA); integers in ``0..max_value``.
        max_value: the value of full white / full opacity (255 for 8-bit images).
        has_alpha: whether the last channel is alpha (``max_value`` = opaque).
        mode, negate, occupied_thresh, free_thresh: the map_server settings.

    Returns:
        ``(H, W)`` int8: 100 occupied, 0 free, -1 unknown, 1..99 in ``scale`` mode.
    """
    px = np.asarray(pixels)
    if px.ndim == 2:
        px = px[:, :, None]
    if px.ndim != 3 or not 1 <= px.shape[2] <= 4:
        raise ValueError(f"expected (H, W) or (H, W, 1..4) pixels, got shape {np.shape(pixels)}")
    if mode not in MAP_MODES:
        raise ValueError(f"unknown map mode {short_repr(mode)}; expected one of {', '.join(MAP_MODES)}")
    out = np.empty(px.shape[:2], dtype=np.int8)
    # Blocks of rows keep the float64 temporaries small on a large map.
    rows = max(1, _OCCUPANCY_BLOCK // max(1, px.shape[1]))
    for r0 in range(0, px.shape[0], rows):
        out[r0 : r0 + rows] = _occupancy_block(
            px[r0 : r0 + rows], max_value, has_alpha, mode, negate, occupied_thresh, free_thresh
        )
    return out


#: Pixels per block of ``occupancy_values``.
_OCCUPANCY_BLOCK = 1 << 18


def _occupancy_block(
    block: NDArray[Any],
    max_value: int,
    has_alpha: bool,
    mode: str,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
) -> NDArray[np.int8]:
    px = block.astype(np.float64)
    n_colour = px.shape[2] - (1 if has_alpha else 0)
    colour = px[:, :, :n_colour]
    # A grey image stands for three equal colour channels (that is what the image
    # libraries behind map_server hand it), which matters when alpha is averaged in.
    colour_sum = colour.sum(axis=2) * (3.0 if n_colour == 1 else 1.0)
    n = 3 if n_colour == 1 else n_colour
    alpha = px[:, :, -1] if has_alpha else None
    if mode == "trinary" and alpha is not None:
        shade = (colour_sum + alpha) / (n + 1) / max_value
    else:
        shade = colour_sum / n / max_value
    out = np.full(shade.shape, OCC_UNKNOWN, dtype=np.int8)
    if mode == "raw":
        value = np.round(shade * 255.0)
        ok = (value >= 0) & (value <= 100)
        out[ok] = value[ok].astype(np.int8)
        return out
    occ = shade if negate else 1.0 - shade
    occupied = occupied_thresh < occ
    free = ~occupied & (occ < free_thresh)
    out[occupied] = OCC_OCCUPIED
    out[free] = OCC_FREE
    if mode == "scale":
        between = ~occupied & ~free
        ratio = (occ - free_thresh) / (occupied_thresh - free_thresh)
        out[between] = np.rint(ratio[between] * 100.0).astype(np.int8)
        if alpha is not None:
            out[alpha != max_value] = OCC_UNKNOWN
    return out


def boundary_edge_count(solid: NDArray[np.bool_]) -> int:
    """Cell edges between a solid and a free cell of ``solid`` (outside counts as
    solid): what ``boundary_segments`` merges into walls, counted without building them."""
    padded = np.pad(np.asarray(solid, dtype=bool), 1, constant_values=True)
    return int(
        np.count_nonzero(padded[1:] != padded[:-1]) + np.count_nonzero(padded[:, 1:] != padded[:, :-1])
    )


def obstacle_mask(values: NDArray[np.int8], *, unknown_is_free: bool = False) -> NDArray[np.bool_]:
    """Which cells are solid: 100 always, anything but 0 and 100 unless
    ``unknown_is_free``. Same shape and order as ``values``."""
    v = np.asarray(values)
    if unknown_is_free:
        return v == OCC_OCCUPIED
    return v != OCC_FREE


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """A loaded map: OccupancyGrid values and their placement.

    Attributes:
        values: ``(height, width)`` int8 in map order (row 0 = bottom, like
            ``OccupancyGrid.data``): 100 occupied, 0 free, -1 unknown, 1..99 (scale).
        resolution_m: cell size, metres.
        origin: pose of the lower-left corner of cell (0, 0).
    """

    values: NDArray[np.int8]
    resolution_m: float
    origin: Pose

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int] | None:
        """``(i, j)`` (column, row from the bottom) of the cell holding the world point,
        or None outside the map."""
        ox, oy, oyaw = self.origin
        c, s = math.cos(oyaw), math.sin(oyaw)
        dx, dy = x_m - ox, y_m - oy
        i = math.floor((c * dx + s * dy) / self.resolution_m)
        j = math.floor((-s * dx + c * dy) / self.resolution_m)
        h, w = self.values.shape
        if 0 <= i < w and 0 <= j < h:
            return (i, j)
        return None

    def segments(self, *, unknown_is_free: bool = False) -> NDArray[np.float64]:
        """``(M, 4)`` merged boundary segments (see ``boundary_segments``)."""
        return boundary_segments(
            obstacle_mask(self.values, unknown_is_free=unknown_is_free),
            self.resolution_m,
            self.origin,
        )


# ---------------------------------------------------------------------- files
def read_map_image(
    path: str | os.PathLike[str], *, source: str | None = None, max_pixels: int | None = None
) -> tuple[NDArray[Any], int, bool]:
    """Decode a PGM (P2/P5), PNG or BMP map image with PIL.

    Returns:
        ``(pixels, max_value, has_alpha)``: ``pixels`` is ``(H, W)`` or ``(H, W, C)``
        integers in image order (row 0 = top), ``max_value`` 255 (or 65535 for 16-bit
        grey), ``has_alpha`` whether the last channel is alpha.

    Raises:
        ConfigError: a missing or unreadable file, a format other than PGM/PNG/BMP, more
            than ``max_pixels`` pixels (checked from the header before decoding), a
            truncated file or an unsupported pixel mode.
    """
    from PIL import Image, UnidentifiedImageError  # lazily: only map loading needs PIL

    where = source or str(path)
    max_pixels = MAX_MAP_PIXELS if max_pixels is None else max_pixels
    p = Path(path)
    try:
        data = read_regular_file(p, max_bytes=MAX_MAP_FILE_BYTES, what="map image")
    except ConfigError as err:
        message = f"image file not found: {p}" if err.message == "file not found" else f"image {p}: {err.message}"
        raise ConfigError(message, source=where, field="image") from None
    with warnings.catch_warnings():
        warnings.simplefilter("error", Image.DecompressionBombWarning)
        try:
            with Image.open(io.BytesIO(data), formats=_IMAGE_FORMATS) as im:
                width, height = im.size
                if width * height > max_pixels:
                    raise ConfigError(
                        f"image {p.name} is {width} x {height} = {width * height} pixels; "
                        f"at most {max_pixels} are accepted",
                        source=where,
                        field="image",
                    )
                if width == 0 or height == 0:
                    raise ConfigError(
                        f"image {p.name} is empty ({width} x {height})", source=where, field="image"
                    )
                im.load()
                return _pixels_of(im, p.name, where)
        except ConfigError:
            raise
        except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
            raise ConfigError(
                f"image {p.name} refused as too large: {exc}", source=where, field="image"
            ) from None
        except UnidentifiedImageError:
            raise ConfigError(
                f"{p.name} is not a PGM, PNG or BMP image", source=where, field="image"
            ) from None
        except (OSError, ValueError, EOFError, SyntaxError) as exc:
            # PIL's errors for a broken body: truncated data, a PGM with maxval 0, ...
            raise ConfigError(
                f"cannot decode image {p.name}: {' '.join(str(exc).split())[:120]}",
                source=where,
                field="image",
            ) from None


def _pixels_of(im: Any, name: str, where: str) -> tuple[NDArray[Any], int, bool]:
    mode = im.mode
    if mode == "1":
        im = im.convert("L")
    elif mode == "P":
        im = im.convert("RGBA" if "transparency" in im.info else "RGB")
    elif mode in ("PA", "RGBa", "RGBX"):
        im = im.convert("RGBA" if mode != "RGBX" else "RGB")
    elif mode == "La":
        im = im.convert("LA")
    mode = im.mode
    if mode in ("L", "RGB"):
        return np.asarray(im), 255, False
    if mode in ("LA", "RGBA"):
        return np.asarray(im), 255, True
    if mode.startswith("I"):  # 16-bit grey (PIL scales PGMs with maxval > 255 to 0..65535)
        arr = np.asarray(im).astype(np.int64)
        if arr.size and (arr.min() < 0 or arr.max() > 65535):
            raise ConfigError(f"image {name}: values outside 0..65535", source=where, field="image")
        return arr, 65535, False
    raise ConfigError(f"image {name}: unsupported pixel mode {short_repr(mode)}", source=where, field="image")


def occupancy_map(
    data: Mapping[str, Any], yaml_path: str | os.PathLike[str], *, source: str | None = None
) -> OccupancyMap:
    """The ``OccupancyMap`` of an already parsed map_server YAML mapping: its image read
    as ``nav2_map_server`` reads it (see the module docstring), row 0 at the bottom.

    Raises:
        ConfigError: naming the YAML file (``source``) and the field.
    """
    path = Path(yaml_path)
    src = source if source is not None else str(path)
    params = parse_map_params(data, path, src)
    pixels, max_value, has_alpha = read_map_image(params.image, source=src)
    values_img = occupancy_values(
        pixels,
        max_value=max_value,
        has_alpha=has_alpha,
        mode=params.mode,
        negate=params.negate,
        occupied_thresh=params.occupied_thresh,
        free_thresh=params.free_thresh,
    )
    return OccupancyMap(np.ascontiguousarray(values_img[::-1]), params.resolution_m, params.origin)


def load_map_yaml(
    data: Mapping[str, Any],
    yaml_path: str | os.PathLike[str],
    *,
    source: str | None = None,
    unknown_is_free: bool = False,
    start: Any = None,
    side: str | None = None,
    default_name: str | None = None,
) -> World:
    """Build a ``World`` from an already parsed map_server YAML mapping.

    ``start`` / ``side`` override the optional ``start`` / ``side`` keys of the YAML.
    The start must lie on a free cell (with ``unknown_is_free``, unknown cells are free)
    and at least ``START_CLEARANCE_M`` from every wall.
    """
    path = Path(yaml_path)
    src = source if source is not None else str(path)
    grid = occupancy_map(data, path, source=src)
    solid = obstacle_mask(grid.values, unknown_is_free=unknown_is_free)
    _check_map_size(grid, solid, Path(str(data["image"])).name, src)
    segments = boundary_segments(solid, grid.resolution_m, grid.origin)
    if segments.shape[0] == 0:
        raise ConfigError(
            "the map has no free cells, so there is nothing to drive in", source=src, field="image"
        )
    name = (
        parse_text(data["name"], src, "name", empty_ok=False)
        if "name" in data
        else (default_name or path.stem)
    )
    description = (
        parse_text(data["description"], src, "description", empty_ok=True)
        if data.get("description") is not None
        else ""
    )
    # The file's own start is checked even when the caller's replaces it.
    file_start = start_from_mapping(data["start"], src) if data.get("start") is not None else None
    if start is None:
        start = file_start
    if side is None and data.get("side") is not None:
        side = check_side(data["side"], source=src)
    if start is not None:
        try:
            start = as_pose(start)
        except ValueError as exc:
            raise ConfigError(f"the start: {exc}", source=src, field="start") from None
        problem = _map_start_problem(grid, solid, segments, start, unknown_is_free)
        if problem is not None:
            raise ConfigError(problem, source=src, field="start")
    # A map rotated by a yaw keeps plain walls: the lidar's cull by solid side files walls
    # by the world's axes (sim/solid_cells.py).
    cells = (
        SolidCells(solid, grid.resolution_m, grid.origin.x, grid.origin.y)
        if grid.origin.yaw == 0.0
        else None
    )
    return World(
        segments=segments,
        name=name,
        start=start,
        side=side,
        description=description,
        source=src,
        solid_cells=cells,
    )


def _check_map_size(grid: OccupancyMap, solid: NDArray[np.bool_], image: str, src: str) -> None:
    """Refuse a map past the edge budget or reaching beyond ``MAX_COORD_M``."""
    edges = boundary_edge_count(solid)
    if edges > MAX_MAP_EDGES:
        raise ConfigError(
            f"image {image} has {edges} cell edges between free and solid cells; at most "
            f"{MAX_MAP_EDGES} are accepted (is the image noise?)",
            source=src,
            field="image",
        )
    reach = math.hypot(grid.origin.x, grid.origin.y) + grid.resolution_m * math.hypot(*solid.shape)
    if reach > MAX_COORD_M:
        raise ConfigError(
            f"the map reaches {reach:.6g} m from (0, 0); coordinates are at most {MAX_COORD_M:g} m",
            source=src,
            field="resolution",
        )


def _map_start_problem(
    grid: OccupancyMap,
    solid: NDArray[np.bool_],
    segments: NDArray[np.float64],
    pose: Pose,
    unknown_is_free: bool,
) -> str | None:
    at = f"({pose.x:.3f}, {pose.y:.3f})"
    cell = grid.cell_of(pose.x, pose.y)
    if cell is None:
        xmin, ymin, xmax, ymax = _extent(segments)
        return f"start {at} is outside the map (x {xmin:.2f}..{xmax:.2f} m, y {ymin:.2f}..{ymax:.2f} m)"
    i, j = cell
    if solid[j, i]:
        if int(grid.values[j, i]) == OCC_OCCUPIED:
            kind, hint = "an occupied", ""
        else:
            kind = "an unknown"
            hint = " (unknown space is solid unless unknown_is_free is set)"
        return f"start {at} is in {kind} cell (column {i}, row {j} from the bottom){hint}"
    d = float(point_segment_distance(pose.x, pose.y, segments).min())
    if d < START_CLEARANCE_M:
        return (
            f"start {at} is {d:.3f} m from the edge of an obstacle cell; "
            f"a start must be at least {START_CLEARANCE_M} m from every wall"
        )
    return None


def _extent(segments: NDArray[np.float64]) -> tuple[float, float, float, float]:
    xs = segments[:, [0, 2]]
    ys = segments[:, [1, 3]]
    return float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max())


def load_map(
    yaml_path: str | os.PathLike[str],
    *,
    unknown_is_free: bool = False,
    start: Any = None,
    side: str | None = None,
) -> World:
    """Load a map_server YAML file (and its image) as a ``World``.

    Raises:
        ConfigError: naming the YAML file and the field for every problem.
    """
    data = read_yaml(yaml_path)
    if not isinstance(data, Mapping) or "image" not in data:
        raise ConfigError(
            "not a map_server YAML: expected a mapping with the key 'image'",
            source=str(yaml_path),
            field="image",
        )
    return load_map_yaml(data, yaml_path, unknown_is_free=unknown_is_free, start=start, side=side)
