"""Differential-drive robot: parameters, actuation (delay, limits, slip), exact arcs, collisions.

Everything below ``RobotParams`` is a pure function of floats and numpy arrays written
in the numba subset (``math``, scalar arithmetic, array indexing, tuples). The plain
simulation's ``Stepper`` calls them as Python; the compiled episode
(``wallfollow.runs.compiled``) compiles the *same* functions, so the two paths cannot
drift apart.

Frames and units: world frame (REP 103), x and y in metres, yaw in radians CCW from +x;
v in m/s (forward positive), w in rad/s (CCW positive), wheel speeds in m/s.

Actuation pipeline, once per control step (see ``actuate``):

1. **delay**: the command issued at ``t_k`` reaches the motors at ``t_k + delay_s``,
   a FIFO of ``delay_steps(delay_s, dt_s)`` control steps (the delay is rounded to the
   nearest whole step, halves up; before ``t = delay_s`` the motors get zero);
2. **wheel speed limit**: ``v_l = v - w b / 2``, ``v_r = v + w b / 2`` (paper eq. 10-11);
   if either exceeds ``wheel_speed_max_mps`` both are scaled by the same factor, which
   keeps the path curvature ``w / v``;
3. **wheel acceleration limit**: the change of the wheel speeds since the last step is
   scaled (both wheels by one factor) so that neither changes by more than
   ``wheel_accel_max_mps2 * dt_s``; from standstill the robot therefore ramps up along
   the commanded curvature. Wheel speeds are held constant over a step (zero-order
   hold), which is what keeps the arc integration exact;
4. **slip**: each wheel's ground speed is its motor speed times ``1 + slip_sigma * n``
   with ``n ~ N(0, 1)`` drawn from the ``rng`` (left, then right) once per step. The
   motor state that the acceleration limit remembers is the speed before slip.

Collisions: the body is a circle of ``body_radius_m`` around the axle centre. ``advance``
moves it by conservative advancement: with clearance ``c`` (distance from the centre to
the nearest surface minus the radius) the centre can travel a path length ``c`` without
touching anything (the distance function is 1-Lipschitz), so it advances by ``c`` and
repeats. Below ``CONTACT_TOL_M`` it is in contact: it stops there, unless the motion
leads away from every surface it touches (``spatial_index.escape_length``). Turning on
the spot never collides (the body is round). The distances come from the world's grid
(``wallfollow.sim.spatial_index``): compiled kernels, in the plain loop too, that give
exactly the floats of a pass over every segment.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import float_of
from ..errors import ConfigError
from .geometry import min_distance_to_walls_loop, point_segment_distance_scalar
from .spatial_index import SegmentGrid, escape_length, min_distance

__all__ = [
    "CONTACT_TOL_M",
    "KERNELS",
    "MAX_ADVANCE_ITERATIONS",
    "RobotParams",
    "actuate",
    "advance",
    "arc_pose",
    "clearance",
    "delay_push",
    "delay_steps",
    "limit_wheel_accel",
    "scale_to_wheel_limit",
    "side_wall_distance",
    "wrap_yaw",
]

CONTACT_TOL_M = 1e-6
"""Clearance (m) below which the body counts as touching a surface."""

MAX_ADVANCE_ITERATIONS = 1000
"""Bound on conservative-advancement iterations per call. A step that is still not done
after that many advances is creeping along within microns of a surface (each advance
covers the current clearance), and counts as a contact at the point reached."""

# Surfaces closer than this (m) take part in the "moving away from every touching
# surface" test when the body is in contact; everything farther bounds the escape.
_ESCAPE_BAND_M = 1e-4
_MARGIN_M = 0.5 * CONTACT_TOL_M
_TWO_PI = 2.0 * math.pi


# ---------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class RobotParams:
    """A differential-drive robot.

    Attributes:
        axle_m: distance between the wheels ``b``, metres (paper: 0.3).
        body_radius_m: radius of the round body used for collisions, metres. 0.2 m by
            default: a 0.3 m axle with wheels and a shell, and below the paper's
            r_safe = 0.3 m, so the speed law (8) stops the robot before its body
            touches anything straight ahead.
        wheel_speed_max_mps: top speed of each wheel, m/s; ``inf`` (the default, as in
            the paper's simulation) means no limit.
        wheel_accel_max_mps2: largest change of a wheel's speed per second, m/s^2;
            ``inf`` means none.
        delay_s: actuation delay, seconds, from a command being issued to the motors
            applying it (rounded to whole control steps, see ``delay_steps``).
        slip_sigma: wheel slip noise, dimensionless: the standard deviation of the
            relative error of each wheel's ground speed per control step (0.02 = 2 %).

    Raises:
        ConfigError: naming the field, for a non-number, NaN, a non-positive axle,
            radius or limit, a negative or infinite delay or slip.
    """

    axle_m: float = 0.3
    body_radius_m: float = 0.2
    wheel_speed_max_mps: float = math.inf
    wheel_accel_max_mps2: float = math.inf
    delay_s: float = 0.0
    slip_sigma: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = float_of(getattr(self, f.name), f.name, allow_inf=True)
            object.__setattr__(self, f.name, value)
        for name in ("axle_m", "body_radius_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"must be a finite number > 0, got {value}", field=name)
        for name in ("wheel_speed_max_mps", "wheel_accel_max_mps2"):
            value = getattr(self, name)
            if not value > 0.0:
                raise ConfigError(f"must be > 0 (inf for no limit), got {value}", field=name)
        for name in ("delay_s", "slip_sigma"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"must be a finite number >= 0, got {value}", field=name)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, source: str | None = None) -> RobotParams:
        """Build from a mapping (e.g. a YAML section), rejecting unknown keys.

        Raises:
            ConfigError: with ``source`` and the offending key as ``field``.
        """
        if not isinstance(data, Mapping):
            raise ConfigError(f"expected a mapping, got {type(data).__name__}", source=source)
        known = {f.name for f in fields(cls)}
        for key in data:
            if key not in known:
                raise ConfigError(
                    f"unknown key; expected one of {', '.join(sorted(known))}",
                    source=source,
                    field=str(key),
                )
        try:
            return cls(**dict(data))
        except ConfigError as err:
            raise ConfigError(err.message, source=source, field=err.field) from None

    def delay_steps(self, dt_s: float) -> int:
        """The actuation delay in whole control steps of ``dt_s`` (see ``delay_steps``)."""
        return delay_steps(self.delay_s, dt_s)


def delay_steps(delay_s: float, dt_s: float) -> int:
    """``delay_s / dt_s`` rounded to the nearest integer, halves up.

    A tolerance of 1e-9 steps absorbs binary rounding (``0.3 / 0.1`` is 2.9999999999999996
    and means 3 steps).
    """
    return int(math.floor(delay_s / dt_s + 0.5 + 1e-9))


# ---------------------------------------------------------------------- kinematics
def wrap_yaw(yaw_rad: float) -> float:
    """``yaw_rad`` wrapped into ``[-pi, pi)``."""
    return yaw_rad - _TWO_PI * math.floor((yaw_rad + math.pi) / _TWO_PI)


def arc_pose(
    x_m: float, y_m: float, yaw_rad: float, v_mps: float, w_radps: float, tau_s: float
) -> tuple[float, float, float]:
    """Exact pose after driving ``(v, w)`` for ``tau_s`` seconds from ``(x, y, yaw)``.

    The centre moves on a circle of radius ``v / w``; the chord has length
    ``2 (v / w) sin(w tau / 2) = v tau sinc(w tau / 2)`` and points along
    ``yaw + w tau / 2``. Writing it with ``sinc`` (a series below 1e-3 rad) makes the
    straight-line limit ``w -> 0`` exact and free of any division by ``w``.

    Returns:
        ``(x_m, y_m, yaw_rad)``; the yaw is not wrapped.
    """
    half = 0.5 * w_radps * tau_s
    if abs(half) < 1e-3:
        h2 = half * half
        # sin(u)/u = 1 - u^2/6 + u^4/120 - ...; the next term is below 2e-22 here.
        sinc = 1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)
    else:
        sinc = math.sin(half) / half
    chord = v_mps * tau_s * sinc
    heading = yaw_rad + half
    return x_m + chord * math.cos(heading), y_m + chord * math.sin(heading), yaw_rad + 2.0 * half


def scale_to_wheel_limit(
    v_left_mps: float, v_right_mps: float, wheel_speed_max_mps: float
) -> tuple[float, float]:
    """Scale both wheel speeds by one factor so neither exceeds the limit in magnitude.

    One factor for both wheels keeps their ratio, hence the curvature ``w / v`` of the
    path; only the speed along it drops.
    """
    top = max(abs(v_left_mps), abs(v_right_mps))
    if top > wheel_speed_max_mps:
        k = wheel_speed_max_mps / top
        return v_left_mps * k, v_right_mps * k
    return v_left_mps, v_right_mps


def limit_wheel_accel(
    v_left_mps: float,
    v_right_mps: float,
    prev_left_mps: float,
    prev_right_mps: float,
    max_change_mps: float,
) -> tuple[float, float]:
    """Limit the change from the previous wheel speeds to ``max_change_mps`` per wheel.

    The change vector ``(dl, dr)`` is scaled by one factor (not clipped per wheel), so
    the wheels keep the commanded ratio of their changes: from standstill the robot
    follows the commanded curvature while it speeds up. ``max_change_mps`` is
    ``wheel_accel_max_mps2 * dt_s`` (``inf`` for no limit).
    """
    dl = v_left_mps - prev_left_mps
    dr = v_right_mps - prev_right_mps
    top = max(abs(dl), abs(dr))
    if top > max_change_mps:
        k = max_change_mps / top
        return prev_left_mps + dl * k, prev_right_mps + dr * k
    return v_left_mps, v_right_mps


def delay_push(
    fifo: NDArray[np.float64], head: int, v_mps: float, w_radps: float
) -> tuple[float, float, int]:
    """Push a command into the delay FIFO and pop the one issued ``len(fifo)`` steps ago.

    Args:
        fifo: ``(n, 2)`` ring buffer of ``(v, w)`` commands, modified in place;
            ``n = 0`` means no delay. Start it as zeros (the robot was at rest).
        head: index of the oldest entry.

    Returns:
        ``(v_out, w_out, new_head)``.
    """
    n = fifo.shape[0]
    if n == 0:
        return v_mps, w_radps, head
    v_out = fifo[head, 0]
    w_out = fifo[head, 1]
    fifo[head, 0] = v_mps
    fifo[head, 1] = w_radps
    return v_out, w_out, (head + 1) % n


def actuate(
    v_cmd_mps: float,
    w_cmd_radps: float,
    fifo: NDArray[np.float64],
    head: int,
    wheels: NDArray[np.float64],
    axle_m: float,
    wheel_speed_max_mps: float,
    max_change_mps: float,
    slip_sigma: float,
    rng: np.random.Generator,
) -> tuple[float, float, int]:
    """One control step of actuation: delay, wheel speed limit, acceleration limit, slip.

    Args:
        v_cmd_mps, w_cmd_radps: the command issued now.
        fifo, head: the delay FIFO (see ``delay_push``), updated in place.
        wheels: shape ``(2,)`` motor speeds ``(left, right)`` of the last step, m/s,
            updated in place (before slip).
        axle_m: wheel separation ``b``, metres.
        wheel_speed_max_mps: wheel speed limit (``inf`` for none).
        max_change_mps: ``wheel_accel_max_mps2 * dt_s`` (``inf`` for none).
        slip_sigma: relative wheel slip noise; ``rng`` is only drawn from when > 0.
        rng: the episode's generator (two ``standard_normal`` draws when slipping).

    Returns:
        ``(v_mps, w_radps, new_head)``: the twist the robot really drives this step.
    """
    v, w, head = delay_push(fifo, head, v_cmd_mps, w_cmd_radps)
    half = 0.5 * w * axle_m
    vl, vr = scale_to_wheel_limit(v - half, v + half, wheel_speed_max_mps)
    vl, vr = limit_wheel_accel(vl, vr, wheels[0], wheels[1], max_change_mps)
    wheels[0] = vl
    wheels[1] = vr
    if slip_sigma > 0.0:
        vl = vl * (1.0 + slip_sigma * rng.standard_normal())
        vr = vr * (1.0 + slip_sigma * rng.standard_normal())
    return 0.5 * (vl + vr), (vr - vl) / axle_m, head


# ---------------------------------------------------------------------- collisions
def clearance(
    x_m: float,
    y_m: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    body_radius_m: float,
) -> float:
    """Distance (m) from the body's rim to the nearest wall or circle surface: the
    distance from the centre ``(x, y)`` minus the radius (``inf`` in an empty world).

    ``segments`` is a C-contiguous ``(M, 4)`` and ``circles`` a ``(K, 3)`` float64 array.
    A pass over every item, for one-off checks; the step asks the world's grid
    (``spatial_index.side_and_min_distance``, and ``min_distance`` inside ``advance``),
    which gives the same float.
    """
    return min_distance_to_walls_loop(x_m, y_m, segments, circles) - body_radius_m


def advance(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    v_mps: float,
    w_radps: float,
    duration_s: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
    body_radius_m: float,
    start_clearance_m: float = math.nan,
) -> tuple[float, float, float, float, bool]:
    """Drive ``(v, w)`` for up to ``duration_s`` without the body passing through a wall.

    ``grid`` is ``spatial_index.build_grid(segments, circles)``.

    ``start_clearance_m``: ``clearance`` at the start pose when the caller already has
    it (the stepper measures every pose for the trace), so it is not computed twice per
    step; NaN (the default) computes it here.

    Conservative advancement along the exact arc (see the module docstring): each
    iteration moves the centre by a path length equal to the current clearance
    (less half of ``CONTACT_TOL_M``), so the clearance never goes negative; it stops when the time is used up, or in
    contact (clearance below ``CONTACT_TOL_M`` and not moving away from it), or after
    ``MAX_ADVANCE_ITERATIONS`` advances. In contact the robot stays at the contact
    point for the rest of the step (it does not turn either: it is stuck against the
    surface).

    Returns:
        ``(x_m, y_m, yaw_rad, moved_s, blocked)``: the pose reached, the time it drove
        (``duration_s`` unless blocked) and whether it was stopped by a contact. The
        path length driven is ``|v| * moved_s``.
    """
    speed = abs(v_mps)
    if speed == 0.0 or duration_s <= 0.0:
        # A round body turning on the spot sweeps no new area.
        if duration_s <= 0.0:
            return x_m, y_m, yaw_rad, 0.0, False
        return x_m, y_m, yaw_rad + w_radps * duration_s, duration_s, False
    done = 0.0
    for it in range(MAX_ADVANCE_ITERATIONS):
        remaining = duration_s - done
        if it == 0 and start_clearance_m == start_clearance_m:
            c = start_clearance_m
        else:
            c = min_distance(x_m, y_m, segments, circles, grid) - body_radius_m
        if c >= CONTACT_TOL_M:
            # Half the tolerance short of the surface: a head-on advance then ends at
            # clearance 5e-7 m instead of at 0, where rounding could make it negative.
            length = c - _MARGIN_M
        else:
            length = escape_length(
                x_m, y_m, yaw_rad, v_mps, w_radps, segments, circles, grid, body_radius_m, _ESCAPE_BAND_M, _MARGIN_M
            )
            if length <= 0.0:
                return x_m, y_m, yaw_rad, done, True
        # As a Python float, a huge length / a subnormal speed is inf (then tau >= remaining,
        # as it should be) without numpy's overflow warning; compiled, float() is a no-op.
        tau = float(length) / speed
        if tau >= remaining:
            x_m, y_m, yaw_rad = arc_pose(x_m, y_m, yaw_rad, v_mps, w_radps, remaining)
            return x_m, y_m, yaw_rad, duration_s, False
        x_m, y_m, yaw_rad = arc_pose(x_m, y_m, yaw_rad, v_mps, w_radps, tau)
        done += tau
    return x_m, y_m, yaw_rad, done, True


# ---------------------------------------------------------------------- ground truth
def side_wall_distance(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    side_sign: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
) -> float:
    """Exact distance (m) from the centre to the nearest surface on one side of the robot.

    Only the geometry in the robot-frame half-plane ``side_sign * y_r >= 0`` counts
    (``side_sign = -1``: the right side, ``y_r <= 0``; ``+1``: the left side), where
    ``y_r`` is the lateral coordinate (REP 103: y left). Segments are clipped to the
    half-plane; for a circle the nearest rim point is used when it lies in the
    half-plane, otherwise the nearest end of the rim's arc inside it (the distance
    along a rim has a single minimum, so on an arc without it the minimum sits at an
    end). ``inf`` when nothing lies on that side.

    A pass over every item; the step asks the world's grid
    (``spatial_index.side_and_min_distance``), which gives the same float.
    """
    # Unit normal pointing into the followed half-plane.
    nx = -side_sign * math.sin(yaw_rad)
    ny = side_sign * math.cos(yaw_rad)
    best = math.inf
    for i in range(segments.shape[0]):
        ax = segments[i, 0]
        ay = segments[i, 1]
        bx = segments[i, 2]
        by = segments[i, 3]
        sa = (ax - x_m) * nx + (ay - y_m) * ny
        sb = (bx - x_m) * nx + (by - y_m) * ny
        if sa < 0.0 and sb < 0.0:
            continue
        if sa < 0.0:
            t = sa / (sa - sb)
            ax = ax + t * (bx - ax)
            ay = ay + t * (by - ay)
        elif sb < 0.0:
            t = sb / (sb - sa)
            bx = bx + t * (ax - bx)
            by = by + t * (ay - by)
        d = point_segment_distance_scalar(x_m, y_m, ax, ay, bx, by)
        if d < best:
            best = d
    hx = math.cos(yaw_rad)
    hy = math.sin(yaw_rad)
    for k in range(circles.shape[0]):
        cx = circles[k, 0]
        cy = circles[k, 1]
        r = circles[k, 2]
        ex = x_m - cx
        ey = y_m - cy
        dc = math.hypot(ex, ey)
        if dc == 0.0:
            d = r  # centred in the circle: half of the rim is on each side
        else:
            qx = cx + r * ex / dc
            qy = cy + r * ey / dc
            if (qx - x_m) * nx + (qy - y_m) * ny >= 0.0:
                d = abs(dc - r)
            else:
                # Rim points on the boundary line x + lam * h: lam^2 + 2 lam (h.e) + |e|^2 - r^2 = 0;
                # they lie on a line through the centre, so their distance is |lam|.
                he = hx * ex + hy * ey
                disc = he * he - (dc * dc - r * r)
                if disc < 0.0:
                    continue  # the whole circle is on the other side
                root = math.sqrt(disc)
                d = min(abs(-he - root), abs(-he + root))
        if d < best:
            best = d
    return best


KERNELS = (
    wrap_yaw,
    arc_pose,
    scale_to_wheel_limit,
    limit_wheel_accel,
    delay_push,
    actuate,
    clearance,
    advance,
    side_wall_distance,
)
"""The numba-subset functions above, for the compiled episode to compile."""
