"""What the four baselines share: the wall-side view of a scan, sector reads, a side-wall
line fit, parameter checks and the same-scan cache.

**Canonical frame.** Every baseline computes as if it followed a *right* wall: robot
frame (REP 103, x forward, y left), wall-side angles negative. The mirror is ``-side_sign``
(``wallfollow.side``: ``+1`` for a right wall, ``-1`` for a left one); a canonical angle
``a`` is the scan angle ``mirror * a`` and a canonical yaw rate ``w`` is the command's
``mirror * w``. Following a left wall is then an exact mirror image of following a right
one.

**Ranges (REP 117).** ``wall_side_ranges`` turns the raw ranges into what the baselines
read, shape ``(n,)`` metres:

* a measurement ``r`` in ``[range_min, range_max]`` -> ``min(r, cap)``;
* ``+inf`` (no return) -> ``cap``, i.e. "free at least as far as I care";
* ``-inf`` (too close to measure) -> ``range_min_m``: something is touching-close;
* ``NaN`` or a finite value outside ``[range_min, range_max]`` -> ``NaN`` (unknown).

Sector reads skip unknown beams; a sector with no known beam reads ``NaN`` and each
caller picks the conservative reading for its use (a front that is unknown is treated
as blocked, so an error reading never makes a robot faster).

**Same source, two paths.** Each baseline's step is a kernel: pure functions in the
numba ``njit`` subset over the wall-side view, per-layout beam tables (index, cos and
sin arrays of the sectors it reads, built once per lidar layout), a packed parameter
vector (``P_*``), a float state vector (``S_*``) and an ``out`` vector (``O_*``). The
controllers call the kernels as plain Python; the compiled episode
(``wallfollow.runs.compiled``) compiles the same source with ``compile_kernel``.
"""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Callable, Mapping, MutableSequence, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from ..._checks import in_range, real_number, unknown_key
from ...errors import ConfigError
from ...scan import LaserScan
from ...side import check_side, side_sign
from ..dvw_core import limit_turn_rate
from ..protocol import Command

__all__ = [
    "AXLE_RANGE_M",
    "CONTROL_PERIOD_RANGE_S",
    "KERNEL",
    "FloatBuf",
    "FloatSeq",
    "IntSeq",
    "MAX_PARAM_VALUE",
    "OUT_SIZE",
    "O_D_FRONT",
    "O_MODE",
    "O_V",
    "O_W",
    "P_CAP",
    "P_COMMON",
    "P_D_WALL",
    "P_MIRROR",
    "P_PERIOD",
    "P_V_MAX",
    "P_W_LAW",
    "P_W_LIMIT",
    "S_COMMON",
    "S_LAST_STAMP",
    "BaselineParams",
    "CachedController",
    "block_sum",
    "canonical_angles",
    "check_fraction",
    "check_less",
    "check_positive",
    "compile_kernel",
    "finish_command",
    "fit_side_wall",
    "front_clearance",
    "larger",
    "nearest_known",
    "pairwise_sum",
    "sector_indices",
    "sector_min",
    "sector_trig",
    "smaller",
    "step_time",
    "wall_side_ranges",
    "wall_side_view",
    "window_indices",
]

#: What the kernels index: numpy arrays on the compiled path, lists in the controllers.
FloatSeq = Sequence[float]
IntSeq = Sequence[int]
FloatBuf = MutableSequence[float]


# ---------------------------------------------------------------------- parameter checks
#: The largest value of any baseline parameter (a gain, a distance in metres, a speed,
#: a yaw rate, an angle): every product of two of them stays far inside float64, so
#: every accepted parameter set gives finite commands.
MAX_PARAM_VALUE = 1000.0
#: The wheel separation's range, metres: ``w`` is divided by it for the wheel speeds.
AXLE_RANGE_M = (0.05, 5.0)
#: The step time's range when scans carry no stamps, seconds.
CONTROL_PERIOD_RANGE_S = (1e-3, 10.0)


def check_positive(obj: Any, *names: str, allow_zero: bool = False) -> None:
    """Coerce each named field of a frozen dataclass to float and require it ``> 0``
    (``>= 0`` with ``allow_zero``) and ``<= MAX_PARAM_VALUE``; raise
    ``ConfigError(field=name)`` otherwise."""
    for name in names:
        value = real_number(getattr(obj, name), name)
        if value < 0.0 or (value == 0.0 and not allow_zero):
            raise ConfigError(f"must be {'>= 0' if allow_zero else '> 0'}, got {value}", field=name)
        if value > MAX_PARAM_VALUE:
            raise ConfigError(f"must be <= {MAX_PARAM_VALUE:g}, got {value:g}", field=name)
        object.__setattr__(obj, name, value)


def check_fraction(obj: Any, *names: str) -> None:
    """Coerce each named field to float and require it in ``(0, 1]``."""
    for name in names:
        value = real_number(getattr(obj, name), name)
        if not 0.0 < value <= 1.0:
            raise ConfigError(f"must be in (0, 1], got {value}", field=name)
        object.__setattr__(obj, name, value)


def check_less(obj: Any, low: str, high: str) -> None:
    """Require ``obj.low < obj.high`` (a hysteresis band or a range of thresholds)."""
    if not getattr(obj, low) < getattr(obj, high):
        raise ConfigError(
            f"must be > {low} ({getattr(obj, low)}), got {getattr(obj, high)}", field=high
        )


_P = TypeVar("_P", bound="BaselineParams")


@dataclass(frozen=True)
class BaselineParams:
    """What every baseline's parameters start with (subclasses add their gains).

    Attributes:
        side: ``"right"`` or ``"left"``, the wall to follow.
        v_max_mps: top forward speed, m/s.
        axle_m: wheel separation, metres (for the wheel speeds of each command), within
            ``AXLE_RANGE_M``.
        d_wall_m: distance to keep from the wall, metres.
        range_cap_m: no-return and longer ranges read as this, metres (the paper's 5 m).
        control_period_s: step time when scans carry no stamps, seconds, within
            ``CONTROL_PERIOD_RANGE_S``.
        w_max_radps: the drive's turn-rate limit, rad/s (> 0; ``inf`` or None: none). A
            faster command is scaled, v with w, so its arc is kept
            (``dvw_core.limit_turn_rate``, as for DVW); the law's own yaw-rate bound
            (``law_w_max_radps``) is a gain of the law, this one is the robot's.

    Every finite number of every baseline is also at most ``MAX_PARAM_VALUE``.

    Raises:
        ConfigError: naming the field for a value out of range.
    """

    side: str = "right"
    v_max_mps: float = 1.0
    axle_m: float = 0.3
    d_wall_m: float = 0.8
    range_cap_m: float = 5.0
    control_period_s: float = 0.1
    w_max_radps: float = math.inf

    def __post_init__(self) -> None:
        check_side(self.side)
        check_positive(self, "v_max_mps", "axle_m", "d_wall_m", "range_cap_m", "control_period_s")
        w_max = math.inf if self.w_max_radps is None else real_number(self.w_max_radps, "w_max_radps", allow_inf=True)
        if not w_max > 0.0:
            raise ConfigError(f"must be > 0, got {w_max}", field="w_max_radps")
        if math.isfinite(w_max) and w_max > MAX_PARAM_VALUE:
            raise ConfigError(f"must be <= {MAX_PARAM_VALUE:g} or inf, got {w_max:g}", field="w_max_radps")
        object.__setattr__(self, "w_max_radps", w_max)
        in_range(self.axle_m, "axle_m", *AXLE_RANGE_M, unit=" m")
        in_range(self.control_period_s, "control_period_s", *CONTROL_PERIOD_RANGE_S, unit=" s")

    def common_vector(self, law_w_max_radps: float) -> list[float]:
        """The first ``P_COMMON`` entries of a baseline's packed parameters
        (``to_vector()``), with the law's yaw-rate bound ``law_w_max_radps``."""
        vec = [0.0] * P_COMMON
        vec[P_MIRROR] = -side_sign(self.side)
        vec[P_CAP] = self.range_cap_m
        vec[P_V_MAX] = self.v_max_mps
        vec[P_W_LAW] = law_w_max_radps
        vec[P_W_LIMIT] = self.w_max_radps
        vec[P_PERIOD] = self.control_period_s
        vec[P_D_WALL] = self.d_wall_m
        return vec

    @classmethod
    def valid_keys(cls) -> tuple[str, ...]:
        """The keys ``from_dict`` accepts: the fields, and ``*_deg`` for each ``*_rad``."""
        names = [f.name for f in dataclasses.fields(cls)]
        return (*names, *(n[: -len("_rad")] + "_deg" for n in names if n.endswith("_rad")))

    @classmethod
    def from_dict(cls: type[_P], mapping: Mapping[str, Any], source: str | None = None) -> _P:
        """Build parameters from a mapping of field names (e.g. a parsed YAML file);
        missing keys take the defaults. An angle may be given in degrees as ``*_deg``
        instead of its ``*_rad`` field (not both).

        Raises:
            ConfigError: ``source`` = the given source, ``field`` = the offending key,
                for an unknown key (the message lists the valid ones), both spellings
                of one angle, or a bad value.
        """
        if not isinstance(mapping, Mapping):
            raise ConfigError(f"expected a mapping of parameters, got {type(mapping).__name__}", source=source)
        valid = cls.valid_keys()
        kwargs: dict[str, Any] = {}
        for key, value in mapping.items():
            if not isinstance(key, str) or key not in valid:
                raise ConfigError(unknown_key(key, valid), source=source, field=str(key))
            if key.endswith("_deg"):
                rad_key = key[: -len("_deg")] + "_rad"
                if rad_key in mapping:
                    raise ConfigError(f"give either {key} or {rad_key}, not both", source=source, field=key)
                try:
                    kwargs[rad_key] = math.radians(real_number(value, key))
                except ConfigError as err:
                    raise ConfigError(err.message, source=source, field=key) from None
            else:
                kwargs[key] = value
        try:
            return cls(**kwargs)
        except ConfigError as err:
            field = err.field
            if field and field.endswith("_rad") and field[: -len("_rad")] + "_deg" in mapping:
                field = field[: -len("_rad")] + "_deg"  # report the key the user wrote
            raise ConfigError(err.message, source=source, field=field) from None


# ---------------------------------------------------------------------- packed layouts
#: Every baseline's packed parameters (``to_vector``) start with these; its own follow
#: from ``P_COMMON``.
P_MIRROR = 0  # +1.0 right wall, -1.0 left: canonical yaw rate -> command
P_CAP = 1  # range_cap_m
P_V_MAX = 2  # v_max_mps
P_W_LAW = 3  # the law's yaw-rate bound, rad/s
P_W_LIMIT = 4  # the drive's turn-rate limit w_max_radps (inf: none)
P_PERIOD = 5  # control_period_s, the step time of unstamped scans
P_D_WALL = 6  # d_wall_m
P_COMMON = 7
#: Every baseline's state starts with the stamp of the last scan (NaN: none, or an
#: unstamped one); its own follow from ``S_COMMON``.
S_LAST_STAMP = 0
S_COMMON = 1
#: What a step writes: the command and its diagnostics.
O_V = 0  # forward speed, m/s
O_W = 1  # yaw rate of the command (mirrored back to the followed side), rad/s
O_MODE = 2  # index into the controller's ``mode_names``
O_D_FRONT = 3  # the free distance ahead the law used, metres
OUT_SIZE = 4


# ---------------------------------------------------------------------- the scan, wall side
def canonical_angles(angle_min_rad: float, angle_increment_rad: float, num_beams: int, mirror: float) -> npt.NDArray[np.float64]:
    """Shape ``(n,)`` canonical beam angles in ``[-pi, pi)`` (times ``mirror``) of a scan
    with this layout."""
    raw = angle_min_rad + angle_increment_rad * np.arange(num_beams)
    return mirror * ((raw + math.pi) % (2.0 * math.pi) - math.pi)


def sector_indices(angles_rad: npt.NDArray[np.float64], lo_rad: float, hi_rad: float) -> npt.NDArray[np.int64]:
    """Indices of the beams with canonical angle in ``[lo_rad, hi_rad]``, in beam order."""
    return np.flatnonzero((angles_rad >= lo_rad) & (angles_rad <= hi_rad)).astype(np.int64)


def window_indices(angles_rad: npt.NDArray[np.float64], centre_rad: float, half_width_rad: float) -> npt.NDArray[np.int64]:
    """Indices of the beams within ``half_width_rad`` of ``centre_rad`` (angles wrap),
    nearest first."""
    d = np.abs((angles_rad - centre_rad + math.pi) % (2.0 * math.pi) - math.pi)
    inside = np.flatnonzero(d <= half_width_rad + 1e-9)
    return inside[np.argsort(d[inside], kind="stable")].astype(np.int64)


def sector_trig(
    angles_rad: npt.NDArray[np.float64], lo_rad: float, hi_rad: float
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``sector_indices`` and the cos and sin of those beams' canonical angles."""
    idx = sector_indices(angles_rad, lo_rad, hi_rad)
    return idx, np.cos(angles_rad)[idx], np.sin(angles_rad)[idx]


def wall_side_ranges(scan: LaserScan, cap_m: float) -> npt.NDArray[np.float64]:
    """The REP 117 mapping of the module docstring, shape ``(n,)`` metres (``numpy``,
    for the Python controllers; ``wall_side_view`` is the same map as a loop)."""
    r = scan.ranges_m
    valid = scan.valid_mask()
    out = np.where(valid, np.minimum(r, cap_m), np.nan)
    out[r == np.inf] = cap_m
    out[r == -np.inf] = scan.range_min_m
    return out


# ---------------------------------------------------------------------- kernel functions
# Pure functions in the numba ``njit`` subset (floats, ints, flat sequences: numpy arrays
# on the compiled path, lists in the Python controllers), so the compiled episode
# (``wallfollow.runs.compiled``) and the controllers run the same source.
def smaller(a: float, b: float) -> float:
    """Python's ``min(a, b)``: ``a`` unless ``b < a`` (so signed zeros and NaN come out
    as they do in Python)."""
    return b if b < a else a


def larger(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b > a``."""
    return b if b > a else a


def block_sum(values: FloatSeq, start: int, n: int) -> float:
    """numpy's sum of a block of at most 128 values: in order below 8 values, else with 8
    accumulators combined pairwise and the remainder added in order."""
    if n < 8:
        res = 0.0
        for i in range(start, start + n):
            res += values[i]
        return res
    r0 = values[start]
    r1 = values[start + 1]
    r2 = values[start + 2]
    r3 = values[start + 3]
    r4 = values[start + 4]
    r5 = values[start + 5]
    r6 = values[start + 6]
    r7 = values[start + 7]
    i = 8
    while i < n - n % 8:
        r0 += values[start + i]
        r1 += values[start + i + 1]
        r2 += values[start + i + 2]
        r3 += values[start + i + 3]
        r4 += values[start + i + 4]
        r5 += values[start + i + 5]
        r6 += values[start + i + 6]
        r7 += values[start + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += values[start + i]
        i += 1
    return res


def pairwise_sum(values: FloatSeq, start: int, n: int) -> float:
    """``sum(values[start:start + n])`` added in numpy's order (halves, rounded to a
    multiple of 8, down to blocks of at most 128: ``block_sum``), so that a sum that
    nearly cancels comes out as ``numpy.sum`` gives it (a mean's sign, the centroid of a
    symmetric set). The halving runs on an explicit stack (numba cannot cache a
    function that calls a recursive one)."""
    # Frames: start, length, phase (0 new, 1 left half pending, 2 right half pending),
    # the left half's sum. 40 levels halve any length that fits in memory.
    f_start = [0] * 40
    f_n = [0] * 40
    f_phase = [0] * 40
    f_left = [0.0] * 40
    top = 0
    f_start[0] = start
    f_n[0] = n
    ret = 0.0
    returning = False
    while True:
        if returning:
            if top < 0:
                return ret
            if f_phase[top] == 1:
                f_left[top] = ret
                f_phase[top] = 2
                half = f_n[top] // 2
                half -= half % 8
                f_start[top + 1] = f_start[top] + half
                f_n[top + 1] = f_n[top] - half
                f_phase[top + 1] = 0
                top += 1
                returning = False
            else:
                ret = f_left[top] + ret
                top -= 1
            continue
        m = f_n[top]
        if m <= 128:
            ret = block_sum(values, f_start[top], m)
            top -= 1
            returning = True
        else:
            f_phase[top] = 1
            half = m // 2
            half -= half % 8
            f_start[top + 1] = f_start[top]
            f_n[top + 1] = half
            f_phase[top + 1] = 0
            top += 1


def wall_side_view(ranges: FloatSeq, range_min_m: float, range_max_m: float, cap_m: float, view: FloatBuf) -> None:
    """``wall_side_ranges`` of ``ranges`` into ``view`` (the same map, beam by beam)."""
    for i in range(len(ranges)):
        r = ranges[i]
        if r == math.inf:
            view[i] = cap_m
        elif r == -math.inf:
            view[i] = range_min_m
        elif range_min_m <= r <= range_max_m:
            view[i] = r if r < cap_m else cap_m
        else:
            view[i] = math.nan


def sector_min(view: FloatSeq, idx: IntSeq) -> float:
    """Smallest known range of the beams ``idx`` (``sector_indices``), metres; ``NaN``
    when none of them is known (or there is none)."""
    best = math.nan
    for k in range(len(idx)):
        r = view[idx[k]]
        if r == r and not best <= r:  # the first known range, then any smaller one
            best = r
    return best


def nearest_known(view: FloatSeq, idx: IntSeq) -> float:
    """The range of the first known beam of ``idx`` (``window_indices``: nearest the
    window's centre first), metres, or ``NaN``: the beam at that angle, or a neighbour
    when it has dropped out."""
    for k in range(len(idx)):
        r = view[idx[k]]
        if r == r:
            return r
    return math.nan


def front_clearance(view: FloatSeq, idx: IntSeq, cos: FloatSeq, sin: FloatSeq, half_width_m: float, cap_m: float) -> float:
    """Free distance straight ahead, metres: the smallest ``x = r cos a`` of the known
    beams ahead (``idx``, ``cos``, ``sin``: ``sector_trig`` of ``|a| < 90 deg``) whose
    endpoint lies in the lane ``|y| <= half_width_m`` the robot sweeps when driving
    straight. ``cap_m`` when nothing nearer than the cap is in the lane, ``0`` when
    every beam ahead is unknown (an unknown front counts as blocked)."""
    known = False
    in_lane = False
    best = 0.0
    for k in range(len(idx)):
        r = view[idx[k]]
        if r != r:
            continue
        known = True
        # Capped beams are free as far as we look.
        if abs(r * sin[k]) <= half_width_m and r < cap_m:
            x = r * cos[k]
            if not in_lane or x < best:
                best = x
            in_lane = True
    if not known:
        return 0.0
    return best if in_lane else cap_m


def fit_side_wall(
    view: FloatSeq, idx: IntSeq, cos: FloatSeq, sin: FloatSeq, max_range_m: float, min_points: int
) -> tuple[bool, float, float, int, float]:
    """Total-least-squares line through the known points of the beams ``idx`` (with
    ``cos``, ``sin``: ``sector_trig``) with range below ``max_range_m`` (orthogonal
    regression, so a wall at any angle to the heading fits as well as a parallel one);
    callers pass ``min(max range, cap)``, so capped beams (no return) are not wall.

    Returns:
        ``(ok, distance_m, angle_rad, num_points, residual_m)``: ``ok`` is False (and the
        rest NaN / 0) with fewer than ``max(min_points, 2)`` points. ``distance_m`` is
        the robot's perpendicular distance to the line, ``angle_rad`` the line's
        direction relative to the heading in ``(-pi/2, pi/2]``, positive when the wall
        closes in ahead (the robot heads into a right wall and must turn left), like
        ``VirtualWall.angle_rad``; ``residual_m`` the RMS perpendicular distance.
    """
    n = 0
    sx = 0.0
    sy = 0.0
    sxx_raw = 0.0
    syy_raw = 0.0
    sxy_raw = 0.0
    for k in range(len(idx)):
        r = view[idx[k]]
        if r < max_range_m:  # False for unknown beams
            x = r * cos[k]
            y = r * sin[k]
            n += 1
            sx += x
            sy += y
            sxx_raw += x * x
            syy_raw += y * y
            sxy_raw += x * y
    if n < min_points or n < 2:
        return False, math.nan, math.nan, n, math.nan
    # Centred second moments from raw sums (ranges are metres, so no cancellation worth
    # a second pass of centring first).
    mx = sx / n
    my = sy / n
    sxx = larger(sxx_raw - sx * mx, 0.0)
    syy = larger(syy_raw - sy * my, 0.0)
    sxy = sxy_raw - sx * my
    # The principal axis of the points, in (-pi/2, pi/2]: with the wall on the right a
    # line rising ahead closes in on the robot, hence the VirtualWall sign convention.
    direction = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
    distance = abs(math.cos(direction) * my - math.sin(direction) * mx)
    # The scatter matrix's smaller eigenvalue is the sum of squared perpendicular residuals.
    half_trace = 0.5 * (sxx + syy)
    lam_min = larger(half_trace - math.hypot(0.5 * (sxx - syy), sxy), 0.0)
    return True, distance, direction, n, math.sqrt(lam_min / n)


def step_time(stamp_s: float, state: FloatBuf, period_s: float) -> float:
    """The step time of a new scan stamped ``stamp_s`` (NaN: unstamped), seconds: the
    time since the last scan's stamp when both have one and it grew, else ``period_s``;
    remembers the stamp in ``state``."""
    last = state[S_LAST_STAMP]
    state[S_LAST_STAMP] = stamp_s
    if stamp_s > last:  # False when either is NaN
        return stamp_s - last
    return period_s


def finish_command(v: float, w: float, mode: int, d_front_m: float, params: FloatSeq, out: FloatBuf) -> None:
    """Write a law's canonical ``(v, w)`` into ``out``: within ``0 <= v <= v_max`` and
    ``|w| <= `` the law's bound (the laws are finite by construction; the clamps make
    the contract explicit whatever a future edit does), through the drive's turn-rate
    limit (``limit_turn_rate``), ``w`` mirrored to the followed side."""
    v = smaller(larger(v, 0.0), params[P_V_MAX]) if math.isfinite(v) else 0.0
    w_law = params[P_W_LAW]
    w = smaller(larger(w, -w_law), w_law) if math.isfinite(w) else 0.0
    v, w = limit_turn_rate(v, w, params[P_W_LIMIT])
    out[O_V] = v
    out[O_W] = params[P_MIRROR] * w
    out[O_MODE] = mode
    out[O_D_FRONT] = d_front_m


#: The kernel functions above, callees before callers.
KERNEL = ("smaller", "larger", "block_sum", "pairwise_sum", "wall_side_view", "sector_min", "nearest_known", "front_clearance",
          "fit_side_wall", "step_time", "finish_command")  # fmt: skip


def compile_kernel(jit: Callable[[Callable[..., Any]], Any], module_globals: dict[str, Any], names: Sequence[str]) -> types.SimpleNamespace:
    """Compile kernel functions with ``jit`` (e.g. ``numba.njit``) from their source.

    Like ``dvw_core.compile_core``: each function named in ``names`` (callees before
    callers) is cloned from ``module_globals`` (a baseline module's ``globals()``) into
    a namespace in which every kernel name, this module's ``KERNEL`` and
    ``limit_turn_rate`` included, refers to its compiled version, so compiled callers
    call compiled callees; the modules' own functions stay plain Python.

    Returns:
        A namespace with one attribute per compiled function (``KERNEL``'s and ``names``).
    """
    compiled: dict[str, Any] = {"limit_turn_rate": jit(limit_turn_rate)}
    for source, kernel in ((globals(), KERNEL), (module_globals, names)):
        namespace = {**source, **compiled}
        for name in kernel:
            if name in compiled:
                continue
            original = source[name]
            clone = types.FunctionType(
                original.__code__, namespace, original.__name__, original.__defaults__, original.__closure__
            )
            clone.__qualname__ = original.__qualname__
            clone.__module__ = original.__module__
            clone.__doc__ = original.__doc__
            compiled[name] = namespace[name] = jit(clone)
    return types.SimpleNamespace(**compiled)


# ---------------------------------------------------------------------- the controller base
def _as_lists(tables: Any) -> Any:
    """``tables`` (arrays, tuples of them) as lists, which plain Python indexes faster."""
    if isinstance(tables, tuple):
        return tuple(_as_lists(t) for t in tables)
    return tables.tolist()


class CachedController:
    """Base of the baselines: the wall-side view, the same-scan cache, the step time.

    A subclass sets ``mode_names`` and ``kernel`` (its module's step function as a
    ``staticmethod``, called
    as ``kernel(view, stamp_s, tables, params, state, out)`` on the wall-side view of a
    new scan; it writes ``out`` through ``finish_command``) and implements
    ``kernel_tables`` (the per-layout beam tables its kernel reads) and, where its law has
    state, ``initial_state``; ``params`` is its parameters (``to_vector()`` packs them). The compiled episode calls the same kernel
    with the same tables, vector and state (``wallfollow.runs.compiled``).

    ``compute_command`` returns the previous command unchanged when it is given the very
    scan it saw last (a lidar slower than the control loop), so derivative terms and
    state machines advance once per *new* scan.
    """

    mode_names: tuple[str, ...] = ()
    kernel: Callable[..., None]
    #: The length of the kernel's ``out`` vector.
    out_size: int = OUT_SIZE
    params: Any

    def __init__(self, params: Any) -> None:
        self.params = params
        self._mirror = -side_sign(params.side)  # canonical = right wall
        self._pvec = self.params.to_vector().tolist()
        self._state = self.initial_state().tolist()
        self._out = [0.0] * self.out_size
        self._key: tuple[float, float, int] | None = None
        self._tables: tuple[list[Any], ...] = ()
        self._last_scan: LaserScan | None = None
        self._last_cmd: Command | None = None

    def reset(self) -> None:
        """Forget the cached scan and command and the law's state."""
        self._state = self.initial_state().tolist()
        self._last_scan = None
        self._last_cmd = None

    def initial_state(self) -> npt.NDArray[np.float64]:
        """The kernel's state after a reset (no scan seen yet)."""
        state = np.zeros(S_COMMON)
        state[S_LAST_STAMP] = math.nan
        return state

    def kernel_tables(self, angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> tuple[npt.NDArray[Any], ...]:
        """The beam tables the kernel reads for scans with this layout."""
        raise NotImplementedError

    def canonical_angles(self, angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> npt.NDArray[np.float64]:
        """``canonical_angles`` of this layout for the followed side."""
        return canonical_angles(angle_min_rad, angle_increment_rad, num_beams, self._mirror)

    def compute_command(self, scan: LaserScan) -> Command:
        if scan is self._last_scan and self._last_cmd is not None:
            return self._last_cmd
        key = scan.metadata_key
        if key != self._key:
            self._tables = _as_lists(self.kernel_tables(*key))
            self._key = key
        stamp = math.nan if scan.stamp_s is None else scan.stamp_s
        out = self._out
        self.kernel(
            wall_side_ranges(scan, self.params.range_cap_m).tolist(), stamp, self._tables, self._pvec,
            self._state, out,
        )  # fmt: skip
        cmd = Command.from_v_w(
            out[O_V], out[O_W], self.params.axle_m, self.mode_names[int(out[O_MODE])], d_front_m=out[O_D_FRONT]
        )
        self._last_scan, self._last_cmd = scan, cmd
        return cmd
