"""A simulated 2D lidar: ``LidarParams``, ``Lidar`` and the ray casters behind them.

Frames and units: the world frame is x, y in metres and yaw in radians CCW from +x; the
sensor frame follows REP 103 (x forward, y left). The lidar sits at ``mount_x_m,
mount_y_m, mount_yaw_rad`` in the robot frame. Beam ``i`` points at ``angle_min_rad + i *
angle_increment_rad`` in the sensor frame, exactly as the ``LaserScan`` it produces says.

What a scan reports (REP 117, see ``wallfollow.scan``):

* a hit at true range ``r`` with ``range_min_m <= r <= range_max_m``: ``r`` (plus noise);
* nothing within ``range_max_m``: the *no-return* value, ``+inf`` (``no_return="inf"``,
  REP 117) or ``range_max_m`` (``no_return="range_max"``, what many drivers and IR-SIM
  publish);
* a hit closer than ``range_min_m``: ``-inf`` (``too_close="-inf"``, REP 117's "too close")
  or the no-return value (``too_close="no_return"``: real time-of-flight and triangulation
  lidars such as the RPLIDAR get no usable echo inside their blind zone and their drivers
  publish it like a missing return);
* a dropout (probability ``dropout_prob`` per beam and scan): the no-return value. A
  dropout on a real lidar is a missing echo (a dark, shiny or steeply inclined surface),
  so it looks exactly like "nothing there", never like a short or too-close reading.

Noise is Gaussian on the true range of a hit, ``r + noise_sigma_m * z``, and the result
is clipped to ``[range_min_m, range_max_m]``: a noisy hit stays a measurement (it never
turns into "no return" or "too close"). Noise comes only from the ``rng`` passed in; per
scan the generator advances by exactly ``num_beams`` standard normals (when
``noise_sigma_m > 0``) followed by ``num_beams`` uniforms (when ``dropout_prob > 0``),
whatever the scene, so a change in the world never shifts the noise of later scans.
Numba's ``Generator`` methods draw the same numbers as numpy's for the same bit-generator
state (the tests check PCG64, Philox and SFC64), so the compiled noise step and
``lidar_reference.finish_ranges_reference`` agree bit for bit.

The geometry is exact: ray-vs-segment and ray-vs-circle intersection in closed form,
walls of zero thickness, circles solid. Measure-zero cases are decided with tolerances
so that they come out the same however the scene is rotated or translated:

* a ray passing within 1e-9 m of a segment's end point hits it;
* a ray along a segment (both end points within 1e-9 m of its line) hits its nearer end
  point; a segment through the origin gives 0;
* a segment shorter than 1e-12 m is a point and is not seen;
* a ray tangent to a circle hits it at the tangent point;
* a sensor inside a circle (deeper than 1e-9 m) reads 0 on every beam: the obstacle is
  solid, so it blocks every beam at once (and 0 is below any ``range_min_m``, so the scan
  says "too close" everywhere). A sensor inside a closed polygon of segments sees its
  inner faces, because segments carry no notion of a solid side (a map's solid cells
  serve only to skip walls that cannot be hit, which changes no range);
* the robot's own body does not occlude the lidar.

Speed: ``cast_ranges_dirs`` is a numba kernel (``cache=True``) over plain arrays and
floats that other compiled code calls directly. It rotates the world into the sensor
frame (so the beam directions are a fixed table, computed once per lidar by
``beam_directions``), loops over segments outside and beams inside, skips every segment
or circle farther than ``range_max_m`` from the sensor, and for the rest tests only the
beams inside the angular interval the obstacle subtends (beams are uniformly spaced, so
that interval maps straight to a range of beam indices; it is padded by just what
covers the approximate angles and the hit tolerances, and wraps around the -pi/+pi seam
and the end of a full-circle scan). The inner loop is
branch-free, so LLVM vectorises it. ``cast_ranges_grid`` casts only the obstacles that
the world's lidar grid (``lidar_grid``) files within reach, in passes over all of them
at once that LLVM vectorises too (and, in an occupancy map, only the walls that can face
the sensor), which gives the same ranges bit for bit: the compiled
episode casts that way, and ``Lidar`` does for a ``World`` of more than
``lidar_grid.CULL_MIN_ITEMS`` obstacles. See ``docs/lidar.md`` for the measured rates.
``wallfollow.sim.lidar_reference`` holds the independent numpy caster (beams x segments,
world frame) that the tests check the kernel against.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numba
import numpy as np
import numpy.typing as npt
from numba import njit

from .._checks import float_of, unknown_key
from ..errors import ConfigError
from ..scan import LaserScan, covers_full_circle, last_beam_angle_rad
from .lidar_grid import FREE_MARGIN_M, LidarGrid, lidar_grid_cells
from .pose import Pose, as_pose
from .world import World

__all__ = [
    "EPS_TANGENT",
    "EPS_T_M",
    "MIN_LENGTH_M",
    "NO_RETURN_CHOICES",
    "SETTINGS_FIELDS",
    "TOO_CLOSE_CHOICES",
    "Lidar",
    "LidarParams",
    "beam_directions",
    "cast_ranges",
    "cast_ranges_batch",
    "cast_ranges_dirs",
    "cast_ranges_grid",
    "draw_scan_noise",
    "finish_ranges",
    "finish_ranges_drawn",
    "finish_ranges_noisy",
    "pack_scan",
    "scan_ranges",
    "scan_ranges_drawn",
    "scan_ranges_many",
    "scan_ranges_packed",
    "sensor_origin",
    "world_arrays",
]

NO_RETURN_CHOICES = ("inf", "range_max")
TOO_CLOSE_CHOICES = ("-inf", "no_return")

_TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / _TWO_PI
# Tolerances of the measure-zero cases (see the module docstring), public because the
# numpy reference caster (``lidar_reference``) decides the same cases with the same
# numbers. They are far below any physical scale and far above the rounding of world
# coordinates of ~1e3 m.
#: An end point this close (metres) to a beam's line is on it, and a hit this far
#: behind the origin is a hit at 0.
EPS_T_M = 1e-9
#: Relative slack of r^2 - p^2 at a circle's tangent.
EPS_TANGENT = 1e-12
#: A shorter segment (metres) is a point: nothing to hit.
MIN_LENGTH_M = 1e-12
# A segment subtending more than pi minus this (the origin almost on it) is tested
# against every beam instead of an interval; so is a circle seen from closer than
# r / (1 - this). It is far above twice the error of _fast_atan2.
_SPAN_ALL_RAD = 1e-3
# Bound on |_fast_atan2 - atan2| (the tests check it) and the padding of the beam
# windows, well above it (and above the rounding of the beam table's angles, ~1e-15).
_ATAN2_ERR_RAD = 2e-6
_WINDOW_PAD_RAD = 1e-4
# From at least _NEAR_PAD_M away, the widening of a window by the EPS_T_M tolerance
# (2 eps / near) is at most _NEAR_PAD_RAD.
_NEAR_PAD_M = 1e-4
_NEAR_PAD_RAD = 2.0 * EPS_T_M / _NEAR_PAD_M
# ``cast_ranges_dirs`` first drops a segment whose bounding box lies outside the square of
# half-side ``range_max_m + _BOX_PAD_M`` around the sensor (world frame, no rotation, no
# division): every point of it is then farther than ``range_max_m + _BOX_PAD_M``, and the
# exact test in the sensor frame, whose rounding is ~1e-16 of the world's coordinates,
# skips it too. The pad is far above that rounding for any world up to ~1e8 m.
_BOX_PAD_M = 1e-6
# atan(a) ~ a * sum_k C_k a^(2k) on [0, 1]: a near-minimax fit (Lawson-weighted least
# squares), max error 1.7e-6 rad.
_ATAN_C0 = 0.9999772220688752
_ATAN_C1 = -0.3326229004282153
_ATAN_C2 = 0.19354085289507975
_ATAN_C3 = -0.11642773108950903
_ATAN_C4 = 0.05264875807190297
_ATAN_C5 = -0.011719703939301412
_EMPTY_CIRCLES = np.zeros((0, 3), dtype=np.float64)
# The draws of a lidar that makes none (empty, so nothing is ever read from it).
_NO_DRAWS = np.empty(0)

#: The lidar's numbers in ``LidarParams.settings_vector()``, in order: the ``settings``
#: argument of ``scan_ranges_drawn`` and ``scan_ranges_many``.
SETTINGS_FIELDS = (
    "mount_x_m",
    "mount_y_m",
    "mount_yaw_rad",
    "angle_min_rad",
    "angle_increment_rad",
    "range_min_m",
    "range_max_m",
    "noise_sigma_m",
    "dropout_prob",
    "no_return_value",
    "too_close_value",
)
S_MOUNT_X, S_MOUNT_Y, S_MOUNT_YAW, S_ANGLE_MIN, S_INC = 0, 1, 2, 3, 4
S_RMIN, S_RMAX, S_NOISE, S_DROPOUT, S_NO_RETURN, S_TOO_CLOSE = 5, 6, 7, 8, 9, 10


# ====================================================================== parameters
@dataclass(frozen=True)
class LidarParams:
    """A planar lidar: beam layout, range limits, mount pose, noise and conventions.

    The default is the paper's sensor: 360 beams 1 degree apart covering the full
    circle from -180 degrees, 5 m maximum range, 5.5 Hz scans.

    Attributes:
        num_beams: number of beams ``n >= 1``.
        angle_min_rad: sensor-frame angle of beam 0, radians (REP 103).
        angle_increment_rad: angle between consecutive beams, radians, non-zero
            (negative for a clockwise lidar); ``n * |increment| <= 2 pi``.
        range_min_m: smallest measurable range, metres (>= 0). The default 0.15 m is
            the blind zone of the RPLIDAR A1, the common 5.5 Hz, 1-degree lidar the
            paper's sensor matches; nothing changes inside a robot body radius that
            large anyway when the lidar sits on the axle centre.
        range_max_m: largest measurable range, metres, finite, ``> range_min_m``.
        mount_x_m, mount_y_m, mount_yaw_rad: the sensor frame's pose in the robot frame.
        noise_sigma_m: standard deviation of the Gaussian range noise, metres (>= 0).
        dropout_prob: probability in ``[0, 1]`` that a beam returns nothing.
        no_return: ``"inf"`` (REP 117) or ``"range_max"`` (many drivers, IR-SIM): the
            value reported when nothing is hit within ``range_max_m`` and on a dropout.
        too_close: ``"-inf"`` (REP 117) or ``"no_return"``: the value reported for a hit
            closer than ``range_min_m``.
        rate_hz: scan rate, Hz (> 0). Informative: the simulation derives its scan
            period from it (``scan_period_s``).

    Raises:
        ConfigError: naming the field, for a wrong type, a non-finite number or a value
            out of range.
    """

    num_beams: int = 360
    angle_min_rad: float = -math.pi
    angle_increment_rad: float = math.radians(1.0)
    range_min_m: float = 0.15
    range_max_m: float = 5.0
    mount_x_m: float = 0.0
    mount_y_m: float = 0.0
    mount_yaw_rad: float = 0.0
    noise_sigma_m: float = 0.0
    dropout_prob: float = 0.0
    no_return: str = "inf"
    too_close: str = "-inf"
    rate_hz: float = 5.5

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        n = self.num_beams
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise ConfigError(f"expected an integer, got {n!r}", field="num_beams")
        if n < 1:
            raise ConfigError(f"must be >= 1, got {n}", field="num_beams")
        set_(self, "num_beams", int(n))
        for name in (
            "angle_min_rad",
            "angle_increment_rad",
            "range_min_m",
            "range_max_m",
            "mount_x_m",
            "mount_y_m",
            "mount_yaw_rad",
            "noise_sigma_m",
            "dropout_prob",
            "rate_hz",
        ):
            set_(self, name, float_of(getattr(self, name), name))
        inc = self.angle_increment_rad
        if inc == 0.0:
            raise ConfigError("must be non-zero", field="angle_increment_rad")
        if abs(inc) * self.num_beams > _TWO_PI * (1.0 + 1e-9):
            raise ConfigError(
                f"{self.num_beams} beams of {inc} rad cover more than a full circle "
                f"({math.degrees(abs(inc) * self.num_beams):.6g} degrees)",
                field="angle_increment_rad",
            )
        if self.range_min_m < 0.0:
            raise ConfigError(f"must be >= 0, got {self.range_min_m}", field="range_min_m")
        if not self.range_max_m > self.range_min_m:
            raise ConfigError(
                f"must be > range_min_m ({self.range_min_m}), got {self.range_max_m}",
                field="range_max_m",
            )
        if self.noise_sigma_m < 0.0:
            raise ConfigError(f"must be >= 0, got {self.noise_sigma_m}", field="noise_sigma_m")
        if not 0.0 <= self.dropout_prob <= 1.0:
            raise ConfigError(f"must be in [0, 1], got {self.dropout_prob}", field="dropout_prob")
        if self.rate_hz <= 0.0:
            raise ConfigError(f"must be > 0, got {self.rate_hz}", field="rate_hz")
        if self.no_return not in NO_RETURN_CHOICES:
            raise ConfigError(
                f"expected one of {', '.join(NO_RETURN_CHOICES)}, got {self.no_return!r}",
                field="no_return",
            )
        if self.too_close not in TOO_CLOSE_CHOICES:
            raise ConfigError(
                f"expected one of {', '.join(TOO_CLOSE_CHOICES)}, got {self.too_close!r}",
                field="too_close",
            )

    # ------------------------------------------------------------------ constructors
    @classmethod
    def paper_sensor(cls, **overrides: Any) -> LidarParams:
        """The paper's sensor (360 beams, 1 degree, 5 m, 5.5 Hz), with ``overrides``."""
        return cls(**overrides)

    @classmethod
    def from_fov(
        cls, fov_rad: float, resolution_rad: float, *, centre_rad: float = 0.0, **overrides: Any
    ) -> LidarParams:
        """A lidar covering ``fov_rad`` around ``centre_rad`` every ``resolution_rad``.

        A full circle (``fov_rad = 2 pi``) gets ``2 pi / resolution`` beams starting at
        ``centre - pi`` (the last beam is one step short of the first, no duplicate); a
        partial view gets ``fov / resolution + 1`` beams from ``centre - fov / 2`` to
        ``centre + fov / 2`` inclusive (270 degrees at 0.25 degrees -> 1081 beams).

        Raises:
            ConfigError: when ``fov_rad`` is not in ``(0, 2 pi]``, ``resolution_rad`` is
                not positive, or the field of view is not a whole number of steps.
        """
        fov = float_of(fov_rad, "fov_rad")
        res = float_of(resolution_rad, "resolution_rad")
        centre = float_of(centre_rad, "centre_rad")
        if not 0.0 < fov <= _TWO_PI * (1.0 + 1e-9):
            raise ConfigError(f"must be in (0, 2 pi], got {fov}", field="fov_rad")
        if res <= 0.0 or res > fov:
            raise ConfigError(f"must be in (0, fov_rad], got {res}", field="resolution_rad")
        steps = fov / res
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
            raise ConfigError(
                f"the field of view ({fov} rad) is not a whole number of steps of {res} rad",
                field="resolution_rad",
            )
        steps_i = int(round(steps))
        full = abs(fov - _TWO_PI) <= 1e-9 * _TWO_PI
        num = steps_i if full else steps_i + 1
        return cls(
            num_beams=num,
            angle_min_rad=centre - 0.5 * fov,
            angle_increment_rad=fov / steps_i,
            **overrides,
        )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> LidarParams:
        """Parameters from a mapping (a YAML ``lidar:`` section).

        Keys are the field names; every ``*_rad`` field may instead be given in degrees
        as ``*_deg`` (``angle_min_deg``, ``angle_increment_deg``, ``mount_yaw_deg``). The
        beam layout may instead be ``fov_deg`` + ``resolution_deg`` (optionally
        ``centre_deg``), see ``from_fov``.

        Raises:
            ConfigError: naming ``source`` and the field, for unknown keys, a key given
                both in radians and degrees, or any invalid value.
        """
        if not isinstance(data, Mapping):
            raise ConfigError(f"expected a mapping, got {type(data).__name__}", source=source)
        names = {f.name for f in fields(cls)}
        deg_names = {n[: -len("_rad")] + "_deg": n for n in names if n.endswith("_rad")}
        fov_keys = ("fov_deg", "resolution_deg", "centre_deg")
        kwargs: dict[str, Any] = {}
        for key, value in data.items():
            if not isinstance(key, str) or (
                key not in names and key not in deg_names and key not in fov_keys
            ):
                allowed = sorted(names | set(deg_names) | set(fov_keys))
                raise ConfigError(
                    unknown_key(key, allowed),
                    source=source,
                    field=str(key),
                )
            if key in deg_names:
                rad_name = deg_names[key]
                if rad_name in data:
                    raise ConfigError(
                        f"given both as {rad_name} and {key}", source=source, field=key
                    )
                try:
                    kwargs[rad_name] = math.radians(float_of(value, key))
                except ConfigError as err:
                    raise ConfigError(err.message, source=source, field=key) from None
            elif key not in fov_keys:
                kwargs[key] = value
        try:
            if "fov_deg" in data:
                for clash in ("angle_min_rad", "angle_increment_rad"):
                    if clash in kwargs:
                        key = clash if clash in data else clash[: -len("_rad")] + "_deg"
                        raise ConfigError("cannot be combined with fov_deg", field=key)
                fov_rad = math.radians(float_of(data["fov_deg"], "fov_deg"))
                if "resolution_deg" in data and "num_beams" in data:
                    raise ConfigError(
                        "give resolution_deg or num_beams with fov_deg, not both", field="num_beams"
                    )
                if "resolution_deg" not in data and "num_beams" not in data:
                    raise ConfigError(
                        "is required with fov_deg (or num_beams)", field="resolution_deg"
                    )
                if "num_beams" in data:
                    resolution_rad = fov_rad / _steps_of_beams(kwargs.pop("num_beams"), fov_rad)
                else:
                    resolution_rad = math.radians(
                        float_of(data["resolution_deg"], "resolution_deg")
                    )
                return cls.from_fov(
                    fov_rad,
                    resolution_rad,
                    centre_rad=math.radians(float_of(data.get("centre_deg", 0.0), "centre_deg")),
                    **kwargs,
                )
            for key in ("resolution_deg", "centre_deg"):
                if key in data:
                    raise ConfigError("only allowed together with fov_deg", field=key)
            return cls(**kwargs)
        except ConfigError as err:
            field = {"fov_rad": "fov_deg", "resolution_rad": "resolution_deg"}.get(
                err.field or "", err.field
            )
            raise ConfigError(err.message, source=source, field=field) from None

    # ------------------------------------------------------------------ derived values
    @property
    def angle_max_rad(self) -> float:
        """Angle of the last beam, radians: ``angle_min + (n - 1) * increment``."""
        return last_beam_angle_rad(self.angle_min_rad, self.angle_increment_rad, self.num_beams)

    @property
    def is_full_circle(self) -> bool:
        """True when the beams cover 360 degrees."""
        return covers_full_circle(self.angle_increment_rad, self.num_beams)

    @property
    def scan_period_s(self) -> float:
        """``1 / rate_hz``, seconds."""
        return 1.0 / self.rate_hz

    @property
    def no_return_value(self) -> float:
        """The number reported for "no return": ``inf`` or ``range_max_m``."""
        return math.inf if self.no_return == "inf" else self.range_max_m

    @property
    def too_close_value(self) -> float:
        """The number reported for a hit closer than ``range_min_m``."""
        return -math.inf if self.too_close == "-inf" else self.no_return_value

    @property
    def is_noisy(self) -> bool:
        """True when a scan draws random numbers (noise or dropouts)."""
        return self.noise_sigma_m > 0.0 or self.dropout_prob > 0.0

    def settings_vector(self) -> npt.NDArray[np.float64]:
        """``(11,)`` float64: the ``SETTINGS_FIELDS`` values, the ``settings`` of the
        compiled ``scan_ranges_drawn`` and ``scan_ranges_many``."""
        return np.array([float(getattr(self, name)) for name in SETTINGS_FIELDS])


def _steps_of_beams(num_beams: Any, fov_rad: float) -> int:
    """The number of beam steps ``num_beams`` beams make over ``fov_rad`` (``from_fov``'s
    layout: a full circle has as many steps as beams, a partial view one fewer)."""
    if isinstance(num_beams, bool) or not isinstance(num_beams, (int, np.integer)):
        raise ConfigError(f"expected an integer, got {num_beams!r}", field="num_beams")
    full = abs(fov_rad - _TWO_PI) <= 1e-9 * _TWO_PI
    steps = int(num_beams) if full else int(num_beams) - 1
    if steps < 1:
        raise ConfigError(
            f"must be >= {1 if full else 2} for this field of view, got {num_beams}",
            field="num_beams",
        )
    return steps


# ====================================================================== numba kernels
@njit(cache=True, error_model="numpy")
def sensor_origin(
    x_m: float, y_m: float, yaw_rad: float, mount_x_m: float, mount_y_m: float, mount_yaw_rad: float
) -> tuple[float, float, float]:
    """World-frame pose ``(x_m, y_m, yaw_rad)`` of a sensor mounted at ``mount_*`` on a
    robot at ``(x_m, y_m, yaw_rad)``."""
    c = math.cos(yaw_rad)
    s = math.sin(yaw_rad)
    return (
        x_m + c * mount_x_m - s * mount_y_m,
        y_m + s * mount_x_m + c * mount_y_m,
        yaw_rad + mount_yaw_rad,
    )


@njit(cache=True, error_model="numpy")
def beam_directions(
    angle_min_rad: float, angle_increment_rad: float, num_beams: int
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Sensor-frame unit vectors of the beams: two ``(num_beams,)`` float64 arrays
    ``cos(angle_i)`` and ``sin(angle_i)``, ``angle_i = angle_min + i * increment``.

    Compute it once per lidar and pass it to ``cast_ranges_dirs``; both ``Lidar`` and
    the compiled episode path use this function, so their ranges agree bit for bit.
    """
    c = np.empty(num_beams)
    s = np.empty(num_beams)
    for i in range(num_beams):
        a = angle_min_rad + i * angle_increment_rad
        c[i] = math.cos(a)
        s[i] = math.sin(a)
    return c, s


@njit(cache=True, error_model="numpy", inline="always")
def _atan_unit(a: float) -> float:
    """``atan(a)`` for ``a`` in [0, 1] to within ``_ATAN2_ERR_RAD``: an odd polynomial."""
    a2 = a * a
    return a * (
        _ATAN_C0
        + a2 * (_ATAN_C1 + a2 * (_ATAN_C2 + a2 * (_ATAN_C3 + a2 * (_ATAN_C4 + a2 * _ATAN_C5))))
    )


@njit(cache=True, error_model="numpy", inline="always")
def _fast_atan2(y: float, x: float) -> float:
    """``atan2(y, x)`` to within ``_ATAN2_ERR_RAD`` (``_atan_unit`` and the octant
    symmetries): cheaper than libm's, and only used to pick candidate beams, never for a
    range. Branches, which the one-segment code predicts well; ``_fast_atan2_select``
    is the same floats for loops that vectorise."""
    ax = abs(x)
    ay = abs(y)
    hi = max(ax, ay)
    if hi == 0.0:
        return 0.0
    r = _atan_unit(min(ax, ay) / hi)
    if ay > ax:
        r = 0.5 * math.pi - r
    if x < 0.0:
        r = math.pi - r
    if y < 0.0:
        r = -r
    return r


@njit(cache=True, error_model="numpy", inline="always")
def _fast_atan2_select(y: float, x: float) -> float:
    """``_fast_atan2`` with selects instead of branches (the same floats), so that a loop
    over it vectorises."""
    ax = abs(x)
    ay = abs(y)
    hi = max(ax, ay)
    r = _atan_unit(min(ax, ay) / hi if hi > 0.0 else 0.0)
    r = 0.5 * math.pi - r if ay > ax else r
    r = math.pi - r if x < 0.0 else r
    return -r if y < 0.0 else r


@njit(cache=True, error_model="numpy", inline="always")
def _index_window(
    start_rad: float,
    span_rad: float,
    angle_min_rad: float,
    inv_inc: float,
    forward: bool,
    pad_rad: float,
) -> tuple[float, float, float]:
    """The fractional beam-index window ``[k_lo, k_hi]`` of the CCW angular interval
    ``[start - pad, start + span + pad]`` (sensor frame), and ``2 pi / |increment|``
    (the shift of the same window one turn later); ``inv_inc`` is ``1 / |increment|``
    (multiplications instead of divisions: their rounding, ~1e-13 beams, is far inside
    the padding, and the window only picks beams, never a range). Beam ``k`` lies at offset
    ``k * |increment|`` from beam 0 in the scan direction. Callers pad by
    ``_WINDOW_PAD_RAD``, which covers the error of ``_fast_atan2``, plus the widening
    by the hit tolerances: every beam that can hit lies in the window
    (``tests/sim/test_lidar_window.py`` checks it against a cast of every beam)."""
    if forward:
        off = start_rad - angle_min_rad
    else:
        off = angle_min_rad - start_rad - span_rad
    off -= _TWO_PI * math.floor(off * _INV_TWO_PI)  # into [0, 2 pi]; cheaper than fmod
    return (off - pad_rad) * inv_inc, (off + span_rad + pad_rad) * inv_inc, _TWO_PI * inv_inc


@njit(cache=True, error_model="numpy", inline="always")
def _clamp_window(k_lo: float, k_hi: float, shift: float, n: int) -> tuple[int, int]:
    """Integer beam indices ``lo..hi`` of the window shifted by ``shift`` beams, clipped
    to ``0..n-1`` (``lo > hi`` when empty)."""
    lo = max(0, int(math.ceil(k_lo + shift)))
    hi = min(n - 1, int(math.floor(k_hi + shift)))
    return lo, hi


@njit(cache=True, error_model="numpy", inline="always")
def _window_runs(k_lo: float, k_hi: float, turn: float, n: int) -> tuple[int, int, int, int]:
    """The beam indices of the window ``[k_lo, k_hi]`` (``_index_window``) as two runs
    ``lo0..hi0`` and ``lo1..hi1`` (``lo > hi`` when empty): the window itself and the
    part that runs past the seam of the scan, one turn later or earlier.

    ``k_lo >= -pad`` and ``k_lo < turn``, and ``n <= turn`` up to rounding, so the window
    one turn later reaches a beam only when ``k_lo < 0`` and one turn earlier only when
    ``k_hi >= turn``: at most one of the two (a window is narrower than a turn)."""
    lo0, hi0 = _clamp_window(k_lo, k_hi, 0.0, n)
    lo1, hi1 = 0, -1
    if k_lo < 0.0:
        lo1, hi1 = _clamp_window(k_lo, k_hi, turn, n)
    elif k_hi >= turn:
        lo1, hi1 = _clamp_window(k_lo, k_hi, -turn, n)
    return lo0, hi0, lo1, hi1


@njit(cache=True, error_model="numpy", inline="always")
def _segment_hit(c: float, s: float, ax: float, ay: float, bx: float, by: float) -> float:
    """The range at which the beam of unit vector ``(c, s)`` meets the sensor-frame
    segment ``a-b``, ``inf`` for a miss (no range_max check).

    With ``d`` the beam's unit vector, ``s = d x p`` is the signed distance of a point
    ``p`` from the beam's line and ``t = d . p`` its position along the beam. The beam
    meets the segment where ``s`` changes sign, at ``t_a + w (t_b - t_a)`` with
    ``w = s_a / (s_a - s_b)``. An end point within ``EPS_T_M`` of the line counts as
    on it, and a segment lying within that band along the line is met at its nearer
    end (or at 0 from inside): decided on distances, which rotating or translating the
    scene changes only by rounding, rather than on the ill-conditioned segment
    parameter of a grazing beam. Branch-free (selects), so loops over it vectorise. A
    hit at 0 is +0.0 (``max(0.0, t)`` keeps the first of equal operands), so the
    minimum over obstacles is the same float in any order.
    """
    sa = c * ay - s * ax
    sb = c * by - s * bx
    ta = c * ax + s * ay
    tb = c * bx + s * by
    w = min(1.0, max(0.0, sa / (sa - sb)))
    t_cross = ta + w * (tb - ta)
    along = (abs(sa) <= EPS_T_M) & (abs(sb) <= EPS_T_M)
    meets = (min(sa, sb) <= EPS_T_M) & (max(sa, sb) >= -EPS_T_M)
    t = min(ta, tb) if along else t_cross
    ahead = (max(ta, tb) if along else t_cross) >= -EPS_T_M
    return max(0.0, t) if meets & ahead else math.inf


@njit(cache=True, error_model="numpy", inline="always")
def _segment_beams(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    lo: int,
    hi: int,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
) -> None:
    """Lower ``out[lo..hi]`` to the hits of those beams (``_segment_hit``) on the
    sensor-frame segment ``a-b`` (no range_max check).

    The run widens to whole blocks of four beams (within ``0..n-1``), so that the
    vectorised loop has no scalar remainder: a beam tested beyond the window only
    adds the pair's own exact hit (``inf`` for a miss) to the minimum, the same float
    a cast of every beam takes."""
    lo = lo & -4
    hi = min(beam_cos.shape[0] - 1, hi | 3)
    cs = beam_cos[lo : hi + 1]
    sn = beam_sin[lo : hi + 1]
    best = out[lo : hi + 1]
    # Branch-free over slices (a miss selects inf) so that LLVM vectorises the loop.
    for k in range(best.shape[0]):
        best[k] = min(best[k], _segment_hit(cs[k], sn[k], ax, ay, bx, by))


@njit(cache=True, error_model="numpy", inline="always")
def _circle_hit(c: float, s: float, qx: float, qy: float, r2: float, slack: float) -> float:
    """The range at which the beam of unit vector ``(c, s)`` meets the circle of centre
    ``q`` (sensor frame) and squared radius ``r2`` from outside, ``inf`` for a miss;
    ``slack`` is ``EPS_TANGENT * r2``, the tolerance of a tangent."""
    along = qx * c + qy * s  # the centre's projection on the ray
    perp = qx * s - qy * c  # the centre's signed distance from the ray's line
    h2 = r2 - perp * perp
    t = along - math.sqrt(max(h2, 0.0))
    ok = (h2 >= -slack) & (t >= -EPS_T_M)
    return max(0.0, t) if ok else math.inf


@njit(cache=True, error_model="numpy", inline="always")
def _circle_beams(
    qx: float,
    qy: float,
    r: float,
    lo: int,
    hi: int,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
) -> None:
    """Lower ``out[lo..hi]`` to the hits of those beams on the circle of centre ``q``
    (sensor frame) and radius ``r``, the sensor not inside it."""
    r2 = r * r
    slack = EPS_TANGENT * r2
    cs = beam_cos[lo : hi + 1]
    sn = beam_sin[lo : hi + 1]
    best = out[lo : hi + 1]
    for k in range(best.shape[0]):
        best[k] = min(best[k], _circle_hit(cs[k], sn[k], qx, qy, r2, slack))


# What a cull decides for one obstacle (``_segment_window``, ``_circle_window``): out of
# reach, every beam, the beams of a window, or every beam at 0 (inside a solid disc).
_SKIP, _ALL_BEAMS, _WINDOW, _INSIDE = 0, 1, 2, 3


# The grid kernel's scratch rows (``cast_ranges_grid``): the candidates' end points in
# the sensor frame, their beam window ``lo..hi``, what is left to do with them (a float,
# so that the pass deciding it vectorises), the directions of beams ``lo`` and ``lo + 1``
# and their hits.
_AX, _AY, _BX, _BY, _LO, _HI, _DO, _COS0, _SIN0, _COS1, _SIN1, _HIT0, _HIT1 = range(13)
_SCRATCH_ROWS = 13
# ``_DO``: nothing (out of range), done by the two hits (a window of at most two beams),
# a window of more beams (cast after), or a case the windows pass leaves to
# ``_segment_cast`` (near the sensor, seen wide, or across the seam of the scan).
_DO_NOTHING, _DO_TWO, _DO_RUN, _DO_SCALAR = 0.0, 1.0, 2.0, 3.0
# A window of at most this many beams is cast one beam at a time, a wider one by the
# vectorised ``_segment_beams``, whose set-up costs as much as several beams.
_SHORT_RUN = 8


@njit(cache=True, error_model="numpy", inline="always")
def _rotated(dx: float, dy: float, cy: float, sy: float) -> tuple[float, float]:
    """The world-frame offset ``(dx, dy)`` in the frame of heading ``(cy, sy) = (cos,
    sin)(yaw)`` (rotated by ``-yaw``), where the beam table applies."""
    return cy * dx + sy * dy, cy * dy - sy * dx


@njit(cache=True, error_model="numpy", inline="always")
def _segment_in_sensor_frame(
    segments: npt.NDArray[np.float64], j: int, ox_m: float, oy_m: float, cy: float, sy: float
) -> tuple[float, float, float, float]:
    """Segment ``j``'s end points in the frame of a sensor at ``(ox_m, oy_m)`` of heading
    ``(cy, sy)`` (``_rotated``)."""
    ax, ay = _rotated(segments[j, 0] - ox_m, segments[j, 1] - oy_m, cy, sy)
    bx, by = _rotated(segments[j, 2] - ox_m, segments[j, 3] - oy_m, cy, sy)
    return ax, ay, bx, by


@njit(cache=True, error_model="numpy", inline="always")
def _to_sensor_frame(
    cols: npt.NDArray[np.float64],
    s0: int,
    s1: int,
    ox_m: float,
    oy_m: float,
    cy: float,
    sy: float,
    sc: npt.NDArray[np.float64],
    nc: int,
) -> int:
    """Copy the segment columns ``s0..s1-1`` of ``cols`` (rows ``x0, y0, x1, y1``) into
    the scratch ``sc`` from column ``nc`` on, in the sensor frame (as
    ``_segment_in_sensor_frame``); returns the next free column. Slices, so that the loop
    runs from 0 and vectorises."""
    m = s1 - s0
    xa = cols[0, s0:s1]
    ya = cols[1, s0:s1]
    xb = cols[2, s0:s1]
    yb = cols[3, s0:s1]
    ax = sc[_AX, nc : nc + m]
    ay = sc[_AY, nc : nc + m]
    bx = sc[_BX, nc : nc + m]
    by = sc[_BY, nc : nc + m]
    for q in range(m):
        ax[q], ay[q] = _rotated(xa[q] - ox_m, ya[q] - oy_m, cy, sy)
        bx[q], by[q] = _rotated(xb[q] - ox_m, yb[q] - oy_m, cy, sy)
    return nc + m


@njit(cache=True, error_model="numpy", inline="always")
def _segment_outside_box(
    segments: npt.NDArray[np.float64],
    j: int,
    x_lo: float,
    x_hi: float,
    y_lo: float,
    y_hi: float,
) -> bool:
    """Whether segment ``j``'s bounding box misses the box ``[x_lo, x_hi] x [y_lo,
    y_hi]`` (world frame, ``_box_misses``)."""
    return _box_misses(
        segments[j, 0], segments[j, 1], segments[j, 2], segments[j, 3], x_lo, x_hi, y_lo, y_hi
    )


@njit(cache=True, error_model="numpy", inline="always")
def _box_misses(
    x0: float,
    y0: float,
    x1: float,
    y1: float,
    x_lo: float,
    x_hi: float,
    y_lo: float,
    y_hi: float,
) -> bool:
    """Whether the bounding box of the segment ``(x0, y0)-(x1, y1)`` misses the box
    ``[x_lo, x_hi] x [y_lo, y_hi]``. One branch for the four tests (``|``, not ``or``),
    as the outcome of each is as hard to predict as the next."""
    return (min(x0, x1) > x_hi) | (max(x0, x1) < x_lo) | (min(y0, y1) > y_hi) | (max(y0, y1) < y_lo)


@njit(cache=True, error_model="numpy", inline="always")
def _segment_window(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    rmax2: float,
    angle_min_rad: float,
    inv_inc: float,
    forward: bool,
) -> tuple[int, float, float, float]:
    """Which beams may meet the sensor-frame segment ``a-b``: ``(_SKIP, ...)`` for a
    point or a segment wholly beyond ``sqrt(rmax2)``, ``(_ALL_BEAMS, ...)`` when the
    origin all but touches it, else ``(_WINDOW, k_lo, k_hi, turn)`` (``_index_window``).

    A segment seen within ``atan(1/2)`` of its midpoint ``m`` (the common case: a wall
    piece not very close) gets the window ``angle(m) +- h``, where ``h = |m x a| /
    min(m . a, m . b)`` is the tangent of the larger angle between ``m`` and an end point
    (``|m x a| = |m x b|``), so at least that angle: one ``_fast_atan2`` instead of two.
    Other segments get the interval between their end points' angles."""
    ex = bx - ax
    ey = by - ay
    len2 = ex * ex + ey * ey
    if len2 <= MIN_LENGTH_M * MIN_LENGTH_M:
        return _SKIP, 0.0, 0.0, 0.0  # a point has no extent to hit
    tp = min(1.0, max(0.0, -(ax * ex + ay * ey) / len2))
    px = ax + tp * ex
    py = ay + tp * ey
    near2 = px * px + py * py
    if near2 > rmax2:
        return _SKIP, 0.0, 0.0, 0.0  # even its nearest point is out of range
    if near2 <= 16.0 * EPS_T_M * EPS_T_M:
        # The origin (all but) touches the segment: every beam may hit it (at 0).
        return _ALL_BEAMS, 0.0, 0.0, 0.0
    # A beam passing within EPS_T_M of the segment meets it: from nearby that
    # widens the interval by up to asin(eps / near) <= 2 eps / near, which is at most
    # _NEAR_PAD_RAD from _NEAR_PAD_M away.
    if near2 >= _NEAR_PAD_M * _NEAR_PAD_M:
        pad = _WINDOW_PAD_RAD + _NEAR_PAD_RAD
    else:
        pad = _WINDOW_PAD_RAD + 2.0 * EPS_T_M / math.sqrt(near2)
    mx = 0.5 * (ax + bx)
    my = 0.5 * (ay + by)
    cross = 0.5 * abs(mx * ey - my * ex)
    dot = min(mx * ax + my * ay, mx * bx + my * by)
    if dot > 0.0 and cross <= 0.5 * dot:
        half = cross / dot
        start = _fast_atan2(my, mx) - half
        span = 2.0 * half
    else:
        phi_a = _fast_atan2(ay, ax)
        phi_b = _fast_atan2(by, bx)
        delta = phi_b - phi_a  # in (-2 pi, 2 pi): wrap into [-pi, pi]
        if delta > math.pi:
            delta -= _TWO_PI
        elif delta < -math.pi:
            delta += _TWO_PI
        if abs(delta) > math.pi - _SPAN_ALL_RAD:
            # The origin is all but on the segment: the sign of delta is not to be
            # trusted, so test every beam.
            return _ALL_BEAMS, 0.0, 0.0, 0.0
        start = phi_a if delta >= 0.0 else phi_b
        span = abs(delta)
    k_lo, k_hi, turn = _index_window(start, span, angle_min_rad, inv_inc, forward, pad)
    return _WINDOW, k_lo, k_hi, turn


@njit(cache=True, error_model="numpy", inline="always")
def _circle_in_sensor_frame(
    circles: npt.NDArray[np.float64], j: int, ox_m: float, oy_m: float, cy: float, sy: float
) -> tuple[float, float, float]:
    """Circle ``j``'s centre in the sensor frame (as ``_segment_in_sensor_frame``) and
    its radius."""
    qx, qy = _rotated(circles[j, 0] - ox_m, circles[j, 1] - oy_m, cy, sy)
    return qx, qy, circles[j, 2]


@njit(cache=True, error_model="numpy", inline="always")
def _circle_to_sensor_frame(
    cols: npt.NDArray[np.float64], q: int, ox_m: float, oy_m: float, cy: float, sy: float
) -> tuple[float, float, float]:
    """``_circle_in_sensor_frame`` of column ``q`` of ``cols`` (rows ``cx, cy, r``)."""
    qx, qy = _rotated(cols[0, q] - ox_m, cols[1, q] - oy_m, cy, sy)
    return qx, qy, cols[2, q]


@njit(cache=True, error_model="numpy", inline="always")
def _circle_window(
    qx: float,
    qy: float,
    r: float,
    range_max_m: float,
    angle_min_rad: float,
    inv_inc: float,
    forward: bool,
) -> tuple[int, float, float, float]:
    """Which beams may meet the circle of sensor-frame centre ``q`` and radius ``r``:
    as ``_segment_window``, and ``(_INSIDE, ...)`` for a sensor inside it."""
    if r <= 0.0:
        return _SKIP, 0.0, 0.0, 0.0
    dist = math.sqrt(qx * qx + qy * qy)
    if dist - r > range_max_m:
        return _SKIP, 0.0, 0.0, 0.0
    if dist < r - EPS_T_M:
        return _INSIDE, 0.0, 0.0, 0.0
    ratio = r / dist
    if ratio >= 1.0 - _SPAN_ALL_RAD:
        return _ALL_BEAMS, 0.0, 0.0, 0.0
    half = math.asin(ratio)
    centre = _fast_atan2(qy, qx)
    pad = _WINDOW_PAD_RAD
    k_lo, k_hi, turn = _index_window(
        centre - half, 2.0 * half, angle_min_rad, inv_inc, forward, pad
    )
    return _WINDOW, k_lo, k_hi, turn


@njit(cache=True, error_model="numpy", inline="always")
def _segment_cast(
    ax: float,
    ay: float,
    bx: float,
    by: float,
    rmax2: float,
    angle_min_rad: float,
    inv_inc: float,
    forward: bool,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
) -> None:
    """Lower ``out`` to the hits of every beam that may meet the sensor-frame segment
    ``a-b`` (``_segment_window``; no range_max check)."""
    n = beam_cos.shape[0]
    kind, k_lo, k_hi, turn = _segment_window(ax, ay, bx, by, rmax2, angle_min_rad, inv_inc, forward)
    if kind == _SKIP:
        return
    if kind == _ALL_BEAMS:
        _segment_beams(ax, ay, bx, by, 0, n - 1, beam_cos, beam_sin, out)
        return
    # The window may run past the seam of the scan: then it is two runs of beams.
    lo0, hi0, lo1, hi1 = _window_runs(k_lo, k_hi, turn, n)
    if lo0 <= hi0:
        _segment_beams(ax, ay, bx, by, lo0, hi0, beam_cos, beam_sin, out)
    if lo1 <= hi1:
        _segment_beams(ax, ay, bx, by, lo1, hi1, beam_cos, beam_sin, out)


@njit(cache=True, error_model="numpy", inline="always")
def _circle_cast(
    qx: float,
    qy: float,
    r: float,
    range_max_m: float,
    angle_min_rad: float,
    inv_inc: float,
    forward: bool,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
) -> None:
    """Lower ``out`` to the hits of every beam that may meet the circle of sensor-frame
    centre ``q`` and radius ``r`` (``_circle_window``), or set it to 0 for a sensor
    inside it (a solid disc blocks every beam at once)."""
    n = beam_cos.shape[0]
    kind, k_lo, k_hi, turn = _circle_window(qx, qy, r, range_max_m, angle_min_rad, inv_inc, forward)
    if kind == _SKIP:
        return
    if kind == _INSIDE:
        for k in range(n):
            out[k] = 0.0
        return
    if kind == _ALL_BEAMS:
        _circle_beams(qx, qy, r, 0, n - 1, beam_cos, beam_sin, out)
        return
    lo0, hi0, lo1, hi1 = _window_runs(k_lo, k_hi, turn, n)
    if lo0 <= hi0:
        _circle_beams(qx, qy, r, lo0, hi0, beam_cos, beam_sin, out)
    if lo1 <= hi1:
        _circle_beams(qx, qy, r, lo1, hi1, beam_cos, beam_sin, out)


@njit(cache=True, error_model="numpy", inline="always")
def _clip_to_range(out: npt.NDArray[np.float64], range_max_m: float) -> None:
    """Map every range beyond ``range_max_m`` (a miss is inf) to inf."""
    for k in range(out.shape[0]):
        if out[k] > range_max_m:
            out[k] = math.inf


@njit(cache=True, error_model="numpy")
def cast_ranges_dirs(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    ox_m: float,
    oy_m: float,
    yaw_rad: float,
    angle_min_rad: float,
    angle_increment_rad: float,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    range_max_m: float,
    out: npt.NDArray[np.float64],
) -> None:
    """True ranges of every beam from a sensor at ``(ox_m, oy_m, yaw_rad)`` (world).

    Args:
        segments: ``(M, 4)`` float64 walls ``x0, y0, x1, y1``, world frame, metres.
        circles: ``(K, 3)`` float64 solid discs ``cx, cy, r`` (``(0, 3)`` for none).
        ox_m, oy_m, yaw_rad: the sensor frame's pose in the world (``sensor_origin``).
        angle_min_rad, angle_increment_rad: the beam layout (sensor frame).
        beam_cos, beam_sin: ``(n,)`` tables from ``beam_directions`` for that layout.
        range_max_m: finite maximum range, metres.
        out: ``(n,)`` float64, overwritten with the distance in metres to the nearest
            hit along each beam, ``inf`` when there is none within ``range_max_m``.
    """
    n = beam_cos.shape[0]
    for k in range(n):
        out[k] = math.inf
    cy = math.cos(yaw_rad)
    sy = math.sin(yaw_rad)
    inv_inc = 1.0 / abs(angle_increment_rad)
    forward = angle_increment_rad > 0.0
    rmax2 = range_max_m * range_max_m
    # The box test (``_BOX_PAD_M``) is a cheaper first cull than the exact one, which
    # decides for what it keeps.
    reach = range_max_m + _BOX_PAD_M
    x_lo, x_hi = ox_m - reach, ox_m + reach
    y_lo, y_hi = oy_m - reach, oy_m + reach
    # The loops spell out what _segment_cast and _circle_cast do: through the inlined
    # helpers (their early returns) this loop runs about a tenth slower on a room.
    for j in range(segments.shape[0]):
        if _segment_outside_box(segments, j, x_lo, x_hi, y_lo, y_hi):
            continue
        ax, ay, bx, by = _segment_in_sensor_frame(segments, j, ox_m, oy_m, cy, sy)
        kind, k_lo, k_hi, turn = _segment_window(
            ax, ay, bx, by, rmax2, angle_min_rad, inv_inc, forward
        )
        if kind == _SKIP:
            continue
        if kind == _ALL_BEAMS:
            _segment_beams(ax, ay, bx, by, 0, n - 1, beam_cos, beam_sin, out)
            continue
        # The window may run past the seam of the scan: then it is two runs of beams.
        lo0, hi0, lo1, hi1 = _window_runs(k_lo, k_hi, turn, n)
        if lo0 <= hi0:
            _segment_beams(ax, ay, bx, by, lo0, hi0, beam_cos, beam_sin, out)
        if lo1 <= hi1:
            _segment_beams(ax, ay, bx, by, lo1, hi1, beam_cos, beam_sin, out)
    for j in range(circles.shape[0]):
        qx, qy, r = _circle_in_sensor_frame(circles, j, ox_m, oy_m, cy, sy)
        kind, k_lo, k_hi, turn = _circle_window(
            qx, qy, r, range_max_m, angle_min_rad, inv_inc, forward
        )
        if kind == _SKIP:
            continue
        if kind == _INSIDE:
            # Inside a solid disc: it blocks every beam at once.
            for k in range(n):
                out[k] = 0.0
            continue
        if kind == _ALL_BEAMS:
            _circle_beams(qx, qy, r, 0, n - 1, beam_cos, beam_sin, out)
            continue
        lo0, hi0, lo1, hi1 = _window_runs(k_lo, k_hi, turn, n)
        if lo0 <= hi0:
            _circle_beams(qx, qy, r, lo0, hi0, beam_cos, beam_sin, out)
        if lo1 <= hi1:
            _circle_beams(qx, qy, r, lo1, hi1, beam_cos, beam_sin, out)
    for k in range(n):
        if out[k] > range_max_m:
            out[k] = math.inf


@njit(cache=True, error_model="numpy", inline="always")
def _line_span(
    j: int, oa_m: float, ob_m: float, rad: float, a0: float, b0: float, cell: float, n: int
) -> tuple[int, int]:
    """The cells ``i_lo..i_hi`` of line ``j`` of a grid that come within ``rad`` of the
    sensor (``i_lo > i_hi`` for none). For a row, ``a`` is y and ``b`` is x (``oa_m`` the
    sensor's y, ``a0`` the grid's lowest y, ``n`` the cells along x); for a column, the
    other way round."""
    line_lo = a0 + j * cell
    da = max(line_lo - oa_m, oa_m - (line_lo + cell), 0.0)
    if da > rad:
        return 1, 0
    half = math.sqrt(rad * rad - da * da)
    i_lo = max(math.floor((ob_m - half - b0) / cell), 0)
    i_hi = min(math.floor((ob_m + half - b0) / cell), n - 1)
    return int(i_lo), int(i_hi)


@njit(cache=True, error_model="numpy", inline="always")
def _line_faces_away(sheet: int, line_lo: float, cell: float, ox_m: float, oy_m: float) -> bool:
    """Whether every wall that sheet ``sheet`` of a grid by solid sides files in the
    line of cells from ``line_lo`` (a row's lowest y, a column's lowest x) faces away
    from a sensor at ``(ox_m, oy_m)``, by more than ``_BOX_PAD_M``: the sensor lies on
    the solid side of each (``lidar_grid``'s sheets: 0 free above, 1 free below, 2 free
    to the right, 3 free to the left)."""
    if sheet == 0:
        return oy_m < line_lo - _BOX_PAD_M
    if sheet == 1:
        return oy_m > line_lo + cell + _BOX_PAD_M
    if sheet == 2:
        return ox_m < line_lo - _BOX_PAD_M
    return ox_m > line_lo + cell + _BOX_PAD_M


@njit(cache=True, error_model="numpy", inline="always")
def _in_free_cell(
    x_m: float, y_m: float, solid: npt.NDArray[np.uint8], sx0: float, sy0: float, sres: float
) -> bool:
    """Whether ``(x_m, y_m)`` lies in a free cell of ``solid`` (``lidar_grid``), more
    than ``FREE_MARGIN_M`` inside it; outside the cells counts as solid."""
    h, w = solid.shape
    fx = (x_m - sx0) / sres
    fy = (y_m - sy0) / sres
    if not ((fx >= 0.0) & (fx < w) & (fy >= 0.0) & (fy < h)):
        return False
    i = int(math.floor(fx))
    j = int(math.floor(fy))
    if solid[j, i] != 0:
        return False
    m = FREE_MARGIN_M / sres
    return (fx - i > m) & (i + 1.0 - fx > m) & (fy - j > m) & (j + 1.0 - fy > m)


@njit(cache=True, error_model="numpy", inline="always")
def _grid_windows(
    sc: npt.NDArray[np.float64],
    nc: int,
    rmax2: float,
    angle_min_rad: float,
    inv_inc: float,
    forward: bool,
    n: int,
) -> None:
    """The beam window and ``_DO`` of the ``nc`` candidates in the scratch ``sc``, in one
    pass of selects (it vectorises). Where it decides, it decides as ``_segment_window``
    and ``_window_runs`` do, with the same floats: the segment skipped beyond
    ``sqrt(rmax2)``, a window from the midpoint's angle, padded for a segment at least
    ``_NEAR_PAD_M`` away; every other case is ``_DO_SCALAR``."""
    ax_ = sc[_AX, :nc]
    ay_ = sc[_AY, :nc]
    bx_ = sc[_BX, :nc]
    by_ = sc[_BY, :nc]
    lo_ = sc[_LO, :nc]
    hi_ = sc[_HI, :nc]
    do_ = sc[_DO, :nc]
    pad = _WINDOW_PAD_RAD + _NEAR_PAD_RAD
    turn = _TWO_PI * inv_inc
    last = n - 1.0
    for i in range(nc):
        ax = ax_[i]
        ay = ay_[i]
        bx = bx_[i]
        by = by_[i]
        ex = bx - ax
        ey = by - ay
        len2 = ex * ex + ey * ey
        tp = min(1.0, max(0.0, -(ax * ex + ay * ey) / len2))
        px = ax + tp * ex
        py = ay + tp * ey
        near2 = px * px + py * py
        mx = 0.5 * (ax + bx)
        my = 0.5 * (ay + by)
        cross = 0.5 * abs(mx * ey - my * ex)
        dot = min(mx * ax + my * ay, mx * bx + my * by)
        plain = (
            (len2 > MIN_LENGTH_M * MIN_LENGTH_M)
            & (near2 >= _NEAR_PAD_M * _NEAR_PAD_M)
            & (dot > 0.0)
            & (cross <= 0.5 * dot)
        )
        half = cross / dot
        start = _fast_atan2_select(my, mx) - half
        span = 2.0 * half
        off = start - angle_min_rad if forward else angle_min_rad - start - span
        off -= _TWO_PI * np.floor(off * _INV_TWO_PI)
        k_lo = (off - pad) * inv_inc
        k_hi = (off + span + pad) * inv_inc
        lo = max(0.0, np.ceil(k_lo))
        hi = min(last, np.floor(k_hi))
        plain = plain & (k_lo >= 0.0) & (k_hi < turn)  # one run: not across the seam
        lo_[i] = lo
        hi_[i] = hi
        todo = _DO_TWO if hi - lo <= 1.0 else _DO_RUN
        todo = _DO_NOTHING if near2 > rmax2 else todo
        do_[i] = todo if plain else _DO_SCALAR


@njit(cache=True, error_model="numpy", inline="always")
def _grid_two_hits(
    sc: npt.NDArray[np.float64],
    nc: int,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
) -> None:
    """Each ``_DO_TWO`` candidate's hits on the (at most two) beams of its window, inf
    for the others and for a beam outside the window: the beams' directions are looked
    up first, so that the pass over the hits reads rows only and vectorises."""
    lo_ = sc[_LO, :nc]
    cos0 = sc[_COS0, :nc]
    sin0 = sc[_SIN0, :nc]
    cos1 = sc[_COS1, :nc]
    sin1 = sc[_SIN1, :nc]
    last = np.uint64(beam_cos.shape[0] - 1)
    for i in range(nc):
        # Unsigned indices: numba then adds no negative-index fix-up to each load.
        k0 = min(np.uint64(lo_[i]), last)
        k1 = min(k0 + np.uint64(1), last)
        cos0[i] = beam_cos[k0]
        sin0[i] = beam_sin[k0]
        cos1[i] = beam_cos[k1]
        sin1[i] = beam_sin[k1]
    ax_ = sc[_AX, :nc]
    ay_ = sc[_AY, :nc]
    bx_ = sc[_BX, :nc]
    by_ = sc[_BY, :nc]
    hi_ = sc[_HI, :nc]
    do_ = sc[_DO, :nc]
    hit0 = sc[_HIT0, :nc]
    hit1 = sc[_HIT1, :nc]
    for i in range(nc):
        two = do_[i] == _DO_TWO
        h0 = _segment_hit(cos0[i], sin0[i], ax_[i], ay_[i], bx_[i], by_[i])
        h1 = _segment_hit(cos1[i], sin1[i], ax_[i], ay_[i], bx_[i], by_[i])
        hit0[i] = h0 if two & (lo_[i] <= hi_[i]) else math.inf
        hit1[i] = h1 if two & (lo_[i] + 1.0 <= hi_[i]) else math.inf


@njit(cache=True, error_model="numpy")
def cast_ranges_grid(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    grid: LidarGrid,
    ox_m: float,
    oy_m: float,
    yaw_rad: float,
    angle_min_rad: float,
    angle_increment_rad: float,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    range_max_m: float,
    out: npt.NDArray[np.float64],
) -> None:
    """``cast_ranges_dirs`` over what ``grid`` (the world's ``lidar_grid.build_lidar_grid``)
    files within range of the sensor: the same ranges, bit for bit; a grid of one cell
    casts the whole world.

    The short segments of the lines of cells in reach come as contiguous runs of
    columns, a run per row of cells (and, in a grid by solid sides, per column and
    sheet). From a sensor in a free cell (``_in_free_cell``), a grid by solid sides skips
    the lines whose walls all face away (``_line_faces_away``) and the long walls that
    face away: a beam from free space meets a wall that faces it before any that does
    not (``lidar_grid``), so the minimum per beam is the same. The runs are copied into
    the sensor frame, with the long segments in range (box test), and cast in passes
    over all of them: their windows (``_grid_windows``), their hits on
    a window of at most two beams (``_grid_two_hits``), each of those hits into its beam,
    then the wider windows and the cases the windows pass leaves to ``_segment_cast``.
    Every segment that ``cast_ranges_dirs`` tests is tested against the same beams, with
    the same floats, and the minimum per beam does not depend on the order
    (``_segment_hit``). The circles are cast one by one, as ``cast_ranges_dirs`` does.
    """
    meta, seg_start, seg_cols, seg_long, circ_start, circ_cols, circ_long, solid = grid
    nx = int(meta[3])
    ny = int(meta[4])
    if nx * ny == 1:
        cast_ranges_dirs(
            segments, circles, ox_m, oy_m, yaw_rad, angle_min_rad, angle_increment_rad,
            beam_cos, beam_sin, range_max_m, out,
        )  # fmt: skip
        return
    x0 = meta[0]
    y0 = meta[1]
    cell = meta[2]
    sheets = int(meta[6])
    n = beam_cos.shape[0]
    for k in range(n):
        out[k] = math.inf
    cy = math.cos(yaw_rad)
    sy = math.sin(yaw_rad)
    inv_inc = 1.0 / abs(angle_increment_rad)
    forward = angle_increment_rad > 0.0
    rmax2 = range_max_m * range_max_m
    # Everything with a point in range has its midpoint (centre) within ``reach`` more.
    rad = range_max_m + meta[5] + _BOX_PAD_M
    cull = sheets == 4 and _in_free_cell(ox_m, oy_m, solid, meta[7], meta[8], meta[9])
    j_lo = max(math.floor((oy_m - rad - y0) / cell), 0)
    j_hi = min(math.floor((oy_m + rad - y0) / cell), ny - 1)
    rows = max(j_hi - j_lo + 1, 0)
    spans = np.empty((rows, 2), dtype=np.int64)
    for r in range(rows):
        spans[r, 0], spans[r, 1] = _line_span(j_lo + r, oy_m, ox_m, rad, y0, x0, cell, nx)
    i_lo = 0
    cols = 0
    if sheets == 4:
        i_lo = max(math.floor((ox_m - rad - x0) / cell), 0)
        cols = max(min(math.floor((ox_m + rad - x0) / cell), nx - 1) - i_lo + 1, 0)
    col_spans = np.empty((cols, 2), dtype=np.int64)
    for r in range(cols):
        col_spans[r, 0], col_spans[r, 1] = _line_span(i_lo + r, ox_m, oy_m, rad, x0, y0, cell, ny)
    # The runs of columns of seg_cols to cast: each line of cells in reach of each sheet,
    # but the lines whose walls all face away.
    runs = np.empty((2 * (rows + cols) if sheets == 4 else rows, 2), dtype=np.int64)
    nrun = 0
    count = 0
    per_sheet = nx * ny + 1
    for k in range(sheets):
        by_rows = k < 2
        lines = rows if by_rows else cols
        first = j_lo if by_rows else i_lo
        for r in range(lines):
            lo, hi = (spans[r, 0], spans[r, 1]) if by_rows else (col_spans[r, 0], col_spans[r, 1])
            if lo > hi:
                continue
            line_lo = (y0 if by_rows else x0) + (first + r) * cell
            if cull and _line_faces_away(k, line_lo, cell, ox_m, oy_m):
                continue
            c = k * per_sheet + (first + r) * (nx if by_rows else ny)
            s0 = seg_start[c + lo]
            s1 = seg_start[c + hi + 1]
            runs[nrun, 0] = s0
            runs[nrun, 1] = s1
            nrun += s1 > s0
            count += s1 - s0
    box = range_max_m + _BOX_PAD_M  # the box test of cast_ranges_dirs
    pick = np.empty(seg_long.shape[1], dtype=np.int64)
    n_long = 0
    for q in range(seg_long.shape[1]):
        if _box_misses(
            seg_long[0, q], seg_long[1, q], seg_long[2, q], seg_long[3, q],
            ox_m - box, ox_m + box, oy_m - box, oy_m + box,
        ):  # fmt: skip
            continue
        # Facing away: the sensor lies on the solid side of the wall's line.
        if cull and (
            (ox_m - seg_long[0, q]) * seg_long[4, q] + (oy_m - seg_long[1, q]) * seg_long[5, q]
            < -_BOX_PAD_M
        ):
            continue
        pick[n_long] = q
        n_long += 1
    sc = np.empty((_SCRATCH_ROWS, count + n_long))
    nc = 0
    for r in range(nrun):
        nc = _to_sensor_frame(seg_cols, runs[r, 0], runs[r, 1], ox_m, oy_m, cy, sy, sc, nc)
    for p in range(n_long):
        q = pick[p]
        nc = _to_sensor_frame(seg_long, q, q + 1, ox_m, oy_m, cy, sy, sc, nc)
    _grid_windows(sc, nc, rmax2, angle_min_rad, inv_inc, forward, n)
    _grid_two_hits(sc, nc, beam_cos, beam_sin)
    last = np.uint64(n - 1)
    for i in range(nc):
        k0 = min(np.uint64(sc[_LO, i]), last)
        k1 = min(k0 + np.uint64(1), last)
        out[k0] = min(out[k0], sc[_HIT0, i])
        out[k1] = min(out[k1], sc[_HIT1, i])
    for i in range(nc):
        todo = sc[_DO, i]
        if todo <= _DO_TWO:
            continue
        ax, ay, bx, by = sc[_AX, i], sc[_AY, i], sc[_BX, i], sc[_BY, i]
        if todo == _DO_SCALAR:
            _segment_cast(
                ax, ay, bx, by, rmax2, angle_min_rad, inv_inc, forward, beam_cos, beam_sin, out
            )
        elif sc[_HI, i] - sc[_LO, i] < _SHORT_RUN:
            for k in range(np.uint64(sc[_LO, i]), np.uint64(sc[_HI, i]) + np.uint64(1)):
                out[k] = min(out[k], _segment_hit(beam_cos[k], beam_sin[k], ax, ay, bx, by))
        else:
            _segment_beams(
                ax, ay, bx, by, int(sc[_LO, i]), int(sc[_HI, i]), beam_cos, beam_sin, out
            )
    for r in range(rows):
        if spans[r, 0] > spans[r, 1]:
            continue
        c = (j_lo + r) * nx
        for q in range(circ_start[c + spans[r, 0]], circ_start[c + spans[r, 1] + 1]):
            qx, qy, rr = _circle_to_sensor_frame(circ_cols, q, ox_m, oy_m, cy, sy)
            _circle_cast(
                qx, qy, rr, range_max_m, angle_min_rad, inv_inc, forward, beam_cos, beam_sin, out
            )
    for q in range(circ_long.shape[1]):
        qx, qy, rr = _circle_to_sensor_frame(circ_long, q, ox_m, oy_m, cy, sy)
        _circle_cast(
            qx, qy, rr, range_max_m, angle_min_rad, inv_inc, forward, beam_cos, beam_sin, out
        )
    _clip_to_range(out, range_max_m)


@njit(cache=True, error_model="numpy")
def cast_ranges(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    ox_m: float,
    oy_m: float,
    yaw_rad: float,
    angle_min_rad: float,
    angle_increment_rad: float,
    num_beams: int,
    range_max_m: float,
    out: npt.NDArray[np.float64],
) -> None:
    """``cast_ranges_dirs`` that builds the direction table itself.

    Same arguments and result (bit for bit) but ``num_beams`` instead of the tables;
    the table costs ``2 n`` trigonometric calls per scan, so loops should compute it
    once with ``beam_directions`` and call ``cast_ranges_dirs``.
    """
    beam_cos, beam_sin = beam_directions(angle_min_rad, angle_increment_rad, num_beams)
    cast_ranges_dirs(
        segments,
        circles,
        ox_m,
        oy_m,
        yaw_rad,
        angle_min_rad,
        angle_increment_rad,
        beam_cos,
        beam_sin,
        range_max_m,
        out,
    )


@njit(cache=True, error_model="numpy")
def cast_ranges_batch(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    origins: npt.NDArray[np.float64],
    angle_min_rad: float,
    angle_increment_rad: float,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    range_max_m: float,
    out: npt.NDArray[np.float64],
) -> None:
    """``cast_ranges_dirs`` for each ``(P, 3)`` sensor pose row ``x_m, y_m, yaw_rad``
    of ``origins`` into the rows of ``out`` (``(P, n)``), in one compiled loop."""
    for p in range(origins.shape[0]):
        cast_ranges_dirs(
            segments,
            circles,
            origins[p, 0],
            origins[p, 1],
            origins[p, 2],
            angle_min_rad,
            angle_increment_rad,
            beam_cos,
            beam_sin,
            range_max_m,
            out[p],
        )


@njit(cache=True, error_model="numpy")
def finish_ranges(
    true_m: npt.NDArray[np.float64],
    range_min_m: float,
    range_max_m: float,
    no_return_value: float,
    too_close_value: float,
    out: npt.NDArray[np.float64],
) -> None:
    """Turn true ranges into reported ranges without noise (``out`` may be ``true_m``):
    beyond ``range_max_m`` -> ``no_return_value``, below ``range_min_m`` ->
    ``too_close_value``, otherwise unchanged."""
    for k in range(true_m.shape[0]):
        r = true_m[k]
        if r > range_max_m:
            out[k] = no_return_value
        elif r < range_min_m:
            out[k] = too_close_value
        else:
            out[k] = r


@njit(cache=True, error_model="numpy")
def finish_ranges_noisy(
    true_m: npt.NDArray[np.float64],
    range_min_m: float,
    range_max_m: float,
    noise_sigma_m: float,
    dropout_prob: float,
    no_return_value: float,
    too_close_value: float,
    rng: np.random.Generator,
    out: npt.NDArray[np.float64],
) -> None:
    """``finish_ranges`` plus range noise and dropouts drawn from ``rng``.

    Draws ``n`` standard normals when ``noise_sigma_m > 0`` and then ``n`` uniforms when
    ``dropout_prob > 0`` (nothing otherwise), and applies them with
    ``finish_ranges_drawn``: a hit becomes ``r + sigma * z`` clipped to
    ``[range_min_m, range_max_m]``; a beam whose uniform is below ``dropout_prob``
    reports ``no_return_value``. ``out`` must not be ``true_m``.
    """
    n = true_m.shape[0]
    normals = np.empty((1, n if noise_sigma_m > 0.0 else 0))
    uniforms = np.empty((1, n if dropout_prob > 0.0 else 0))
    draw_scan_noise(rng, noise_sigma_m > 0.0, dropout_prob > 0.0, normals, uniforms)
    finish_ranges_drawn(
        true_m,
        range_min_m,
        range_max_m,
        noise_sigma_m,
        dropout_prob,
        no_return_value,
        too_close_value,
        normals[0],
        uniforms[0],
        out,
    )


@njit(cache=True, error_model="numpy", inline="always")
def _cast(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    grid: LidarGrid | None,
    ox_m: float,
    oy_m: float,
    yaw_rad: float,
    angle_min_rad: float,
    angle_increment_rad: float,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    range_max_m: float,
    out: npt.NDArray[np.float64],
) -> None:
    """``cast_ranges_dirs`` over the whole world (``grid`` None, or of one cell) or
    ``cast_ranges_grid``. The grid's cells are counted here, before the call: passing its
    eight arrays to ``cast_ranges_grid`` costs a small world's scan a fifth more."""
    if grid is None or grid[0][3] * grid[0][4] == 1.0:
        cast_ranges_dirs(
            segments, circles, ox_m, oy_m, yaw_rad, angle_min_rad, angle_increment_rad,
            beam_cos, beam_sin, range_max_m, out,
        )  # fmt: skip
    else:
        cast_ranges_grid(
            segments, circles, grid, ox_m, oy_m, yaw_rad, angle_min_rad, angle_increment_rad,
            beam_cos, beam_sin, range_max_m, out,
        )  # fmt: skip


@njit(cache=True, error_model="numpy")
def scan_ranges(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    x_m: float,
    y_m: float,
    yaw_rad: float,
    mount_x_m: float,
    mount_y_m: float,
    mount_yaw_rad: float,
    angle_min_rad: float,
    angle_increment_rad: float,
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    range_min_m: float,
    range_max_m: float,
    noise_sigma_m: float,
    dropout_prob: float,
    no_return_value: float,
    too_close_value: float,
    rng: np.random.Generator,
    true_m: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
    grid: LidarGrid | None = None,
) -> None:
    """Everything ``Lidar.scan`` does, for compiled callers: the robot pose
    ``(x_m, y_m, yaw_rad)`` -> sensor pose -> true ranges (into the ``(n,)`` scratch
    ``true_m``) -> reported ranges with noise and dropouts (into ``(n,)`` ``out``).
    Given the world's ``grid``, it casts with ``cast_ranges_grid`` (the same ranges).

    With the same arguments and generator state it writes exactly what
    ``Lidar(params).scan(world, pose, rng).ranges_m`` holds (``rng`` is not touched
    when ``noise_sigma_m`` and ``dropout_prob`` are 0).
    """
    ox, oy, oyaw = sensor_origin(x_m, y_m, yaw_rad, mount_x_m, mount_y_m, mount_yaw_rad)
    _cast(
        segments, circles, grid, ox, oy, oyaw, angle_min_rad, angle_increment_rad,
        beam_cos, beam_sin, range_max_m, true_m,
    )  # fmt: skip
    finish_ranges_noisy(
        true_m,
        range_min_m,
        range_max_m,
        noise_sigma_m,
        dropout_prob,
        no_return_value,
        too_close_value,
        rng,
        out,
    )


@njit(cache=True, error_model="numpy", inline="always")
def finish_ranges_drawn(
    true_m: npt.NDArray[np.float64],
    range_min_m: float,
    range_max_m: float,
    noise_sigma_m: float,
    dropout_prob: float,
    no_return_value: float,
    too_close_value: float,
    normals: npt.NDArray[np.float64],
    uniforms: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
) -> None:
    """``finish_ranges`` plus range noise and dropouts on variates drawn beforehand
    (``out`` may be ``true_m``): the one noise step of every path (``Lidar.scan`` and
    ``scan_many`` draw with numpy, ``finish_ranges_noisy`` with numba's ``Generator``).

    ``normals[k]`` is beam ``k``'s standard normal, read only when ``noise_sigma_m > 0``,
    and ``uniforms[k]`` its uniform in ``[0, 1)``, read only when ``dropout_prob > 0``
    (either may then be empty). A hit becomes ``r + sigma * z`` clipped to
    ``[range_min_m, range_max_m]``; a beam whose uniform is below ``dropout_prob``
    reports ``no_return_value``.

    Compiled callers inline it: where a caller passes one array as both ``true_m`` and
    ``out``, LLVM then sees they are the same and vectorises the loops; through a call
    it cannot tell, checks for overlap at run time and, as they overlap, runs them one
    beam at a time.
    """
    # Selects, no branches, and the noise test outside the loops, so that LLVM
    # vectorises them. A hit's clip is the identity without noise.
    n = true_m.shape[0]
    if noise_sigma_m > 0.0:
        for k in range(n):
            r = true_m[k]
            v = min(range_max_m, max(range_min_m, r + noise_sigma_m * normals[k]))
            v = no_return_value if r > range_max_m else v
            out[k] = too_close_value if r < range_min_m else v
    else:
        for k in range(n):
            r = true_m[k]
            v = no_return_value if r > range_max_m else r
            out[k] = too_close_value if r < range_min_m else v
    if dropout_prob > 0.0:
        for k in range(n):
            out[k] = no_return_value if uniforms[k] < dropout_prob else out[k]


@njit(cache=True, error_model="numpy")
def scan_ranges_drawn(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    x_m: float,
    y_m: float,
    yaw_rad: float,
    settings: npt.NDArray[np.float64],
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    uniforms: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
    grid: LidarGrid | None = None,
) -> None:
    """``scan_ranges`` with the lidar's numbers packed (``settings``, see
    ``LidarParams.settings_vector``) and the noise drawn beforehand (``normals`` and
    ``uniforms`` as for ``finish_ranges_drawn``): the robot pose -> sensor pose -> true
    ranges -> reported ranges, into the ``(n,)`` ``out``; ``grid`` as for ``scan_ranges``.

    ``Lidar.scan`` calls it through ``scan_ranges_packed``: no ``Generator`` for numba
    to check on every call.
    """
    ox, oy, oyaw = sensor_origin(
        x_m, y_m, yaw_rad, settings[S_MOUNT_X], settings[S_MOUNT_Y], settings[S_MOUNT_YAW]
    )
    _cast(
        segments, circles, grid, ox, oy, oyaw, settings[S_ANGLE_MIN], settings[S_INC],
        beam_cos, beam_sin, settings[S_RMAX], out,
    )  # fmt: skip
    finish_ranges_drawn(
        out,
        settings[S_RMIN],
        settings[S_RMAX],
        settings[S_NOISE],
        settings[S_DROPOUT],
        settings[S_NO_RETURN],
        settings[S_TOO_CLOSE],
        normals,
        uniforms,
        out,
    )


@njit(cache=True, error_model="numpy")
def scan_ranges_packed(
    packed: npt.NDArray[np.float64],
    x_m: float,
    y_m: float,
    yaw_rad: float,
    draws: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
    grid: LidarGrid | None = None,
) -> None:
    """``scan_ranges_drawn`` with the world and the lidar packed into one array,
    ``Lidar.scan``'s one compiled call: numba's dispatcher types and unboxes every
    argument on every call, so fewer arguments are a cheaper call.

    ``packed`` is ``M, K``, the ``(M, 4)`` segments and the ``(K, 3)`` circles flattened,
    then the ``settings`` and the ``(n,)`` beam cosines and sines (``Lidar`` builds it
    once per world, ``pack_scan``); ``draws`` the scan's ``n`` standard normals (when
    ``noise_sigma_m > 0``) followed by its ``n`` uniforms (when ``dropout_prob > 0``);
    ``out`` and ``grid`` as for ``scan_ranges_drawn``.
    """
    m = int(packed[0])
    k = int(packed[1])
    segments = packed[2 : 2 + 4 * m].reshape((m, 4))
    circles = packed[2 + 4 * m : 2 + 4 * m + 3 * k].reshape((k, 3))
    n = out.shape[0]
    t = 2 + 4 * m + 3 * k
    num = len(SETTINGS_FIELDS)
    settings = packed[t : t + num]
    t += num
    used = n if settings[S_NOISE] > 0.0 else 0
    scan_ranges_drawn(
        segments, circles, x_m, y_m, yaw_rad, settings, packed[t : t + n],
        packed[t + n : t + 2 * n], draws[:used], draws[used:], out, grid,
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def scan_ranges_many(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    poses: npt.NDArray[np.float64],
    settings: npt.NDArray[np.float64],
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    uniforms: npt.NDArray[np.float64],
    out: npt.NDArray[np.float64],
    grid: LidarGrid | None = None,
) -> None:
    """``scan_ranges_drawn`` for each ``(P, 3)`` robot pose row ``x_m, y_m, yaw_rad`` into
    the rows of ``out`` (``(P, n)``), in one compiled loop; row ``p`` of ``normals`` and
    ``uniforms`` (``(P, n)``, or ``(P, 0)`` when unused) is scan ``p``'s draws; ``grid``
    as for ``scan_ranges``."""
    for p in range(poses.shape[0]):
        scan_ranges_drawn(
            segments,
            circles,
            poses[p, 0],
            poses[p, 1],
            poses[p, 2],
            settings,
            beam_cos,
            beam_sin,
            normals[p],
            uniforms[p],
            out[p],
            grid,
        )


@njit(cache=True)
def draw_scan_noise(
    rng: np.random.Generator,
    noise: bool,
    dropout: bool,
    normals: npt.NDArray[np.float64],
    uniforms: npt.NDArray[np.float64],
) -> None:
    """The draws of ``P`` successive noisy scans into the rows of ``(P, n)`` ``normals``
    and ``uniforms``: per scan ``n`` standard normals (when ``noise``), then ``n``
    uniforms (when ``dropout``), as ``P`` calls of ``Lidar.scan`` draw them. numba checks
    the generator's type once per call, not once per scan."""
    for p in range(normals.shape[0]):
        if noise:
            for k in range(normals.shape[1]):
                normals[p, k] = rng.standard_normal()
        if dropout:
            for k in range(uniforms.shape[1]):
                uniforms[p, k] = rng.random()


# ====================================================================== the sensor
def world_arrays(world: Any) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``(segments (M, 4), circles (K, 3))`` C-contiguous float64 arrays of ``world``
    (anything with ``segments`` and optionally ``circles``), without copying arrays that
    already are.

    Raises:
        ValueError: for a wrong shape or non-finite coordinates.
    """
    if isinstance(world, World):
        # Validated when it was built, read-only, C-contiguous float64: nothing to do.
        return world.segments, world.circles
    try:
        raw_seg = world.segments
    except AttributeError:
        raise ValueError(
            f"expected a World (with segments and circles), got {type(world).__name__}"
        ) from None
    seg = np.ascontiguousarray(raw_seg, dtype=np.float64)
    if seg.size == 0:
        seg = np.zeros((0, 4))
    if seg.ndim != 2 or seg.shape[1] != 4:
        raise ValueError(f"world.segments must have shape (M, 4), got {seg.shape}")
    raw_circ = getattr(world, "circles", None)
    circ = _EMPTY_CIRCLES if raw_circ is None else np.ascontiguousarray(raw_circ, dtype=np.float64)
    if circ.size == 0:
        circ = _EMPTY_CIRCLES
    if circ.ndim != 2 or circ.shape[1] != 3:
        raise ValueError(f"world.circles must have shape (K, 3), got {circ.shape}")
    if not (np.isfinite(seg).all() and np.isfinite(circ).all()):
        raise ValueError("world.segments and world.circles must be finite")
    return seg, circ


def pack_scan(
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
    settings: npt.NDArray[np.float64],
    beam_cos: npt.NDArray[np.float64],
    beam_sin: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """The ``packed`` array of ``scan_ranges_packed``: ``M, K``, the segments and the
    circles flattened, the settings (``LidarParams.settings_vector``), the beam cosines
    and sines."""
    head = np.array([segments.shape[0], circles.shape[0]], dtype=np.float64)
    return np.concatenate((head, segments.ravel(), circles.ravel(), settings, beam_cos, beam_sin))


def _compiled_entry(dispatcher: Any, args: tuple[Any, ...]) -> Any:
    """The compiled function ``dispatcher(*args)`` runs (compiled or loaded from numba's
    cache by this call), to be called with arguments of exactly those types: it skips
    the dispatcher's per-call typing of every argument, about half the cost of a call
    with six. ``dispatcher`` itself where numba does not expose it."""
    dispatcher(*args)
    try:
        return dispatcher.overloads[tuple(numba.typeof(a) for a in args)].entry_point
    except (AttributeError, KeyError, TypeError):
        return dispatcher


#: ``Lidar.scan`` takes its output rows from arrays of this many (``Lidar._take_row``).
_ROW_BLOCK = 16
_new_object = object.__new__
_set_attr = object.__setattr__


def _readonly_view(a: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    view = a.view()
    view.flags.writeable = False
    return view


def _pose_xyz(pose: Any) -> tuple[float, float, float]:
    """``as_pose(pose)`` as three floats, without building a ``Pose`` for the common
    forms (a tuple, a ``Pose``, a list or a NumPy row), which ``Lidar.scan`` gets on
    every call; anything else, and any bad value, goes through ``as_pose``."""
    if type(pose) is tuple and len(pose) == 3:
        x, y, yaw = pose
        # ``v - v`` is 0 for a finite float and NaN for inf or NaN.
        if (
            type(x) is float
            and type(y) is float
            and type(yaw) is float
            and (x - x) + (y - y) + (yaw - yaw) == 0.0
        ):
            return x, y, yaw
    if type(pose) in (tuple, Pose, list, np.ndarray) and len(pose) == 3:
        try:
            x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
        except (TypeError, ValueError):
            pass  # as_pose says what is wrong
        else:
            if math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw):
                return x, y, yaw
    p = as_pose(pose)
    return p.x, p.y, p.yaw


def _pose_rows(poses: Any) -> npt.NDArray[np.float64]:
    """``(N, 3)`` C-contiguous float64 robot poses from an array or a sequence of poses.

    Raises:
        ValueError: for another shape or non-finite values.
    """
    try:
        arr = np.ascontiguousarray(poses, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError("poses must be an (N, 3) array of x_m, y_m, yaw_rad rows") from None
    if arr.ndim == 1 and arr.size == 0:
        arr = arr.reshape(0, 3)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"poses must have shape (N, 3) (x_m, y_m, yaw_rad), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("poses must be finite")
    return arr


class Lidar:
    """The simulated lidar: ``scan(world, pose, rng)`` -> ``LaserScan``, and
    ``scan_many(world, poses, rng)`` -> ``(N, n)`` ranges.

    Holds the parameters, the beam-direction table and the packed settings. ``scan`` and
    ``scan_many`` run the same compiled functions (``scan_ranges_drawn``), and those
    compute what ``scan_ranges`` computes on the compiled episode path, so every path sees
    identical ranges.
    """

    def __init__(self, params: LidarParams | None = None) -> None:
        if params is None:
            params = LidarParams()
        if not isinstance(params, LidarParams):
            raise TypeError(f"expected LidarParams, got {type(params).__name__}")
        self._params = params
        beam_cos, beam_sin = beam_directions(
            params.angle_min_rad, params.angle_increment_rad, params.num_beams
        )
        # The compiled calls get writeable arrays: numba's dispatcher types a read-only
        # array on a slow path (microseconds per argument), which a scan would pay on
        # every call. The properties hand out read-only views.
        self._beam_cos = beam_cos
        self._beam_sin = beam_sin
        self._settings = params.settings_vector()
        self._noise = params.noise_sigma_m > 0.0
        self._dropout = params.dropout_prob > 0.0
        self._noisy = self._noise or self._dropout
        self._views = tuple(_readonly_view(a) for a in (beam_cos, beam_sin, self._settings))
        # The last World scanned (its read-only arrays), writeable copies of them, its
        # grid, its arrays and this lidar's packed for ``scan_ranges_packed``, and the
        # compiled function ``scan`` calls.
        self._world_copy: tuple[Any, ...] = (None,) * 7
        # ``scan``'s output rows, handed out one per scan (``_take_row``).
        self._rows: list[tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]] = []
        # Every scan of this lidar shares its metadata, checked once here by LaserScan;
        # ``scan`` copies these fields instead of checking them again on every call.
        self._scan_fields = dict(
            vars(
                LaserScan(
                    angle_min_rad=params.angle_min_rad,
                    angle_increment_rad=params.angle_increment_rad,
                    ranges_m=np.zeros(params.num_beams),
                    range_min_m=params.range_min_m,
                    range_max_m=params.range_max_m,
                )
            )
        )

    @property
    def params(self) -> LidarParams:
        """The parameters (frozen)."""
        return self._params

    @property
    def beam_cos(self) -> npt.NDArray[np.float64]:
        """``(n,)`` read-only cosines of the sensor-frame beam angles."""
        return self._views[0]

    @property
    def beam_sin(self) -> npt.NDArray[np.float64]:
        """``(n,)`` read-only sines of the sensor-frame beam angles."""
        return self._views[1]

    @property
    def settings(self) -> npt.NDArray[np.float64]:
        """``(11,)`` read-only ``params.settings_vector()``, for ``scan_ranges_drawn``
        and ``scan_ranges_many``."""
        return self._views[2]

    def _world_arrays(self, world: Any) -> tuple[Any, ...]:
        """``world_arrays(world)`` and the grid to cast with (None: the whole world); a
        ``World``'s arrays as writeable copies made once per world (its arrays are
        read-only and never change, so the copies stay equal to them)."""
        seg, circ = world_arrays(world)
        if not isinstance(world, World):
            return seg, circ, None
        last = self._world_copy
        if last[0] is seg and last[1] is circ:
            return last[2], last[3], last[4]
        grid = world.lidar_grid if lidar_grid_cells(world.lidar_grid) > 1 else None
        seg_copy, circ_copy = seg.copy(), circ.copy()
        packed, call = self._packed_call(seg_copy, circ_copy, grid)
        # One assignment: a thread sees the old world or the new one.
        self._world_copy = (seg, circ, seg_copy, circ_copy, grid, packed, call)
        return seg_copy, circ_copy, grid

    def _packed_call(self, seg: Any, circ: Any, grid: Any) -> tuple[Any, Any]:
        """``scan_ranges_packed``'s ``packed`` for this world and the compiled function
        to call it with (``_compiled_entry``)."""
        packed = pack_scan(seg, circ, self._settings, self._beam_cos, self._beam_sin)
        n = self._params.num_beams
        draws = np.zeros(n * (self._noise + self._dropout))
        args = (packed, 0.0, 0.0, 0.0, draws, np.empty(n), grid)
        return packed, _compiled_entry(scan_ranges_packed, args)

    def _take_row(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """A fresh ``(n,)`` row for one scan's ranges: writeable for the compiled call
        and the read-only view of it the scan keeps. Rows come ``_ROW_BLOCK`` at a time
        from one array, which spares every scan allocating its array and marking it
        read-only (together about as much as the rest of the wrapper); a scan's ranges
        then keep that block alive. ``list.pop`` hands a row to one thread only."""
        try:
            return self._rows.pop()
        except IndexError:
            block = np.empty((_ROW_BLOCK, self._params.num_beams))
            frozen = block.view()
            frozen.flags.writeable = False
            self._rows = list(zip(block, frozen, strict=True))
            return self._rows.pop()

    def sensor_pose(self, pose: Any) -> Pose:
        """World-frame pose of the sensor for a robot at ``pose`` (mount offset applied)."""
        p = as_pose(pose)
        q = self._params
        return Pose(*sensor_origin(p.x, p.y, p.yaw, q.mount_x_m, q.mount_y_m, q.mount_yaw_rad))

    def true_ranges(self, world: Any, pose: Any) -> npt.NDArray[np.float64]:
        """``(n,)`` distances in metres to the nearest hit per beam for a robot at
        ``pose``, ``inf`` where nothing is within ``range_max_m`` (no noise, no range_min)."""
        seg, circ, grid = self._world_arrays(world)
        o = self.sensor_pose(pose)
        q = self._params
        out = np.empty(q.num_beams)
        args = (o.x, o.y, o.yaw, q.angle_min_rad, q.angle_increment_rad, self._beam_cos,
                self._beam_sin, q.range_max_m, out)  # fmt: skip
        if grid is None:
            cast_ranges_dirs(seg, circ, *args)
        else:
            cast_ranges_grid(seg, circ, grid, *args)
        return out

    def _check_rng(self, rng: Any) -> None:
        if rng is None:
            raise ValueError(
                "this lidar is noisy (noise_sigma_m or dropout_prob > 0): pass an "
                "rng (np.random.Generator); noise never comes from a global source"
            )
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")

    def scan(
        self,
        world: Any,
        pose: Any,
        rng: np.random.Generator | None = None,
        stamp_s: float | None = None,
    ) -> LaserScan:
        """One scan of ``world`` from a robot at ``pose``.

        Args:
            world: a ``World`` (anything with ``segments`` (M, 4) and ``circles`` (K, 3)).
            pose: the robot's ``(x_m, y_m, yaw_rad)`` or an object with ``x, y, yaw``.
            rng: the only source of noise; required when ``noise_sigma_m`` or
                ``dropout_prob`` is non-zero, untouched otherwise. A noisy scan draws
                ``rng.standard_normal(n)`` (when ``noise_sigma_m > 0``) and then
                ``rng.random(n)`` (when ``dropout_prob > 0``).
            stamp_s: the scan's time stamp, seconds, or None.

        Returns:
            A ``LaserScan`` in the sensor frame with this lidar's beam layout and range
            limits, ranges as described in the module docstring.

        Raises:
            ValueError: for a noisy lidar without ``rng``, a bad pose or a bad world.
        """
        # ``_pose_xyz``'s first case, inline: the pose form of the simulation loop.
        if type(pose) is tuple and len(pose) == 3:
            x, y, yaw = pose
            if not (
                type(x) is float
                and type(y) is float
                and type(yaw) is float
                and (x - x) + (y - y) + (yaw - yaw) == 0.0
            ):
                x, y, yaw = _pose_xyz(pose)
        else:
            x, y, yaw = _pose_xyz(pose)
        last = self._world_copy
        if type(world) is World and world.segments is last[0] and world.circles is last[1]:
            packed, grid, call = last[5], last[4], last[6]  # the World scanned last: common
        else:
            seg, circ, grid = self._world_arrays(world)
            last = self._world_copy
            if last[2] is seg:
                packed, call = last[5], last[6]
            else:  # not a World: packed on every call, as it may change between them
                packed = pack_scan(seg, circ, self._settings, self._beam_cos, self._beam_sin)
                call = scan_ranges_packed
        draws = _NO_DRAWS
        if self._noisy:
            self._check_rng(rng)
            n = self._params.num_beams
            # numpy draws the variates (the stream numba's Generator reproduces on the
            # compiled path), so the compiled call takes plain arrays.
            if self._noise and self._dropout:
                draws = np.concatenate((rng.standard_normal(n), rng.random(n)))  # type: ignore[union-attr]
            elif self._noise:
                draws = rng.standard_normal(n)  # type: ignore[union-attr]
            else:
                draws = rng.random(n)  # type: ignore[union-attr]
        try:
            out, ranges = self._rows.pop()  # ``_take_row``, inline for the common case
        except IndexError:
            out, ranges = self._take_row()
        call(packed, x, y, yaw, draws, out, grid)
        if stamp_s is not None and not (type(stamp_s) is float and stamp_s - stamp_s == 0.0):
            # Another type or a bad value: LaserScan converts it or says what is wrong.
            return self._checked_scan(ranges, stamp_s)
        # The fields LaserScan checked once in __init__, with this scan's own.
        scan = _new_object(LaserScan)
        _set_attr(scan, "__dict__", {**self._scan_fields, "ranges_m": ranges, "stamp_s": stamp_s})
        return scan

    def _checked_scan(self, ranges: npt.NDArray[np.float64], stamp_s: Any) -> LaserScan:
        q = self._params
        return LaserScan(
            angle_min_rad=q.angle_min_rad,
            angle_increment_rad=q.angle_increment_rad,
            ranges_m=ranges,
            range_min_m=q.range_min_m,
            range_max_m=q.range_max_m,
            stamp_s=stamp_s,
        )

    def scan_many(
        self,
        world: Any,
        poses: Any,
        rng: np.random.Generator | None = None,
        *,
        out: npt.NDArray[np.float64] | None = None,
    ) -> npt.NDArray[np.float64]:
        """Scans of ``world`` from ``N`` robot poses at once: the ``(N, n)`` float64
        ranges, row ``i`` the ``ranges_m`` of ``scan(world, poses[i], rng)``.

        The contract: with the same generator state, ``scan_many(world, poses, rng)``
        returns bit for bit the rows of ``N`` successive ``scan`` calls and leaves
        ``rng`` in the same state (scan ``i`` draws its ``n`` standard normals and then
        its ``n`` uniforms after scan ``i - 1``'s). A noise-free lidar ignores ``rng``.

        Args:
            world: as for ``scan``.
            poses: ``(N, 3)`` robot poses ``x_m, y_m, yaw_rad`` (an array, or a sequence
                of ``(x, y, yaw)`` tuples or ``Pose`` s).
            rng: as for ``scan``.
            out: an ``(N, n)`` C-contiguous writeable float64 array to write the ranges
                into and return (a loop that scans again and again can reuse one, which
                spares it touching fresh memory each time); a new array by default.

        Raises:
            ValueError: for a noisy lidar without ``rng``, poses of another shape or
                non-finite, a bad world, or an ``out`` of another shape or kind.
        """
        rows = _pose_rows(poses)
        seg, circ, grid = self._world_arrays(world)
        count, n = rows.shape[0], self._params.num_beams
        noise, dropout = self._noise, self._dropout
        if noise or dropout:
            self._check_rng(rng)
        normals = np.empty((count, n if noise else 0))
        uniforms = np.empty((count, n if dropout else 0))
        if count and noise and dropout:
            # Interleaved per scan: one compiled loop (one Generator check per call).
            draw_scan_noise(rng, noise, dropout, normals, uniforms)
        elif count and noise:
            rng.standard_normal(out=normals)  # type: ignore[union-attr]
        elif count and dropout:
            rng.random(out=uniforms)  # type: ignore[union-attr]
        if out is None:
            out = np.empty((count, n))
        elif not (
            isinstance(out, np.ndarray)
            and out.shape == (count, n)
            and out.dtype == np.float64
            and out.flags.c_contiguous
            and out.flags.writeable
        ):
            raise ValueError(
                f"out must be a writeable C-contiguous float64 array of shape {(count, n)}"
            )
        args = (seg, circ, rows, self._settings, self._beam_cos, self._beam_sin, normals, uniforms)
        if grid is None:
            scan_ranges_many(*args, out)
        else:
            scan_ranges_many(*args, out, grid)
        return out

    def __repr__(self) -> str:
        return f"Lidar({self._params!r})"
