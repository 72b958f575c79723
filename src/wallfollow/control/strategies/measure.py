"""The measure kind: the distance and angle the steering law regulates.

The paper steers on the fitted virtual wall's ``d`` and ``theta`` (eqs. 4-7). The fit
runs through beams that reach far ahead (0 to -18 degrees), so an inner corner's far
wall or a wall curving away tilts and shifts the line, and the robot keeps the wrong
distance from the wall beside it. ``NearestSurface`` measures what the true wall error
measures instead: the distance from a probe point to the nearest surface on the
followed side, with the probe moved ahead of the robot in proportion to its speed so
that a corner ahead is seen before the robot is in it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt

from ...errors import ConfigError
from ...scan import LaserScan
from ..dvw_params import DVWParams
from .checks import check_field
from .fit import LineFit

__all__ = [
    "FittedLine",
    "Measurement",
    "MeasureLaw",
    "MeasureStrategy",
    "NearestSurface",
    "beside_edge",
    "nearest_surface",
    "side_beams",
]


class Measurement(NamedTuple):
    """What the steering law regulates on one call.

    Attributes:
        ok: False when nothing usable was measured (then the lost-wall law acts).
        distance_m: distance to the followed wall, metres.
        angle_rad: the wall's direction relative to the heading, radians, positive when
            it turns left ahead (the sign of the paper's ``theta``).
        probe_x_m: where on the heading the distance is measured from, metres ahead of
            the axle centre (0 for the fitted line's distance).
    """

    ok: bool
    distance_m: float
    angle_rad: float
    probe_x_m: float = 0.0


_NONE = Measurement(False, math.nan, math.nan)


class MeasureLaw(Protocol):
    """A measure strategy bound to one controller (``MeasureStrategy.bind``)."""

    def measure(self, scan: LaserScan, line: LineFit, v_mps: float) -> Measurement:
        """The distance and angle on ``scan``; ``line`` is this call's virtual wall and
        ``v_mps`` the speed commanded on the previous call."""
        ...


class MeasureStrategy(Protocol):
    """The measure kind (what eq. 12's ``d`` and ``theta`` are)."""

    def bind(self, params: DVWParams, dt_s: float) -> MeasureLaw:
        """A law for one controller with ``params``, called every ``dt_s`` seconds."""
        ...


@dataclass(frozen=True)
class FittedLine:
    """The paper's measure: ``d`` and ``theta`` of the fitted virtual wall."""

    def bind(self, params: DVWParams, dt_s: float) -> MeasureLaw:
        return _FittedLineLaw()


class _FittedLineLaw:
    def measure(self, scan: LaserScan, line: LineFit, v_mps: float) -> Measurement:
        if not line.ok:
            return _NONE
        return Measurement(True, line.distance_m, line.angle_rad)


def side_beams(
    scan: LaserScan, side: float
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Indices, cos and sin of the beams of ``scan`` in the followed half-plane
    (``side * angle >= 0``, angles wrapped to [-pi, pi]), in scan order (shape ``(n,)``
    each). Depends only on ``scan.metadata_key``."""
    angles = scan.angles_rad()
    wrapped = np.arctan2(np.sin(angles), np.cos(angles))
    idx = np.flatnonzero(side * wrapped >= 0.0).astype(np.intp)
    ang = wrapped[idx]
    return idx, np.cos(ang), np.sin(ang)


def nearest_surface(
    xs: npt.NDArray[np.float64],
    ys: npt.NDArray[np.float64],
    probe_x_m: float,
    side: float,
    window: int,
    radius_m: float,
    end_on_tan: float = 1.0,
) -> tuple[float, float]:
    """Distance from the probe ``(probe_x_m, 0)`` (robot frame) to the surface through
    the points nearest to it, and that surface's direction.

    The nearest point ``k`` of ``xs, ys`` (shape ``(n,)``, in scan order, measured
    points only) is found; the points ``k - window .. k + window`` within ``radius_m``
    of it get a total-least-squares line, so range noise averages out over them. The
    distance is the probe's perpendicular distance to that line, and the angle comes
    from the bearing ``phi`` of the line's foot point seen from the probe:
    ``theta = phi - side * pi/2``. For a straight wall beside the robot that is the
    wall's direction; for a wall ahead it is ``-side * pi/2`` (turn away); the sign
    never flips for a line seen end-on, unlike a line's slope.

    A surface seen end-on (the end of a thin wall or a door leaf pointing at the probe)
    gives a line that, extended, passes near the probe, though the surface ends well
    before it: when the foot lies farther beyond the points' extent along the line than
    ``end_on_tan`` times the line's distance from the probe (1: more than 45 degrees off
    the surface's end), the foot is kept at that end, so the distance is the one to the
    surface's end. Nearer to the normal (a probe passing an outer corner), the extended
    line stands, as beside a wall.

    Returns:
        ``(distance_m, theta_rad)``, theta wrapped to ``[-pi, pi]``.
    """
    px = xs - probe_x_m
    k = int(np.argmin(px * px + ys * ys))
    lo = max(0, k - window)
    hi = min(len(xs), k + window + 1)
    wx = px[lo:hi]
    wy = ys[lo:hi]
    near = (wx - px[k]) ** 2 + (wy - ys[k]) ** 2 <= radius_m * radius_m
    wx = wx[near]
    wy = wy[near]
    if len(wx) < 2:
        fx, fy = float(px[k]), float(ys[k])
    else:
        mx = float(wx.mean())
        my = float(wy.mean())
        dx = wx - mx
        dy = wy - my
        phi = 0.5 * math.atan2(2.0 * float(dx @ dy), float(dx @ dx) - float(dy @ dy))
        ux = math.cos(phi)
        uy = math.sin(phi)
        along = dx * ux + dy * uy
        t = -(mx * ux + my * uy)  # the probe's foot on the line, from the points' centre
        lo, hi = float(along.min()), float(along.max())
        over = max(lo - t, t - hi, 0.0)
        if over > end_on_tan * abs(mx * uy - my * ux):
            t = min(max(t, lo), hi)
        fx, fy = mx + t * ux, my + t * uy
    theta = math.atan2(fy, fx) - side * 0.5 * math.pi
    return math.hypot(fx, fy), math.atan2(math.sin(theta), math.cos(theta))


#: A surface whose foot point lies more than this off the followed side, toward the
#: heading, is a wall ahead (the measure then says: turn away).
_AHEAD_RAD = 0.25 * math.pi
#: The outer-corner rule acts only for a wall ahead that crosses the robot's path: its
#: foot point lies less
#: than this many ``d_wall_m`` toward the followed side (a door's far jamb, in line with
#: the followed wall, lies a whole ``d_wall_m`` over, and the robot passes the door).
_EDGE_OFFSET = 0.5
#: More than this many beam steps between two returns (two beams without a return in a
#: row; a single dropout is one) ends the surface beside the robot.
_EDGE_GAP_BEAMS = 2.5


def beside_edge(
    r: npt.NDArray[np.float64], bearing_rad: npt.NDArray[np.float64], ratio: float, max_step_rad: float
) -> npt.NDArray[np.bool_]:
    """Which points belong to the surface beside the robot, up to where it ends ahead.

    ``r`` are the measured ranges of the followed half-plane and ``bearing_rad`` each
    one's bearing off the heading toward the followed side (0 ahead, pi/2 beside, pi
    behind), shape ``(n,)``. Walking from the nearest return toward the heading, the
    surface beside ends at the first step whose range grows by more than ``ratio`` or
    whose bearing jumps by more than ``max_step_rad`` (beams without a return in
    between): an outer corner or a gap, and what lies beyond is another surface; points
    ahead of that step are False, the rest True (all True without such a step). On a
    straight wall one beam step grows the range by ``sin(a) / sin(a - da)``, about 1.1
    at 10 degrees for 1-degree beams, well below a corner's jump.
    """
    keep = np.ones(len(r), dtype=bool)
    if len(r) < 2:
        return keep
    start = bearing_rad[int(np.argmin(r))]
    order = np.flatnonzero(bearing_rad <= start)
    order = order[np.argsort(-bearing_rad[order], kind="stable")]
    rr = r[order]
    bb = bearing_rad[order]
    jumps = np.flatnonzero((rr[1:] > ratio * rr[:-1]) | (bb[:-1] - bb[1:] > max_step_rad))
    if len(jumps):
        keep[order[jumps[0] + 1 :]] = False
    return keep


@dataclass(frozen=True)
class NearestSurface:
    """Distance to the nearest surface on the followed side, from a probe ahead.

    Every beam of the followed half-plane counts (not only the paper's eight), so the
    distance is the one the robot actually keeps. The probe sits ``lookahead_m +
    (lookahead_s + delay_lead * drive_delay_s) * v`` ahead of the axle centre (``v``:
    the last commanded speed; ``drive_delay_s`` from ``DVWParams``): on a straight wall
    the probe's distance is the robot's, turned by the heading error (``d - L
    sin(theta)``, a damping term), and an inner corner reaches the probe ``L`` before it
    reaches the robot, so the turn starts in time. A lookahead of 0 measures from the
    axle centre. A drive that acts ``drive_delay_s`` late has moved ``drive_delay_s * v``
    on before a command takes effect, so the probe leads by that way too; on an ideal
    drive the probe stays short, since a long probe turns too early toward a convex
    surface (it sees a circle of radius ``R`` about ``atan(L / R)`` turned, on top of
    its distance) and anticipates features of a small room that the robot has not
    reached.

    Attributes:
        lookahead_m: the probe's distance ahead at rest, metres (>= 0).
        lookahead_s: how far the probe moves ahead per m/s of speed, seconds (>= 0).
        window_beams: beams on each side of the nearest one in the local line (>= 1).
        window_m: only points within this of the nearest one enter the line, metres.
        edge_ratio: a range step of more than this factor, walking from beside the
            robot toward the heading, ends the surface beside it (``beside_edge``,
            > 1). When the nearest surface is a wall ahead that lies beyond such an
            edge, the surface beside is measured instead: at an outer corner with a
            wall ahead (a corridor turning round a block) the robot turns round the
            corner instead of away from the wall ahead.
        edge_reach_d_wall: that rule acts only while the wall ahead (from the probe)
            and the nearest return (from the axle) both lie within this many
            ``d_wall_m``, so in open space, where neither is being followed, it does
            not; 0 turns the rule off (>= 0).
        end_on_deg: a surface whose end the probe sees more than this off the end's
            normal counts as far as that end (``nearest_surface``), degrees, (0, 90];
            90 always takes the extended line.
        delay_lead: how many of the drive's delays (``DVWParams.drive_delay_s``) the
            probe also leads by, per m/s of speed (>= 0; 0 ignores the delay, 1 covers
            it).
    """

    lookahead_m: float = 0.2
    lookahead_s: float = 0.6
    window_beams: int = 6
    window_m: float = 0.25
    edge_ratio: float = 1.5
    edge_reach_d_wall: float = 1.5
    end_on_deg: float = 45.0
    delay_lead: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            integer = f.name == "window_beams"
            low = 1.0 if integer or f.name == "edge_ratio" else 0.0
            strict = f.name in ("window_m", "edge_ratio", "end_on_deg")
            check_field("measure", f.name, getattr(self, f.name), low=low, strict=strict, integer=integer)
            object.__setattr__(self, f.name, (int if integer else float)(getattr(self, f.name)))
        if self.end_on_deg > 90.0:
            raise ConfigError(f"must be <= 90, got {self.end_on_deg}", field="measure.end_on_deg")

    def bind(self, params: DVWParams, dt_s: float) -> MeasureLaw:
        return _NearestSurfaceLaw(self, params)


class _NearestSurfaceLaw:
    """``nearest_surface`` over the measured beams of the followed half-plane below the
    fit range; not ok with fewer than 3 of them."""

    def __init__(self, ns: NearestSurface, params: DVWParams) -> None:
        self._n = ns
        self._side = params.side_sign
        self._fit_range_m = params.fit_range_m
        self._d_wall_m = params.d_wall_m
        self._lead_s = ns.lookahead_s + ns.delay_lead * params.drive_delay_s
        # tan(90 deg) is 1.6e16: no end is ever that far off
        self._end_on_tan = math.tan(math.radians(ns.end_on_deg))
        self._key: tuple[float, float, int] | None = None
        self._beams: tuple[npt.NDArray[np.intp], npt.NDArray[np.float64], npt.NDArray[np.float64]] = (
            np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0)
        )
        self._beam_side: npt.NDArray[np.float64] = np.zeros(0)

    def measure(self, scan: LaserScan, line: LineFit, v_mps: float) -> Measurement:
        n = self._n
        if scan.metadata_key != self._key:
            self._beams = side_beams(scan, self._side)
            # the bearing off the heading toward the followed side: 0 ahead, pi/2 beside
            self._beam_side = self._side * np.arctan2(self._beams[2], self._beams[1])
            self._key = scan.metadata_key
        idx, cos, sin = self._beams
        r = scan.ranges_m[idx]
        ok = np.isfinite(r) & (r >= scan.range_min_m) & (r <= scan.range_max_m) & (r < self._fit_range_m)
        if np.count_nonzero(ok) < 3:
            return _NONE
        r = r[ok]
        xs = r * cos[ok]
        ys = r * sin[ok]
        side = self._side
        probe = n.lookahead_m + self._lead_s * v_mps
        d, theta = nearest_surface(xs, ys, probe, side, n.window_beams, n.window_m, self._end_on_tan)
        if self._round_corner(r, d, theta):
            keep = beside_edge(r, self._beam_side[ok], n.edge_ratio, _EDGE_GAP_BEAMS * abs(scan.angle_increment_rad))
            if 3 <= np.count_nonzero(keep) < len(r):
                px = xs - probe
                k = int(np.argmin(px * px + ys * ys))
                if not keep[k]:
                    d, theta = nearest_surface(
                        xs[keep], ys[keep], probe, side, n.window_beams, n.window_m, self._end_on_tan
                    )
        return Measurement(True, d, theta, probe)

    def _round_corner(self, r: npt.NDArray[np.float64], d: float, theta: float) -> bool:
        """Whether the outer-corner rule may look at this measurement (``NearestSurface``):
        a wall ahead of the probe that crosses the path, and both it and the nearest
        return within ``edge_reach_d_wall`` wall distances."""
        side = self._side
        reach = self._n.edge_reach_d_wall * self._d_wall_m
        # the foot point's offset toward the followed side, seen from the probe
        offset_m = side * d * math.sin(theta + side * 0.5 * math.pi)
        return (
            -side * theta > _AHEAD_RAD
            and d < reach
            and offset_m < _EDGE_OFFSET * self._d_wall_m
            and float(r.min()) < reach
        )

