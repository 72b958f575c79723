"""The strategies ``DVWPlusController`` composes: the paper's choices and better ones.

A DVW control step has four places where the paper made one fixed choice. Each is a
strategy kind here, with one small interface the composed step calls; every variant is
a frozen dataclass (its numbers, validated once) that implements it:

* **fit** (the virtual wall, eqs. 4-7), ``FitStrategy.fit(xs, ys, side) -> LineFit``:
  ``LeastSquaresFit`` (the paper's ordinary least squares ``y = a x + b``) or
  ``TotalLeastSquaresFit`` (orthogonal distances, so a wall ahead gives ``theta ->
  +-90 deg`` instead of a blown-up slope, with optional Huber weights so one stray point
  from an obstacle or a door edge cannot tilt the wall).
* **speed** (eq. 8), ``SpeedStrategy.bind(params, dt_s) -> SpeedLaw``: ``PaperSpeed``
  (eq. 8 on the mean ``r cos(theta)`` of three front beams, and the one-beam stop) or
  ``ClearanceSpeed`` (the free distance inside the corridor the body sweeps ahead, a
  time-to-collision and a stopping-distance limit, a lateral-acceleration limit on the
  commanded turn, and an acceleration limit the controller knows about; while the
  corridor is blocked, a latched minimum turn away from the blocker).
* **derivative** (the D terms of eq. 12), ``DerivativeStrategy.bind(params, dt_s) ->
  DerivativeLaw``: ``StepDifference`` (the paper's change per control step) or
  ``FilteredRate`` (a low-pass filtered rate per second between distinct scans, so the
  behaviour does not change with the control or scan rate).
* **lost wall** (no usable fit), ``LostWallStrategy.bind(params, dt_s) -> LostWallLaw``:
  ``HoldThenSearch`` (the paper controller's fallback: hold the last wall for
  ``hold_steps`` calls, then a slow arc; ``DVWParams`` holds its numbers) or
  ``ArcRecovery`` (hold for a time, then an arc of a given radius toward the wall side,
  after a timeout one revolution in place, then the documented final behaviour: approach
  the nearest return until wall points are valid again).

A fit is stateless. The other three kinds keep memory between calls (the previous fit,
the last speed, a timer), so the frozen strategy binds to one controller: ``bind``
returns a fresh law object, owned by that controller, with ``reset`` for a new episode.
The numbers behind each law are pure functions below their strategy (``ols_fit``,
``tls_fit``, ``clearance_speed``, ``corridor_clearance``, ``blocked_turn``,
``filtered_rate``, ``arc_recovery``, ``approach_turn``), so they are tested on their own.

``Strategies`` bundles one of each. ``PAPER`` is the paper (composed, it computes the
commands of ``DVWController`` bit for bit); ``DVW_PLUS`` is the ``dvw-plus`` preset.
Frames: robot frame REP 103 (x forward, y left); points are given for the followed side
as measured (a left wall's points have y > 0); ``side`` is ``s = -1`` for a right wall,
``+1`` for a left wall, as in ``dvw_core`` and ``wallfollow.side``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any, NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ..errors import ConfigError
from ..scan import LaserScan
from . import dvw_core
from .dvw_params import DVWParams, beam_tables

__all__ = [
    "DVW_PLUS",
    "PAPER",
    "PRESETS",
    "ArcRecovery",
    "ClearanceSpeed",
    "DerivativeLaw",
    "DerivativeStrategy",
    "FilteredRate",
    "FitStrategy",
    "HoldThenSearch",
    "LeastSquaresFit",
    "LineFit",
    "LostWallCommand",
    "LostWallLaw",
    "LostWallStrategy",
    "PaperSpeed",
    "SpeedLaw",
    "SpeedStrategy",
    "StepDifference",
    "Strategies",
    "TotalLeastSquaresFit",
    "approach_turn",
    "arc_recovery",
    "blocked_turn",
    "clearance_speed",
    "cone_beams",
    "corridor_clearance",
    "filtered_rate",
    "huber_weights",
    "nearest_bearing",
    "ols_fit",
    "tls_fit",
]


def _check(owner: str, name: str, value: Any, *, low: float, strict: bool = True, integer: bool = False) -> None:
    bad_type = isinstance(value, bool) or not isinstance(value, (int, float))
    if integer and not bad_type and not float(value).is_integer():
        bad_type = True
    if bad_type or not math.isfinite(value) or (value <= low if strict else value < low):
        rel = ">" if strict else ">="
        kind = "an integer" if integer else "a finite number"
        raise ConfigError(f"must be {kind} {rel} {low:g}, got {value!r}", field=f"{owner}.{name}")


# ====================================================================== line fits
@dataclass(frozen=True)
class LineFit:
    """A fitted virtual wall in the robot frame.

    Attributes:
        ok: False when no line could be fitted (then every number is NaN).
        slope: ``a`` of ``y = a x + b`` (``tan(theta)``; +-1e9 for a wall dead ahead).
        intercept_m: ``b``, metres (NaN for a wall dead ahead).
        distance_m: ``d``, the axle centre's perpendicular distance to the line, m.
        angle_rad: ``theta``, the line's direction relative to the heading, in
            ``[-pi/2, pi/2]``, positive when the wall turns left ahead.
        residual_m: weighted RMS perpendicular distance of the points to the line, m.
    """

    ok: bool
    slope: float
    intercept_m: float
    distance_m: float
    angle_rad: float
    residual_m: float


_NO_FIT = LineFit(False, math.nan, math.nan, math.nan, math.nan, math.nan)
_SLOPE_CAP = 1e9


def ols_fit(xs: Sequence[float], ys: Sequence[float]) -> LineFit:
    """The paper's ordinary least squares ``y = a x + b`` (eqs. 4, 5, 7), centred form.

    Same arithmetic as ``dvw_core.fit_line`` / ``line_distance_angle`` /
    ``fit_residual``; not ok for fewer than 2 points or all x equal.
    """
    n = len(xs)
    flat: list[float] = []
    for x, y in zip(xs, ys, strict=True):
        flat.append(x)
        flat.append(y)
    a, b, ok = dvw_core.fit_line(flat, 0, n)
    if not ok:
        return _NO_FIT
    d, theta = dvw_core.line_distance_angle(a, b)
    return LineFit(True, a, b, d, theta, dvw_core.fit_residual(flat, 0, n, a, b))


def tls_fit(xs: Sequence[float], ys: Sequence[float], weights: Sequence[float] | None, side: float) -> LineFit:
    """Weighted orthogonal (total) least squares line through the points.

    Minimises ``sum w_i (n . p_i - c)^2`` over unit normals ``n``: the line passes
    through the weighted centroid along the principal axis of the weighted scatter
    matrix (closed form for 2x2). Unlike eq. (5) it has no singular direction: a wall
    straight ahead gives ``theta = +-pi/2``. The sign of a vertical line is ambiguous,
    so it is taken to turn away from the wall side (``theta = -side * pi/2``: +90 deg,
    a left turn, for a right wall), the way the paper's fit tilts at a wall ahead.

    Args:
        xs, ys: shape ``(n,)`` robot-frame points, metres.
        weights: shape ``(n,)`` non-negative weights, or None for all 1.
        side: ``-1.0`` right wall, ``+1.0`` left wall.

    Returns:
        A ``LineFit``; not ok for fewer than 2 points (of positive weight) or when all
        points coincide.
    """
    n = len(xs)
    if n < 2:
        return _NO_FIT
    sw = sx = sy = 0.0
    count = 0
    for i in range(n):
        w = 1.0 if weights is None else weights[i]
        if w > 0.0:
            count += 1
            sw += w
            sx += w * xs[i]
            sy += w * ys[i]
    if count < 2 or not sw > 0.0:
        return _NO_FIT
    mx = sx / sw
    my = sy / sw
    sxx = syy = sxy = 0.0
    for i in range(n):
        w = 1.0 if weights is None else weights[i]
        dx = xs[i] - mx
        dy = ys[i] - my
        sxx += w * dx * dx
        syy += w * dy * dy
        sxy += w * dx * dy
    if not (sxx + syy) > 1e-18:
        return _NO_FIT
    # Direction of the principal axis: angle phi with tan(2 phi) = 2 sxy / (sxx - syy).
    phi = 0.5 * math.atan2(2.0 * sxy, sxx - syy)
    ux = math.cos(phi)
    uy = math.sin(phi)
    if ux < 0.0 or (ux == 0.0 and uy < 0.0):
        ux, uy = -ux, -uy
    if ux < 1e-12:
        theta = -side * 0.5 * math.pi
        slope = -side * _SLOPE_CAP
        intercept = math.nan
    else:
        theta = math.atan2(uy, ux)
        slope = uy / ux
        intercept = my - slope * mx
    # Unit normal (-uy, ux); the origin's distance to the line through the centroid.
    c = -uy * mx + ux * my
    dist = abs(c)
    s = 0.0
    for i in range(n):
        w = 1.0 if weights is None else weights[i]
        e = -uy * xs[i] + ux * ys[i] - c
        s += w * e * e
    return LineFit(True, slope, intercept, dist, theta, math.sqrt(s / sw))


def huber_weights(xs: Sequence[float], ys: Sequence[float], fit: LineFit, delta_m: float) -> list[float]:
    """Huber IRLS weights: 1 within ``delta_m`` of the line, ``delta / |r|`` beyond.

    ``r`` is the perpendicular distance of each point to ``fit`` (metres).
    """
    theta = fit.angle_rad
    ux = math.cos(theta)
    uy = math.sin(theta)
    # A point on the line: the foot of the perpendicular from the origin.
    if ux > 1e-12 and math.isfinite(fit.intercept_m):
        px, py = 0.0, fit.intercept_m
    else:  # dead ahead: x = const, found from the points' weighted mean below
        px = sum(xs) / len(xs)
        py = 0.0
    out: list[float] = []
    for x, y in zip(xs, ys, strict=True):
        r = abs(-uy * (x - px) + ux * (y - py))
        out.append(1.0 if r <= delta_m else delta_m / r)
    return out


class FitStrategy(Protocol):
    """The fit kind: the virtual wall through this scan's wall points (stateless)."""

    def fit(self, xs: Sequence[float], ys: Sequence[float], side: float) -> LineFit:
        """The line through the points (shape ``(n,)`` each, robot frame, metres);
        ``side`` is -1.0 for a right wall, +1.0 for a left; ``ok`` False for none."""
        ...


@dataclass(frozen=True)
class LeastSquaresFit:
    """The paper's virtual wall: ordinary least squares ``y = a x + b`` (eqs. 4-7)."""

    def fit(self, xs: Sequence[float], ys: Sequence[float], side: float) -> LineFit:
        """Fit the wall to the points (shape ``(n,)`` each, robot frame, metres)."""
        return ols_fit(xs, ys)


@dataclass(frozen=True)
class TotalLeastSquaresFit:
    """Orthogonal least squares, optionally robust (Huber IRLS).

    Attributes:
        huber_delta_m: residual (m) beyond which a point's weight falls as
            ``delta / |r|``; 0 turns the robust step off (plain TLS).
        iterations: IRLS re-weighting passes after the first, unweighted fit (>= 0).
    """

    huber_delta_m: float = 0.05
    iterations: int = 3

    def __post_init__(self) -> None:
        _check("fit", "huber_delta_m", self.huber_delta_m, low=0.0, strict=False)
        _check("fit", "iterations", self.iterations, low=0.0, strict=False, integer=True)
        object.__setattr__(self, "huber_delta_m", float(self.huber_delta_m))
        object.__setattr__(self, "iterations", int(self.iterations))

    def fit(self, xs: Sequence[float], ys: Sequence[float], side: float) -> LineFit:
        """Fit the wall to the points (shape ``(n,)`` each, robot frame, metres)."""
        line = tls_fit(xs, ys, None, side)
        if not line.ok or self.huber_delta_m <= 0.0:
            return line
        for _ in range(self.iterations):
            refit = tls_fit(xs, ys, huber_weights(xs, ys, line, self.huber_delta_m), side)
            if not refit.ok:
                break
            line = refit
        return line


# ====================================================================== speed
def cone_beams(
    scan: LaserScan, cone_deg: float
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Indices, cos and sin of the beams of ``scan`` within +-``cone_deg`` of straight
    ahead (shape ``(n,)`` each). Depends only on ``scan.metadata_key``."""
    angles = scan.angles_rad()
    # A full-circle scan's angles may be offset by 2 pi; compare wrapped angles.
    wrapped = np.arctan2(np.sin(angles), np.cos(angles))
    idx = np.flatnonzero(np.abs(wrapped) <= math.radians(cone_deg)).astype(np.intp)
    ang = wrapped[idx]
    return idx, np.cos(ang), np.sin(ang)


def corridor_clearance(
    scan: LaserScan,
    beams: npt.NDArray[np.intp],
    cos: npt.NDArray[np.float64],
    sin: npt.NDArray[np.float64],
    half_width_m: float,
    clip_m: float,
) -> tuple[float, float]:
    """Free distance ahead inside the straight corridor the body sweeps, and where the
    nearest thing in it sits.

    The smallest ``x > 0`` of the points of ``beams`` (with the ``cos`` / ``sin`` of
    their angles, e.g. from ``cone_beams``) that lie in ``|y| <= half_width_m`` (robot
    frame), at most ``clip_m``. Unlike eq. (3), a followed wall beside the corridor does
    not count, so a straight wall no longer caps the speed at 0.803 ``v_max``.

    REP 117: a measurement is a point; +inf / above range_max is nothing; -inf (too
    close to measure) is an obstacle at 0; an error reading (NaN, below range_min)
    takes the smaller of its neighbours' measurements, so a dropout cannot open the
    corridor, and it is ignored when neither neighbour measured.

    Returns:
        ``(free_m, y_m)``: the clearance, metres, and the mean robot-frame ``y`` of the
        corridor points within 0.1 m of the nearest (NaN when nothing is in the
        corridor nearer than ``clip_m``; 0 for a too-close reading).
    """
    r = scan.ranges_m[beams]
    lo, hi = scan.range_min_m, scan.range_max_m
    if np.any(r == -np.inf):
        return 0.0, 0.0
    meas = np.isfinite(r) & (r >= lo) & (r <= hi)
    if not meas.all():
        err = ~meas & ~(r > hi) & ~(r == np.inf)
        if err.any():
            r = r.copy()
            left = np.where(np.roll(meas, 1), np.roll(r, 1), np.inf)
            right = np.where(np.roll(meas, -1), np.roll(r, -1), np.inf)
            r[err] = np.minimum(left, right)[err]
            meas = meas | (err & np.isfinite(r))
    r = np.where(meas, r, 0.0)  # no inf * 0 = NaN for the beam straight ahead
    x = r * cos
    y = r * sin
    inside = meas & (x > 0.0) & (np.abs(y) <= half_width_m)
    if not inside.any():
        return clip_m, math.nan
    xi = x[inside]
    x_min = float(xi.min())
    if x_min >= clip_m:
        return clip_m, math.nan
    # The mean y of the points within 10 cm of the nearest: a wall dead ahead gives
    # ~0 whatever the noise, a pillar on the corridor's edge its own side.
    near = xi <= x_min + 0.1
    return x_min, float(y[inside][near].mean())


def clearance_speed(
    free_m: float,
    dv_mps: float,
    v_prev_mps: float,
    dt_s: float,
    *,
    v_max_mps: float,
    r_safe_m: float,
    ttc_s: float,
    decel_mps2: float,
    accel_mps2: float,
    lat_accel_mps2: float,
    axle_m: float,
) -> float:
    """Forward speed from the corridor clearance, the turn and the last command, m/s.

    ``v = min(v_max, (free - r_safe) / ttc, sqrt(2 decel (free - r_safe)),
    lat_accel / |w|, v_prev + accel dt)``, with ``w = 2 dv / axle`` (eq. 11) and 0
    when ``free <= r_safe``. The time-to-collision term keeps ``ttc_s`` seconds
    between the body and the obstacle ahead; the stopping-distance term means the
    robot can always stop before ``r_safe`` with ``decel_mps2``; the lateral term
    slows tight turns (in eq. 12 ``dv`` does not depend on ``v``, so a slower robot
    turns on a tighter radius); the last one is the acceleration limit of the drive.
    """
    room = free_m - r_safe_m
    if not room > 0.0:
        return 0.0
    v = v_max_mps
    t = room / ttc_s
    if t < v:
        v = t
    t = math.sqrt(2.0 * decel_mps2 * room)
    if t < v:
        v = t
    w = abs(2.0 * dv_mps / axle_m)
    if w * v > lat_accel_mps2:
        v = lat_accel_mps2 / w
    t = v_prev_mps + accel_mps2 * dt_s
    if t < v:
        v = t
    return v if v > 0.0 else 0.0


def blocked_turn(w_radps: float, y_block_m: float, side: float, latched: float, w_min_radps: float) -> tuple[float, float]:
    """Yaw rate while the corridor ahead is blocked (``v = 0``), and the turn direction.

    With ``v = 0`` the robot can only turn, and eq. (12) decides how. At a dead end the
    virtual wall rises ahead and eq. (12) turns hard, as in the paper. But an obstacle
    at the *edge* of the corridor (a pillar just off the followed wall) can block it
    while the fitted wall's angle term and distance term cancel (``dv ~ 0``): then
    ``v = 0`` and ``w ~ 0`` for good, a deadlock (``docs/beyond.md``, scene 2). And
    eq. (12) can also turn the robot back toward the obstacle when a beam crosses
    onto it and the fit jumps, so it rocks between two fits without ever clearing.

    So the direction is chosen once per blocked spell and kept until the corridor
    clears: away from the blocking points (``y_block_m``, the mean robot-frame y of the
    nearest points in the corridor; a point on the right turns it left) when they sit
    at least 5 cm to one side; else eq. (12)'s own direction when it turns at least
    ``w_min``; else away from the wall side (a wall dead ahead, as the paper turns).
    The robot then turns that way at ``|w|`` of eq. (12) when it agrees, at least
    ``w_min``.

    Args:
        w_radps: eq. (12)'s yaw rate (eq. 11), rad/s.
        y_block_m: mean lateral position of the blocking points, metres (robot frame).
        side: ``-1.0`` right wall, ``+1.0`` left wall.
        latched: the direction chosen earlier in this blocked spell (``+-1``), or 0.
        w_min_radps: the smallest yaw rate (>= 0; 0 returns ``w_radps`` unchanged,
            the behaviour that deadlocks).

    Returns:
        ``(w_radps, latched)``: the yaw rate to command and the direction to keep.
    """
    if not w_min_radps > 0.0:
        return w_radps, 0.0
    if latched == 0.0:
        if y_block_m <= -0.05:
            latched = 1.0
        elif y_block_m >= 0.05:
            latched = -1.0
        elif abs(w_radps) >= w_min_radps:
            latched = 1.0 if w_radps > 0.0 else -1.0
        else:
            latched = -side
    if w_radps * latched >= w_min_radps:
        return w_radps, latched
    return latched * w_min_radps, latched


class SpeedLaw(Protocol):
    """A speed strategy bound to one controller (``SpeedStrategy.bind``)."""

    def reset(self) -> None:
        """A new episode: at rest, nothing blocked."""
        ...

    def speed(self, scan: LaserScan, dv_mps: float) -> tuple[float, float]:
        """``(v_mps, d_front_m)`` for this scan and eq. (12)'s wheel difference
        ``dv_mps``: ``0 <= v <= v_max``, and the front distance the speed came from."""
        ...

    def finish(self, v_mps: float, dv_mps: float, turn_is_set: bool) -> float:
        """The last word on the command ``(v_mps, dv_mps)`` this step sends (both finite):
        the wheel difference to send. ``turn_is_set`` is True when the lost-wall law
        fixed the turn (a turn in place), which the speed law must then leave alone."""
        ...


class SpeedStrategy(Protocol):
    """The speed kind (eq. 8's place in the step)."""

    def bind(self, params: DVWParams, dt_s: float) -> SpeedLaw:
        """A fresh law for one controller with ``params``, called every ``dt_s`` s."""
        ...


@dataclass(frozen=True)
class PaperSpeed:
    """The paper's speed: eq. (8) on ``d_o`` of eq. (3), plus the one-beam stop."""

    def bind(self, params: DVWParams, dt_s: float) -> SpeedLaw:
        return _PaperSpeedLaw(params)


class _PaperSpeedLaw:
    """``dvw_core.front_distance`` and ``dvw_core.speed_law``, as ``dvw_step`` runs them;
    eq. (8) has no memory and never changes the turn."""

    def __init__(self, params: DVWParams) -> None:
        self._p = params
        self._key: tuple[float, float, int] | None = None
        self._idx: list[int] = []
        self._cos: list[float] = []

    def reset(self) -> None:
        pass  # eq. (8) keeps nothing between calls

    def speed(self, scan: LaserScan, dv_mps: float) -> tuple[float, float]:
        p = self._p
        if scan.metadata_key != self._key:
            t = beam_tables(p, scan)
            self._idx, self._cos = t.front_idx.tolist(), t.front_cos.tolist()
            self._key = scan.metadata_key
        d_o, blocked = dvw_core.front_distance(
            scan.ranges_m, scan.range_min_m, scan.range_max_m, self._idx, self._cos,
            p.front_clip_m, p.r_safe_m,
        )  # fmt: skip
        v = 0.0 if blocked else dvw_core.speed_law(d_o, p.r_safe_m, p.d_effect_m, p.v_max_mps)
        return v, d_o

    def finish(self, v_mps: float, dv_mps: float, turn_is_set: bool) -> float:
        return dv_mps


@dataclass(frozen=True)
class ClearanceSpeed:
    """Speed from the free corridor ahead, time to collision, turn rate and accel.

    Attributes:
        half_width_m: half width of the corridor ahead (body radius plus a margin).
        cone_deg: beams within +-cone of straight ahead are checked, degrees (0-90].
        ttc_s: minimum time to reach ``r_safe`` at the commanded speed, seconds.
        decel_mps2: braking deceleration the stopping-distance limit assumes.
        accel_mps2: the largest increase of the commanded speed per second.
        lat_accel_mps2: largest ``v * |w|``; slows the robot in tight turns.
        blocked_turn_w_radps: smallest yaw rate while the corridor is blocked
            (``v = 0``), rad/s (>= 0; see ``blocked_turn``). 0 leaves eq. (12)'s turn
            alone, which can deadlock at an obstacle on the corridor's edge.
    """

    half_width_m: float = 0.32
    cone_deg: float = 75.0
    ttc_s: float = 1.2
    decel_mps2: float = 1.5
    accel_mps2: float = 1.5
    lat_accel_mps2: float = 1.2
    blocked_turn_w_radps: float = 0.5

    def __post_init__(self) -> None:
        for f in fields(self):
            _check("speed", f.name, getattr(self, f.name), low=0.0, strict=f.name != "blocked_turn_w_radps")
            object.__setattr__(self, f.name, float(getattr(self, f.name)))
        if self.cone_deg > 90.0:
            raise ConfigError(f"must be <= 90, got {self.cone_deg}", field="speed.cone_deg")

    def bind(self, params: DVWParams, dt_s: float) -> SpeedLaw:
        return _ClearanceSpeedLaw(self, params, dt_s)


class _ClearanceSpeedLaw:
    """``corridor_clearance`` -> ``clearance_speed``, and ``blocked_turn`` while the
    corridor is blocked; remembers the last commanded speed (the acceleration limit)
    and the latched turn direction."""

    def __init__(self, spd: ClearanceSpeed, params: DVWParams, dt_s: float) -> None:
        self._s = spd
        self._p = params
        self._dt_s = dt_s
        self._side = params.side_sign
        self._key: tuple[float, float, int] | None = None
        self._cone: tuple[npt.NDArray[np.intp], npt.NDArray[np.float64], npt.NDArray[np.float64]] = (
            np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0)
        )
        self.reset()

    def reset(self) -> None:
        self._v_prev = 0.0
        self._turn_dir = 0.0
        self._blocked = False
        self._y_block = math.nan

    def speed(self, scan: LaserScan, dv_mps: float) -> tuple[float, float]:
        s, p = self._s, self._p
        if scan.metadata_key != self._key:
            self._cone = cone_beams(scan, s.cone_deg)
            self._key = scan.metadata_key
        free, self._y_block = corridor_clearance(scan, *self._cone, s.half_width_m, p.front_clip_m)
        self._blocked = not free > p.r_safe_m
        v = clearance_speed(
            free, dv_mps, self._v_prev, self._dt_s,
            v_max_mps=p.v_max_mps, r_safe_m=p.r_safe_m, ttc_s=s.ttc_s, decel_mps2=s.decel_mps2,
            accel_mps2=s.accel_mps2, lat_accel_mps2=s.lat_accel_mps2, axle_m=p.axle_m,
        )  # fmt: skip
        return v, free

    def finish(self, v_mps: float, dv_mps: float, turn_is_set: bool) -> float:
        self._v_prev = v_mps
        if not self._blocked or turn_is_set:
            self._turn_dir = 0.0
            return dv_mps
        axle = self._p.axle_m
        w, self._turn_dir = blocked_turn(
            2.0 * dv_mps / axle, self._y_block, self._side, self._turn_dir, self._s.blocked_turn_w_radps
        )
        return 0.5 * w * axle


# ====================================================================== derivative
def filtered_rate(value: float, prev_value: float, prev_rate: float, elapsed_s: float, tau_s: float) -> float:
    """First-order low-pass filtered rate of change, units per second.

    ``rate = (value - prev) / elapsed``, filtered as ``prev_rate + alpha (rate -
    prev_rate)`` with ``alpha = elapsed / (tau + elapsed)`` (exact for ``tau = 0``).
    """
    raw = (value - prev_value) / elapsed_s
    alpha = elapsed_s / (tau_s + elapsed_s)
    return prev_rate + alpha * (raw - prev_rate)


class DerivativeLaw(Protocol):
    """A derivative strategy bound to one controller (``DerivativeStrategy.bind``)."""

    def reset(self) -> None:
        """A new episode: no previous fit."""
        ...

    def terms(self, theta_rad: float, d1_m: float, stamp_s: float | None) -> tuple[float, float]:
        """The D inputs of eq. (12) for this call's fit, ``(theta term, d1 term)`` before
        the ``kd`` gains (0, 0 right after ``reset`` or ``forget``); remembers the fit."""
        ...

    def forget(self) -> None:
        """No usable fit this call: the next fit starts the D terms at 0 (no kick)."""
        ...


class DerivativeStrategy(Protocol):
    """The derivative kind (the D terms of eq. 12)."""

    def bind(self, params: DVWParams, dt_s: float) -> DerivativeLaw:
        """A fresh law for one controller called every ``dt_s`` seconds."""
        ...


class _PreviousFit:
    """The last fit's ``theta`` and ``d1``, and whether the previous call had one."""

    def reset(self) -> None:
        self._has_prev = False
        self._prev_theta = 0.0
        self._prev_d1 = 0.0

    def forget(self) -> None:
        self._has_prev = False

    def _remember(self, theta_rad: float, d1_m: float) -> None:
        self._has_prev = True
        self._prev_theta = theta_rad
        self._prev_d1 = d1_m


@dataclass(frozen=True)
class StepDifference:
    """The paper's D terms: the change since the previous control step (not a rate)."""

    def bind(self, params: DVWParams, dt_s: float) -> DerivativeLaw:
        return _StepDifferenceLaw()


class _StepDifferenceLaw(_PreviousFit):
    """``theta - theta_prev`` and ``d1 - d1_prev``, as ``dvw_step`` computes them."""

    def __init__(self) -> None:
        self.reset()

    def terms(self, theta_rad: float, d1_m: float, stamp_s: float | None) -> tuple[float, float]:
        out = (theta_rad - self._prev_theta, d1_m - self._prev_d1) if self._has_prev else (0.0, 0.0)
        self._remember(theta_rad, d1_m)
        return out


@dataclass(frozen=True)
class FilteredRate:
    """D terms as low-pass filtered rates per second between distinct scans.

    The paper's D gains act on changes per 0.1 s step, so the D term is
    ``kd * gain_dt_s * rate``: at ``gain_dt_s`` = the paper's step and ``tau_s = 0``
    it equals the paper's term whenever a new scan arrives every step. A repeated
    scan (same ``stamp_s``) keeps the last rate instead of reading 0, so a lidar
    slower than the loop no longer makes the D term pulse.

    Scans without a ``stamp_s`` are taken to be one control period apart: the
    controller's ``dt_s`` (``DVWPlusController(..., dt_s=)``, which the runner
    sets from the profile's control step through the registry).

    Attributes:
        tau_s: time constant of the low-pass filter, seconds (>= 0).
        gain_dt_s: the step the ``kd_*`` gains were meant for, seconds (> 0).
    """

    tau_s: float = 0.1
    gain_dt_s: float = 0.1

    def __post_init__(self) -> None:
        _check("derivative", "tau_s", self.tau_s, low=0.0, strict=False)
        _check("derivative", "gain_dt_s", self.gain_dt_s, low=0.0)
        for name in ("tau_s", "gain_dt_s"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def bind(self, params: DVWParams, dt_s: float) -> DerivativeLaw:
        return _FilteredRateLaw(self, dt_s)


class _FilteredRateLaw(_PreviousFit):
    """``filtered_rate`` of ``theta`` and ``d1`` between distinct scans, times
    ``gain_dt_s``."""

    def __init__(self, der: FilteredRate, dt_s: float) -> None:
        self._tau_s = der.tau_s
        self._gain_dt_s = der.gain_dt_s
        self._dt_s = dt_s
        self.reset()

    def reset(self) -> None:
        super().reset()
        self._rate_theta = 0.0
        self._rate_d1 = 0.0
        self._prev_stamp: float | None = None

    def terms(self, theta_rad: float, d1_m: float, stamp_s: float | None) -> tuple[float, float]:
        gain = self._gain_dt_s
        if not self._has_prev:
            self._rate_theta = self._rate_d1 = 0.0
        elif stamp_s is not None and stamp_s == self._prev_stamp:
            # The same scan again: nothing new was measured, keep the last rates.
            self._remember(theta_rad, d1_m)
            return gain * self._rate_theta, gain * self._rate_d1
        else:
            elapsed = self._dt_s
            if stamp_s is not None and self._prev_stamp is not None and stamp_s > self._prev_stamp:
                elapsed = stamp_s - self._prev_stamp
            tau = self._tau_s
            self._rate_theta = filtered_rate(theta_rad, self._prev_theta, self._rate_theta, elapsed, tau)
            self._rate_d1 = filtered_rate(d1_m, self._prev_d1, self._rate_d1, elapsed, tau)
        self._prev_stamp = stamp_s
        self._remember(theta_rad, d1_m)
        return gain * self._rate_theta, gain * self._rate_d1


# ====================================================================== lost wall
def arc_recovery(
    lost_s: float, v_limit_mps: float, side: float, *, hold_s: float, arc_v_mps: float,
    arc_radius_m: float, timeout_s: float, turn_w_radps: float, approach_v_mps: float = 0.0,
) -> tuple[str, float, float]:
    """Lost-wall command after ``lost_s`` seconds without a usable fit.

    Returns ``(phase, v_mps, w_radps)``:

    1. ``"hold"`` up to ``hold_s`` (the caller keeps steering on the last wall);
    2. ``"search"`` for ``timeout_s``: an arc toward the wall side at ``min(arc_v,
       v_limit)`` on radius ``arc_radius_m`` (an outer corner is a circle about the
       corner, so the arc follows it);
    3. ``"turn-in-place"`` for one revolution (``2 pi / turn_w`` s): v = 0, ``w = side
       * turn_w``, so a wall within the fit range in any direction comes into view;
    4. ``"approach"`` after that, when ``approach_v_mps > 0`` (with 0 the robot keeps
       turning in place): v = ``min(approach_v, v_limit)``, and the caller steers
       toward the nearest return (``approach_turn``; the w returned here is 0). A robot
       farther than the fit range from every surface never finds a wall by turning
       on the spot; this brings it back into range.
    """
    # The timers count control steps of dt_s; 1e-9 s keeps 3 x 0.1 s within 0.3 s.
    if lost_s <= hold_s + 1e-9:
        return "hold", 0.0, 0.0
    if lost_s <= hold_s + timeout_s + 1e-9:
        v = arc_v_mps if arc_v_mps < v_limit_mps else v_limit_mps
        v = v if v > 0.0 else 0.0
        return "search", v, side * arc_v_mps / arc_radius_m
    if approach_v_mps <= 0.0 or lost_s <= hold_s + timeout_s + 2.0 * math.pi / turn_w_radps + 1e-9:
        return "turn-in-place", 0.0, side * turn_w_radps
    v = approach_v_mps if approach_v_mps < v_limit_mps else v_limit_mps
    return "approach", (v if v > 0.0 else 0.0), 0.0


def approach_turn(bearing_rad: float, side: float, turn_w_radps: float) -> tuple[float, bool]:
    """Steering of the ``approach`` phase toward the nearest return.

    The nearest return is held at 45 degrees on the wall side (``side * pi/4``: -45
    deg for a right wall), a constant-bearing pursuit that closes the distance at
    ``v cos 45`` on a spiral and brings the surface up on the wall side. Aiming
    straight at it would not do: a wall dead ahead puts every wall point at one x,
    where eq. (5) has no fit.

    Args:
        bearing_rad: direction of the nearest return, robot frame, radians (NaN: none).
        side: ``-1.0`` right wall, ``+1.0`` left wall.
        turn_w_radps: the largest yaw rate, rad/s.

    Returns:
        ``(w_radps, drive)``: the yaw rate (``2/s`` times the bearing error, clamped to
        ``turn_w``), and whether to drive forward (bearing error within 45 degrees;
        otherwise turn in place first). No return at all: ``(0, True)``, straight on,
        where the speed strategy still stops the robot before anything it meets.
    """
    if not math.isfinite(bearing_rad):
        return 0.0, True
    e = bearing_rad - side * 0.25 * math.pi
    e = math.atan2(math.sin(e), math.cos(e))
    w = 2.0 * e
    if w > turn_w_radps:
        w = turn_w_radps
    elif w < -turn_w_radps:
        w = -turn_w_radps
    return w, abs(e) < 0.25 * math.pi


def nearest_bearing(scan: LaserScan) -> float:
    """Robot-frame bearing (rad, wrapped to [-pi, pi]) of the nearest measured return
    in the whole scan (REP 117 measurements only), NaN when there is none."""
    r = scan.ranges_m
    meas = np.isfinite(r) & (r >= scan.range_min_m) & (r <= scan.range_max_m)
    if not meas.any():
        return math.nan
    k = int(np.flatnonzero(meas)[np.argmin(r[meas])])
    a = float(scan.angles_rad()[k])
    return math.atan2(math.sin(a), math.cos(a))


class LostWallCommand(NamedTuple):
    """What a lost-wall law does on one call without a usable fit.

    Attributes:
        mode: the command's mode. ``"hold"``: steer on the last fitted wall (eq. 12 on
            its d and theta, D terms 0) at the speed law's speed; ``w_radps`` and
            ``v_limit_mps`` are then unused. Any other mode: turn at ``w_radps``.
        w_radps: the yaw rate, rad/s (the speed law may still change it when the
            corridor is blocked, unless ``turn_is_set``).
        v_limit_mps: the forward speed is the speed law's, at most this, m/s.
        turn_is_set: True when the turn must stand as it is (a turn in place).
    """

    mode: str
    w_radps: float
    v_limit_mps: float
    turn_is_set: bool = False


_HOLD = LostWallCommand("hold", 0.0, 0.0)


class LostWallLaw(Protocol):
    """A lost-wall strategy bound to one controller (``LostWallStrategy.bind``)."""

    def reset(self) -> None:
        """A new episode: nothing lost yet."""
        ...

    def found(self) -> None:
        """This call fitted a wall: the lost-wall timers start again."""
        ...

    def lost(self, scan: LaserScan, seen: bool) -> LostWallCommand:
        """One more call without a usable fit on ``scan``; ``seen``: a wall was fitted
        since the reset (only then can the law return a ``"hold"``)."""
        ...


class LostWallStrategy(Protocol):
    """The lost-wall kind (what the step does without a usable fit)."""

    def bind(self, params: DVWParams, dt_s: float) -> LostWallLaw:
        """A fresh law for one controller with ``params``, called every ``dt_s`` s."""
        ...


@dataclass(frozen=True)
class HoldThenSearch:
    """The lost-wall fallback of ``dvw_core``: hold ``hold_steps`` calls, then a slow
    arc (``search_v_mps``, ``search_w_radps`` of ``DVWParams``), without timeout."""

    def bind(self, params: DVWParams, dt_s: float) -> LostWallLaw:
        return _HoldThenSearchLaw(params)


class _HoldThenSearchLaw:
    """``dvw_step``'s fallback counted in calls: ``"hold"`` for ``hold_steps`` calls,
    then ``"search"`` (``"no-wall"`` before any wall) at ``w = s search_w``, ``v <=
    search_v``."""

    def __init__(self, params: DVWParams) -> None:
        self._hold_steps = params.hold_steps
        self._w = params.side_sign * params.search_w_radps
        self._v = params.search_v_mps
        self.reset()

    def reset(self) -> None:
        self._misses = 0

    def found(self) -> None:
        self._misses = 0

    def lost(self, scan: LaserScan, seen: bool) -> LostWallCommand:
        self._misses += 1
        if seen and self._misses <= self._hold_steps:
            return _HOLD
        return LostWallCommand("search" if seen else "no-wall", self._w, self._v)


@dataclass(frozen=True)
class ArcRecovery:
    """Bounded lost-wall recovery (see ``arc_recovery``).

    Attributes:
        hold_s: steer on the last wall this long first, seconds (>= 0).
        arc_v_mps: forward speed of the arc, m/s (> 0; the speed strategy may lower it).
        arc_radius_m: radius of the arc toward the wall side, metres (> 0).
        timeout_s: arc at most this long, seconds (> 0).
        turn_w_radps: yaw rate of the turn in place after the arc, rad/s (> 0).
        approach_v_mps: speed of the final approach to the nearest return, m/s (>= 0;
            0 keeps turning in place instead).
    """

    hold_s: float = 0.3
    arc_v_mps: float = 0.5
    arc_radius_m: float = 0.8
    timeout_s: float = 8.0
    turn_w_radps: float = 0.6
    approach_v_mps: float = 0.3

    def __post_init__(self) -> None:
        for f in fields(self):
            strict = f.name not in ("hold_s", "approach_v_mps")
            _check("lost_wall", f.name, getattr(self, f.name), low=0.0, strict=strict)
            object.__setattr__(self, f.name, float(getattr(self, f.name)))

    def bind(self, params: DVWParams, dt_s: float) -> LostWallLaw:
        return _ArcRecoveryLaw(self, params, dt_s)


class _ArcRecoveryLaw:
    """``arc_recovery`` on the time lost so far (``dt_s`` per call), with
    ``approach_turn`` toward ``nearest_bearing`` in the approach phase. Without a wall
    seen since the reset there is nothing to hold: the timer starts past ``hold_s``."""

    def __init__(self, arc: ArcRecovery, params: DVWParams, dt_s: float) -> None:
        self._a = arc
        self._v_max = params.v_max_mps
        self._side = params.side_sign
        self._dt_s = dt_s
        self.reset()

    def reset(self) -> None:
        self._lost_s = 0.0

    def found(self) -> None:
        self._lost_s = 0.0

    def lost(self, scan: LaserScan, seen: bool) -> LostWallCommand:
        a = self._a
        self._lost_s += self._dt_s
        phase, v, w = arc_recovery(
            self._lost_s if seen else a.hold_s + self._lost_s, self._v_max, self._side,
            hold_s=a.hold_s, arc_v_mps=a.arc_v_mps, arc_radius_m=a.arc_radius_m,
            timeout_s=a.timeout_s, turn_w_radps=a.turn_w_radps, approach_v_mps=a.approach_v_mps,
        )  # fmt: skip
        if phase == "hold" and seen:
            return _HOLD
        if phase == "approach":
            # The nearest return, whatever beam, leads back into the fit range.
            w_app, drive = approach_turn(nearest_bearing(scan), self._side, a.turn_w_radps)
            return LostWallCommand("approach", w_app, v if drive else 0.0)
        if phase == "turn-in-place":
            return LostWallCommand(phase, w, v, turn_is_set=True)
        return LostWallCommand(phase if seen else "no-wall", w, v)


# ====================================================================== bundle
_KINDS: dict[str, dict[str, type]] = {
    "fit": {"ols": LeastSquaresFit, "tls": TotalLeastSquaresFit},
    "speed": {"paper": PaperSpeed, "clearance": ClearanceSpeed},
    "derivative": {"step": StepDifference, "rate": FilteredRate},
    "lost_wall": {"hold-search": HoldThenSearch, "arc": ArcRecovery},
}


@dataclass(frozen=True)
class Strategies:
    """One strategy per decision point of a DVW step (``DVWPlusController`` composes them).

    ``Strategies()`` is the paper: composed, it gives ``DVWController``'s commands, so a
    caller that sees ``is_paper`` may run the paper's controller (or its compiled step)
    instead.
    """

    fit: FitStrategy = LeastSquaresFit()
    speed: SpeedStrategy = PaperSpeed()
    derivative: DerivativeStrategy = StepDifference()
    lost_wall: LostWallStrategy = HoldThenSearch()

    def __post_init__(self) -> None:
        for name, kinds in _KINDS.items():
            value = getattr(self, name)
            if not isinstance(value, tuple(kinds.values())):
                valid = ", ".join(k.__name__ for k in kinds.values())
                raise ConfigError(f"expected one of {valid}, got {type(value).__name__}", field=name)

    @property
    def is_paper(self) -> bool:
        """True when every strategy is the paper's choice."""
        return self == PAPER

    def replace(self, **changes: Any) -> Strategies:
        """A copy with some strategies swapped, e.g. ``replace(fit=LeastSquaresFit())``."""
        return Strategies(**{**{f.name: getattr(self, f.name) for f in fields(self)}, **changes})

    def to_dict(self) -> dict[str, Any]:
        """``{point: {"kind": name, field: value, ...}}``; ``from_dict`` round-trips it."""
        out: dict[str, Any] = {}
        for name, kinds in _KINDS.items():
            value = getattr(self, name)
            kind = next(k for k, cls in kinds.items() if isinstance(value, cls))
            out[name] = {"kind": kind, **{f.name: getattr(value, f.name) for f in fields(value)}}
        return out

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any], source: str | None = None) -> Strategies:
        """Strategies from ``{point: {"kind": name, ...fields}}``; missing points are
        the paper's.

        Raises:
            ConfigError: naming ``source`` and the dotted field for an unknown point,
                kind or field, or a bad value.
        """
        if not isinstance(mapping, Mapping):
            raise ConfigError(f"expected a mapping, got {type(mapping).__name__}", source=source)
        kwargs: dict[str, Any] = {}
        for point, spec in mapping.items():
            if point not in _KINDS:
                raise ConfigError(f"unknown strategy point; valid: {', '.join(_KINDS)}", source=source, field=str(point))
            if not isinstance(spec, Mapping) or "kind" not in spec:
                raise ConfigError("expected a mapping with a 'kind'", source=source, field=str(point))
            kinds = _KINDS[point]
            kind = spec["kind"]
            if kind not in kinds:
                raise ConfigError(
                    f"unknown kind {kind!r}; valid: {', '.join(kinds)}", source=source, field=f"{point}.kind"
                )
            klass = kinds[kind]
            names = {f.name for f in fields(klass)}
            args = {k: v for k, v in spec.items() if k != "kind"}
            for key in args:
                if key not in names:
                    valid = ", ".join(sorted(names)) or "(none)"
                    raise ConfigError(f"unknown key; valid: {valid}", source=source, field=f"{point}.{key}")
            try:
                kwargs[point] = klass(**args)
            except ConfigError as err:
                raise ConfigError(err.message, source=source, field=err.field) from None
        return cls(**kwargs)


PAPER = Strategies()

#: The ``dvw-plus`` preset: every strategy the train-world ablation kept
#: (``docs/beyond.md``, ``benchmarks/bench_ablation.py``).
#: The TLS / Huber fit is not in it: on the train worlds it raised the mean true wall
#: error on both profiles (0.078 -> 0.081 m paper-sim, 0.102 -> 0.107 m paper-robot).
DVW_PLUS = Strategies(
    fit=LeastSquaresFit(),
    speed=ClearanceSpeed(),
    derivative=FilteredRate(),
    lost_wall=ArcRecovery(),
)

PRESETS: Mapping[str, Strategies] = {"paper": PAPER, "dvw-plus": DVW_PLUS}
