"""The lost-wall kind: what the step does without a usable fit."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from ...scan import LaserScan
from ..dvw_params import DVWParams
from .checks import check_float_fields

__all__ = [
    "ArcRecovery",
    "HoldThenSearch",
    "LostWallCommand",
    "LostWallLaw",
    "LostWallStrategy",
    "approach_turn",
    "arc_recovery",
    "nearest_bearing",
]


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
        check_float_fields(self, "lost_wall", zero_ok=("hold_s", "approach_v_mps"))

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
