"""The target kind: what eq. (9) compares, and with which wall distance.

The paper keeps ``d_wall_m`` from the followed wall whatever stands on the other side
of the robot. A pillar, a table or a counter standing less than ``d_wall_m`` plus the
body's half width off the wall then lies across the robot's path, on the side the
measure does not look at: the robot drives up to it, the corridor speed law stops it
with the obstacle at the corridor's edge, and it turns in place to get round
(``docs/beyond.md``, the second frozen set: round pillars 1 m off a wall, 0.17 m of
clearance and a loop round each one). ``PassClearance`` lowers the target distance to
pass such an obstacle on the wall side with a clearance, centred in a gap too narrow
for that clearance, and where no such way past is open it takes the obstacle for the
surface to keep the distance from, so the robot turns round it before it gets there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ...errors import ConfigError
from ...scan import LaserScan
from ..dvw_params import DVWParams
from .checks import check_float_fields
from .measure import Measurement, nearest_surface

__all__ = ["PassClearance", "Target", "TargetLaw", "TargetStrategy", "WallDistance", "pass_target", "wall_frame"]


class Target(NamedTuple):
    """What the steer law regulates on one call.

    Attributes:
        distance_m: the measured distance (``Measurement.distance_m``, or that of the
            surface the robot now keeps its distance from), metres.
        angle_rad: the angle the steer law turns on, radians: the measured wall's
            direction relative to the heading, less the path's own direction relative
            to that wall (the sign of the paper's ``theta``).
        target_m: the distance to regulate ``distance_m`` to (eq. 9's ``d_w``), metres.
    """

    distance_m: float
    angle_rad: float
    target_m: float


class TargetLaw(Protocol):
    """A target strategy bound to one controller (``TargetStrategy.bind``)."""

    def target(self, scan: LaserScan, measured: Measurement) -> Target:
        """What to regulate on ``scan``, given this call's measurement (``measured.ok``
        is True)."""
        ...


class TargetStrategy(Protocol):
    """The target kind (eq. 9's ``d_w``, and the path the robot keeps it along)."""

    def bind(self, params: DVWParams, dt_s: float) -> TargetLaw:
        """A law for one controller with ``params``, called every ``dt_s`` seconds."""
        ...


@dataclass(frozen=True)
class WallDistance:
    """The paper's target: the measured distance and angle, and ``d_wall_m``."""

    def bind(self, params: DVWParams, dt_s: float) -> TargetLaw:
        return _WallDistanceLaw(params.d_wall_m)


class _WallDistanceLaw:
    def __init__(self, d_wall_m: float) -> None:
        self._d_wall_m = d_wall_m

    def target(self, scan: LaserScan, measured: Measurement) -> Target:
        return Target(measured.distance_m, measured.angle_rad, self._d_wall_m)


#: The rule acts while the measured wall runs within this of the heading; beyond it the
#: measure reports a wall ahead (an inner corner), and the corner's turn decides.
_MAX_ANGLE_RAD = 0.25 * math.pi
#: The local line through an obstacle on the track: ``NearestSurface``'s default window.
_WINDOW_BEAMS = 6
_WINDOW_M = 0.25
#: Returns of one obstacle lie less than this apart along the wall, metres.
_SPLIT_M = 1.0
#: A return this close to the measured wall's line lies on it, metres.
_ON_WALL_M = 0.1
#: Consecutive returns whose distances from the wall differ by less than this belong to
#: one obstacle (``pass_target``), metres.
_GAP_M = 0.3
#: The followed wall runs on up to an obstacle when its returns leave no gap longer than
#: this along it (beams 1 degree apart leave 0.1 m at 2 m on a wall 0.8 m off), metres.
_RUN_GAP_M = 0.5


def wall_frame(
    xs: npt.NDArray[np.float64],
    ys: npt.NDArray[np.float64],
    measured: Measurement,
    side: float,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float]:
    """Points in the frame of the measured wall: ``(u, w, w_robot)``.

    ``xs, ys`` are robot-frame points (shape ``(n,)``). The measured wall is the line at
    ``measured.distance_m`` from the probe ``(measured.probe_x_m, 0)`` whose foot lies
    at the bearing ``angle_rad + side pi/2`` (``nearest_surface``); ``u`` is each
    point's distance along that wall from the probe (positive ahead), ``w`` its
    distance from the wall line (positive on the robot's side), and ``w_robot`` the axle
    centre's own ``w``.
    """
    theta = measured.angle_rad
    phi = theta + side * 0.5 * math.pi
    c, s = math.cos(phi), math.sin(phi)  # unit vector from the probe toward the wall
    px = measured.probe_x_m
    u = (xs - px) * math.cos(theta) + ys * math.sin(theta)
    w = measured.distance_m - ((xs - px) * c + ys * s)
    return u, w, measured.distance_m + px * c


def pass_target(
    u: npt.NDArray[np.float64],
    w: npt.NDArray[np.float64],
    w_robot_m: float,
    beyond: npt.NDArray[np.bool_],
    d_wall_m: float,
    unseen: npt.NDArray[np.bool_],
    *,
    clearance_m: float,
    half_width_m: float,
    lead_m: float,
    slope: float,
    room_m: float = 0.0,
) -> tuple[float, float]:
    """The wall distance that passes the obstacles beyond the robot with room, metres.

    ``u, w`` are points in the wall frame (``wall_frame``, shape ``(n,)``), in scan
    order. A point
    beyond the robot's track (``w > w_robot_m``) asks for a target of at most
    ``max(w - clearance_m, w / 2)``: ``clearance_m`` between it and the path, or the
    middle of the gap between it and the wall when the gap is narrower than that. The
    ceiling holds from ``lead_m`` before the point to ``lead_m`` past it and rises by
    ``slope`` per metre farther away, so the target falls and comes back at that slope
    instead of in a step. The target is the lowest ceiling, at most ``d_wall_m``.

    ``beyond`` (shape ``(n,)``) marks the points on the far side of the heading; only
    those count, so a door's far jamb on the followed side never does. Such points in
    consecutive beams, at about the same ``w`` and less
    than 1 m apart along the wall, are one obstacle. A point counts only when its
    lowered path is open: its level leaves at least ``half_width_m`` to the wall, the
    gap between the wall and the point is at least ``2 room_m`` wide (the path in its
    middle keeps ``room_m`` from each side; 0 leaves that to ``half_width_m``), and
    nothing lies within ``half_width_m`` of that level on the wall side, or within
    ``max(half_width_m, room_m)`` on the far side, from the robot's back (``u =
    -half_width_m``) to where, past the far end of its obstacle, the target is back at
    ``d_wall_m``. A wall across the way (an inner corner, a wall curving in, the back of
    a bay behind a counter) blocks every level alike, so no lowered path leads anywhere
    and the corner's turn decides. Nor does an obstacle whose far end is a sparse
    return (seen at a grazing angle) next to a beam without one (``unseen``, shape
    ``(n,)``): it may run on out of the lidar's range and close the way there.

    Returns:
        ``(target_m, slope)``: the target, and how it changes per metre of path (``0``
        on the level and when it is ``d_wall_m``, ``-slope`` while it falls toward an
        obstacle ahead, ``+slope`` while it comes back after one).
    """
    far = beyond & (w > w_robot_m)
    level_all = np.maximum(w - clearance_m, 0.5 * w)
    idx = np.flatnonzero(far & (level_all < d_wall_m))
    if len(idx) == 0:
        return d_wall_m, 0.0
    uf, level = u[idx], level_all[idx]
    ceiling = level + slope * np.maximum(np.abs(uf) - lead_m, 0.0)
    cand = np.flatnonzero((ceiling < d_wall_m) & (level >= half_width_m) & (w[idx] >= 2.0 * room_m))
    if len(cand) == 0:
        return d_wall_m, 0.0
    # one obstacle: such returns in consecutive beams, at about the same distance from
    # the wall and not far apart along it (a surface seen at a grazing angle leaves
    # gaps of up to r * beam step / sin(angle) between its returns)
    du = np.abs(np.diff(uf))
    split = (np.diff(idx) > 1) | (np.abs(np.diff(w[idx])) > _GAP_M) | (du > _SPLIT_M)
    label = np.concatenate(([0], np.cumsum(split)))
    near = u >= -half_width_m
    reach_m = max(half_width_m, room_m)  # the room the path keeps on the obstacles' side
    un, wn = u[near], w[near]
    keep = np.zeros(len(cand), dtype=bool)
    for lab in np.unique(label[cand]):
        members = np.flatnonzero(label == lab)
        last = members[int(np.argmax(uf[members]))]
        # a surface seen at a grazing angle up to a beam with no return may run on
        # out of sight and close the way behind it: not a way past
        if len(members) > 1 and unseen[idx[last]]:
            step = du[last - 1] if last == members[-1] else du[last]
            if step > _GAP_M:
                continue
        mine = np.flatnonzero(label[cand] == lab)
        end_m = max(float(uf[last]), 0.0) + lead_m + (d_wall_m - level[cand[mine]]) / slope
        off = wn[None, :] - level[cand[mine], None]
        tube = (un[None, :] <= end_m[:, None]) & (off > -half_width_m) & (off < reach_m)
        keep[mine] = ~tube.any(axis=1)
    cand = cand[keep]
    if len(cand) == 0:
        return d_wall_m, 0.0
    k = cand[int(np.argmin(ceiling[cand]))]
    rel = float(uf[k])
    if abs(rel) <= lead_m:
        return float(ceiling[k]), 0.0
    return float(ceiling[k]), -slope if rel > 0.0 else slope


@dataclass(frozen=True)
class PassClearance:
    """``d_wall_m``, lowered to pass an obstacle beyond the robot; or the obstacle.

    Every measured return of the scan is put in the frame of the measured wall
    (``wall_frame``); those beyond the robot's track set ceilings on the target
    (``pass_target``). While the target is lowered the steer law also turns on the
    path's direction (``angle_rad`` less ``side * atan(slope)``), so the robot follows
    the falling target instead of lagging it. When no lowered path is open and
    returns on the far side of the heading lie less than ``round_width_m`` beyond the
    track, ahead of the probe, with the wall side of the track open up to them or the
    obstacle reaching less than ``apart_m`` onto it (a column; not a wall across the
    way) and nearer to the probe than the measured wall, the distance
    and angle are those of that obstacle (``nearest_surface`` over those returns, at the
    target ``d_wall_m``):
    the robot turns round it as round a wall ahead, and the obstacle becomes the
    followed surface, instead of being stopped by it. Both rules act while the measured
    wall runs within 45 degrees of the heading; a wall ahead is the corner's business.

    Attributes:
        clearance_m: distance to keep between the path and an obstacle beyond it,
            metres (> 0): the body's radius plus the margin wanted.
        half_width_m: the least room to the wall and to anything along the lowered
            path, metres (> 0): the body's radius plus a small margin, the corridor's
            half width of ``ClearanceSpeed``. A gap narrower than twice this, or than
            twice ``room_m``, is not passed (the target stays ``d_wall_m``).
        lead_m: how far before an obstacle the lowered target is reached, and how far
            past it it holds, metres (>= 0).
        slope: how fast the target falls toward an obstacle and comes back after it,
            metres of target per metre of path (> 0).
        round_width_m: an obstacle less than this beyond the track, with no way past
            it on the wall side, is turned round, metres (>= 0; 0 turns that rule off,
            and the corridor speed law then stops the robot at it).
        room_m: the least room a pass leaves to each side, metres (>= 0): the body's
            radius plus the clearance wanted and a margin for the path's tracking
            error, at most ``clearance_m``; a gap between the wall and an obstacle narrower than twice this is
            not passed (the obstacle is turned round). 0 leaves it to ``half_width_m``.
        apart_m: an obstacle beyond the track that reaches less than this onto the
            wall side of the track (a column standing off the wall, the gap too narrow
            to pass), with the wall running on without a break up to it, is turned
            round too, metres (>= 0; 0 turns this off, and only an obstacle with the
            wall side of the track open up to it is).
    """

    clearance_m: float = 0.5
    half_width_m: float = 0.32
    lead_m: float = 0.8
    slope: float = 0.3
    round_width_m: float = 0.32
    room_m: float = 0.475
    apart_m: float = 0.2

    def __post_init__(self) -> None:
        check_float_fields(self, "target", zero_ok=("lead_m", "round_width_m", "room_m", "apart_m"))
        if self.room_m > self.clearance_m:
            # a pass keeps at most clearance_m from the obstacle: no gap would do
            raise ConfigError(f"must be <= clearance_m ({self.clearance_m:g}), got {self.room_m:g}", field="target.room_m")

    def bind(self, params: DVWParams, dt_s: float) -> TargetLaw:
        return _PassClearanceLaw(self, params)


class _PassClearanceLaw:
    """``wall_frame`` -> ``pass_target`` over the measured returns of the whole scan,
    then ``nearest_surface`` over the obstacle on the track when no way past is open."""

    def __init__(self, pc: PassClearance, params: DVWParams) -> None:
        self._pc = pc
        self._side = params.side_sign
        self._d_wall_m = params.d_wall_m
        self._key: tuple[float, float, int] | None = None
        self._cos: npt.NDArray[np.float64] = np.zeros(0)
        self._sin: npt.NDArray[np.float64] = np.zeros(0)

    def target(self, scan: LaserScan, measured: Measurement) -> Target:
        d_wall = self._d_wall_m
        plain = Target(measured.distance_m, measured.angle_rad, d_wall)
        if not abs(measured.angle_rad) <= _MAX_ANGLE_RAD:
            return plain
        if scan.metadata_key != self._key:
            angles = scan.angles_rad()
            self._cos, self._sin = np.cos(angles), np.sin(angles)
            self._key = scan.metadata_key
        r = scan.ranges_m
        ok = np.isfinite(r) & (r >= scan.range_min_m) & (r <= scan.range_max_m)
        # a return beside a beam that saw nothing (beyond the range)
        nothing = ~(r <= scan.range_max_m)
        unseen = (np.roll(nothing, 1) | np.roll(nothing, -1))[ok]
        r = r[ok]
        xs, ys = r * self._cos[ok], r * self._sin[ok]
        side = self._side
        u, w, w_robot = wall_frame(xs, ys, measured, side)
        lateral = -side * ys  # toward the far side, robot frame
        beyond = lateral > 0.0
        # both rules take the measured wall for a straight one: it must run on ahead of
        # the probe (at an outer corner it turns away, and the corner's turn decides)
        if not np.any(~beyond & (u > _GAP_M) & (np.abs(w) < _ON_WALL_M)):
            return plain
        pc = self._pc
        t, slope = pass_target(
            u, w, w_robot, beyond, d_wall, unseen,
            clearance_m=pc.clearance_m, half_width_m=pc.half_width_m, lead_m=pc.lead_m, slope=pc.slope,
            room_m=pc.room_m,
        )  # fmt: skip
        if t < d_wall:
            return Target(measured.distance_m, measured.angle_rad - side * math.atan(slope), t)
        # no way past on the wall side: an obstacle on the track is a surface to go round
        block = beyond & (u > 0.0) & (w > w_robot) & (w <= w_robot + pc.round_width_m)
        if not block.any():
            return plain
        # the wall side of the track must be open up to the obstacle, or the obstacle
        # reach onto it from beyond the track by less than apart_m with the wall running
        # on without a break up to it (a column off the wall): else it is a wall across
        # the way (an inner corner, the end of a corridor, a wall beyond an outer
        # corner), the measure's business
        ahead = xs[block].min() + _GAP_M
        front = (xs > 0.0) & (xs < ahead) & (lateral <= 0.0)
        if np.any(front & (lateral >= -pc.round_width_m)):
            if not pc.apart_m > 0.0:
                return plain
            if np.any(front & (w < w_robot - pc.apart_m) & (w >= _ON_WALL_M)):
                return plain
            u_near = float(u[block].min())
            run = np.sort(u[~beyond & (np.abs(w) < _ON_WALL_M) & (u > 0.0) & (u < u_near)])
            if not np.diff(np.concatenate(([0.0], run, [u_near]))).max() < _RUN_GAP_M:
                return plain
        d, theta = nearest_surface(xs[block], ys[block], measured.probe_x_m, side, _WINDOW_BEAMS, _WINDOW_M)
        if not d < measured.distance_m:
            return plain
        return Target(d, theta, d_wall)
