"""The speed kind: eq. (8)'s place in the step, and the turn while the corridor is blocked."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from ...errors import ConfigError
from ...scan import LaserScan
from .. import dvw_core
from ..dvw_params import DVWParams, beam_tables
from .checks import check_float_fields
from .steer import delay_softened_gain

__all__ = [
    "ClearanceSpeed",
    "PaperSpeed",
    "SpeedLaw",
    "SpeedStrategy",
    "blocked_turn",
    "clearance_speed",
    "cone_beams",
    "corridor_clearance",
]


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
    """The paper's speed: eq. (8) on ``d_o`` of eq. (3), plus the one-beam and body stops."""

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
        n = p.n_front_beams
        d_o, blocked = dvw_core.front_distance(
            scan.ranges_m, scan.range_min_m, scan.range_max_m, self._idx[:n], self._cos[:n],
            p.front_clip_m, p.r_safe_m,
        )  # fmt: skip
        if not blocked:
            blocked = dvw_core.body_blocked(
                scan.ranges_m, scan.range_min_m, scan.range_max_m, self._idx, self._cos, n, p.r_safe_m,
                p.body_stop_lead_s * dvw_core.speed_law(d_o, p.r_safe_m, p.d_effect_m, p.v_max_mps),
            )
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
        lat_delay_soften_per_s: how fast the lateral limit falls with the drive's delay
            (``DVWParams.drive_delay_s``): ``lat_accel / (1 + soften * delay)``, 1/s
            (>= 0; 0 keeps it whatever the delay). A drive that turns ``delay`` late
            runs on ``v * delay`` before a turn it was sent takes hold, so in a tight
            turn next to an obstacle it needs a lower speed than an ideal drive.
    """

    half_width_m: float = 0.32
    cone_deg: float = 75.0
    ttc_s: float = 1.2
    decel_mps2: float = 1.5
    accel_mps2: float = 1.5
    lat_accel_mps2: float = 1.2
    blocked_turn_w_radps: float = 0.5
    lat_delay_soften_per_s: float = 0.0

    def __post_init__(self) -> None:
        check_float_fields(self, "speed", zero_ok=("blocked_turn_w_radps", "lat_delay_soften_per_s"))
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
        # The steering gain's softening (``delay_softened_gain``), applied to the limit.
        self._lat_accel_mps2 = delay_softened_gain(spd.lat_accel_mps2, spd.lat_delay_soften_per_s, params.drive_delay_s)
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
            accel_mps2=s.accel_mps2, lat_accel_mps2=self._lat_accel_mps2, axle_m=p.axle_m,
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
