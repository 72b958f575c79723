"""The control step, written once: actuate -> drive -> contact -> lap -> scan pose.

``Stepper`` is the one Python implementation of a simulated control step; the plain
loop (``Simulation.run``) and the Gymnasium env (``WallFollowEnv.step``) both drive the
robot through it, and the compiled episode (``wallfollow.runs.compiled``) calls the same
numba-subset functions (``KERNELS`` here, ``robot.KERNELS``, ``lap.gate_crossing``).

One step ``k`` (from ``t_k = k * dt_s`` to ``t_k+1``), in this order:

1. the command goes through ``robot.actuate`` (delay FIFO, wheel speed limit,
   acceleration limit, slip: two normals from the episode's ``rng`` when slipping);
   with a ``FaultInjector``, its ``on_command`` hook alters the command before that and
   its ``on_drive`` hook the twist after it;
2. ``move_step`` does the rest: ``next_scan`` finds the scan due during the step and
   its time ``tau`` after ``t_k``; ``drive_step`` drives the twist along the exact arc
   with collision checks (``robot.advance``), split at ``tau`` (the same twist on both
   sides, so the motion is unchanged) to give the pose where that scan is taken, and
   tests the lap gate on the step's chord; a blocked step zeroes the motor speeds;
   ``contact_update`` decides whether a contact is a new collision; ``measure`` gives
   the true wall distance and the clearance at the new pose, which the next step
   records and hands to ``advance`` (so each pose is measured once).

Scans are at ``t_j = j * scan_period_s``. A scan at exactly ``t_k`` is already
available to step ``k``; a lidar slower than the loop leaves steps with no scan due, a
lidar faster than the loop is only simulated at the newest scan before each step. Scan
times compare with a tolerance of 1e-9 periods, so that e.g. ``3 * 0.1`` counts as
``0.3``.

Collisions: ``robot.advance`` stops the body at the contact point. A collision is new
when a step is blocked while the robot was not already in contact; the robot stays in
contact (turning on the spot, pushing again) until a step ends with the body more than
``CONTACT_RELEASE_M`` (1 mm) clear of every surface.

Laps: the first forward crossing of the start gate (``lap.gate_crossing``) after
``lap.LAP_MIN_DISTANCE_M`` of path sets the lap time, interpolated along the step; later
crossings are not tested.

The stepper takes plain numbers that its callers have already checked (``Simulation``
and the env validate their arguments where they enter).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .lap import GATE_HALF_WIDTH_M, LAP_MIN_DISTANCE_M, gate_crossing
from .pose import Pose
from .robot import RobotParams, actuate, advance, arc_pose, wrap_yaw
from .spatial_index import SegmentGrid, build_grid, side_and_min_distance

__all__ = [
    "CONTACT_RELEASE_M",
    "KERNELS",
    "StepResult",
    "Stepper",
    "contact_update",
    "drive_step",
    "measure",
    "move_step",
    "next_scan",
    "num_steps",
    "scan_index_at",
]

CONTACT_RELEASE_M = 1e-3
"""Clearance (m) the body must regain before a new contact counts as a new collision."""

# Tolerance, in scan periods, of "a scan at t_j is available at t_k" (binary rounding).
_SCAN_TOL = 1e-9
# Tolerance, in control steps, of duration_s / dt_s (so 30.0 / 0.1 gives 300 steps).
_STEP_TOL = 1e-9
# A part of a step shorter than this many control steps is driven without a collision
# query (see drive_step).
_SUBSTEP_TOL = 1e-9


# ---------------------------------------------------------------------- kernels
def num_steps(duration_s: float, dt_s: float) -> int:
    """Control steps in ``duration_s``: ``floor(duration_s / dt_s)`` up to 1e-9 steps."""
    return int(math.floor(duration_s / dt_s + _STEP_TOL))


def scan_index_at(t_s: float, scan_period_s: float) -> int:
    """Index ``j`` of the newest scan at or before ``t_s`` (scans at ``j * period``)."""
    return int(math.floor(t_s / scan_period_s + _SCAN_TOL))


def next_scan(k: int, dt_s: float, scan_period_s: float, last_j: int) -> tuple[int, float]:
    """The scan due during control step ``k`` and where it falls in the step.

    Returns:
        ``(j, tau_s)``: ``j`` the newest scan index at or before ``t_k+1``; when
        ``j > last_j`` (a new scan), ``tau_s`` in ``[0, dt_s]`` is its time after
        ``t_k``, else ``tau_s = dt_s`` (no split).
    """
    j = scan_index_at((k + 1) * dt_s, scan_period_s)
    tau = dt_s
    if j > last_j:
        tau = min(max(j * scan_period_s - k * dt_s, 0.0), dt_s)
    return j, tau


def drive_step(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    s_m: float,
    v_mps: float,
    w_radps: float,
    dt_s: float,
    tau_scan_s: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
    body_radius_m: float,
    check_lap: bool,
    gate_x_m: float,
    gate_y_m: float,
    gate_yaw_rad: float,
    start_clearance_m: float = math.nan,
) -> tuple[float, float, float, float, float, bool, float, float, float, float]:
    """Drive one control step of ``(v, w)``, split at ``tau_scan_s`` for a scan.

    The same twist drives both parts (``robot.advance``, collision-checked); a contact
    in the first part ends the step there; a second part shorter than ``1e-9 dt_s`` (the
    rounding of a scan time) is driven without a collision query. The lap gate is tested
    on the step's chord when ``check_lap``. ``start_clearance_m``: the clearance at the
    start pose, when the caller has it (``robot.advance``).

    Returns:
        ``(x1, y1, yaw1, s1, moved_s, blocked, sx, sy, syaw, lap_fraction)``: the pose
        at the end (yaw wrapped), the path length then, the time driven, whether a
        contact stopped it, the pose at ``tau_scan_s`` (where the scan is taken), and
        ``gate_crossing``'s fraction (``-1.0``: no lap completed).
    """
    x1, y1, yaw1, moved, blocked = advance(
        x_m, y_m, yaw_rad, v_mps, w_radps, tau_scan_s, segments, circles, grid, body_radius_m, start_clearance_m
    )
    sx = x1
    sy = y1
    syaw = yaw1
    if not blocked and tau_scan_s < dt_s:
        rest = dt_s - tau_scan_s
        if rest < _SUBSTEP_TOL * dt_s:
            # A rounding remainder ((k + 1) * 0.1 - k * 0.1 falls short of 0.1 by 1e-17):
            # the first part ended at least advance's half-tolerance margin (5e-7 m) clear,
            # far more than the body moves in it, so it needs no query. The arc is the
            # one advance would drive, so the pose is the same float.
            x1, y1, yaw1 = arc_pose(x1, y1, yaw1, v_mps, w_radps, rest)
            moved += rest
        else:
            x1, y1, yaw1, moved2, blocked = advance(
                x1, y1, yaw1, v_mps, w_radps, rest, segments, circles, grid, body_radius_m
            )
            moved += moved2
    s1 = s_m + abs(v_mps) * moved
    f = -1.0
    if check_lap:
        f = gate_crossing(
            x_m, y_m, s_m, x1, y1, s1, gate_x_m, gate_y_m, gate_yaw_rad, GATE_HALF_WIDTH_M, LAP_MIN_DISTANCE_M
        )
    return x1, y1, wrap_yaw(yaw1), s1, moved, blocked, sx, sy, syaw, f


def contact_update(blocked: bool, in_contact: bool, clearance_m: float) -> tuple[bool, bool]:
    """Bookkeeping of contacts after a step: ``(new_collision, in_contact)``.

    ``clearance_m`` is the body's clearance at the pose the step ended at. A collision
    is new when a step is blocked while the robot was not already in contact; it stays
    in contact until a step ends more than ``CONTACT_RELEASE_M`` clear.
    """
    if blocked:
        return not in_contact, True
    if in_contact and clearance_m > CONTACT_RELEASE_M:
        return False, False
    return False, in_contact


def measure(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    side_sign: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
    body_radius_m: float,
) -> tuple[float, float]:
    """``(true_wall_dist_m, clearance_m)`` at a pose: the distance to the nearest surface
    on the followed side (``side_sign``: -1 right, +1 left; ``robot.side_wall_distance``)
    and the body's clearance (``robot.clearance``), both from one search of the world's
    ``grid`` (``spatial_index.side_and_min_distance``)."""
    side_m, nearest_m = side_and_min_distance(x_m, y_m, yaw_rad, side_sign, segments, circles, grid)
    return side_m, nearest_m - body_radius_m


def move_step(
    k: int,
    x_m: float,
    y_m: float,
    yaw_rad: float,
    s_m: float,
    clearance_m: float,
    v_mps: float,
    w_radps: float,
    wheels: NDArray[np.float64],
    in_contact: bool,
    lap_time_s: float,
    last_scan: int,
    dt_s: float,
    scan_period_s: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
    grid: SegmentGrid,
    body_radius_m: float,
    side_sign: float,
    gate_x_m: float,
    gate_y_m: float,
    gate_yaw_rad: float,
) -> tuple[float, float, float, float, float, float, bool, bool, bool, float, float, bool, int, float, float, float, float]:
    """Step ``k`` after actuation: drive the twist ``(v, w)`` and keep the books.

    Args:
        k: the step index (``t_k = k * dt_s``).
        x_m, y_m, yaw_rad, s_m: pose and path length at ``t_k``.
        clearance_m: ``clearance`` at that pose (``measure``).
        v_mps, w_radps: the twist the robot drives (``robot.actuate``'s output).
        wheels: the motor speeds ``robot.actuate`` keeps; zeroed when the step is
            blocked.
        in_contact: whether the robot was in contact before the step.
        lap_time_s: the first lap's time, NaN while no lap is complete (the gate is
            only tested then).
        last_scan: index of the newest scan taken so far.
        dt_s, scan_period_s: control and scan periods, seconds.
        segments, circles, grid, body_radius_m: the world, its
            ``spatial_index.build_grid`` and the body.
        side_sign: the followed side, -1 right, +1 left.
        gate_x_m, gate_y_m, gate_yaw_rad: the start gate (the start pose).

    Returns:
        ``(x1, y1, yaw1, s1, true_wall_dist1, clearance1, blocked, new_collision,
        in_contact, contact_t_s, lap_time_s, lap_now, last_scan, scan_x, scan_y,
        scan_yaw, scan_stamp_s)``: the pose at ``t_k+1`` (yaw wrapped), its path
        length and measurements, whether a contact stopped the step and whether it is
        a new collision (at time ``contact_t_s`` and the end pose), the contact state,
        the lap time (``lap_now``: this step completed the first lap), and the newest
        scan index by ``t_k+1``: when it is above the ``last_scan`` given, that scan is
        due, taken at the scan pose (yaw not wrapped) and stamped ``scan_stamp_s``.
    """
    t = k * dt_s
    j, tau = next_scan(k, dt_s, scan_period_s, last_scan)
    x1, y1, yaw1, s1, moved, blocked, sx, sy, syaw, f = drive_step(
        x_m, y_m, yaw_rad, s_m, v_mps, w_radps, dt_s, tau, segments, circles, grid, body_radius_m,
        lap_time_s != lap_time_s, gate_x_m, gate_y_m, gate_yaw_rad, clearance_m,
    )  # fmt: skip
    if blocked:
        wheels[0] = 0.0
        wheels[1] = 0.0
    true_d1, clear1 = measure(x1, y1, yaw1, side_sign, segments, circles, grid, body_radius_m)
    new_hit, in_contact = contact_update(blocked, in_contact, clear1)
    lap_now = f >= 0.0
    if lap_now:
        lap_time_s = t + f * dt_s
    return (
        x1, y1, yaw1, s1, true_d1, clear1, blocked, new_hit, in_contact, t + moved,
        lap_time_s, lap_now, j, sx, sy, syaw, j * scan_period_s,
    )  # fmt: skip


KERNELS = (scan_index_at, next_scan, drive_step, contact_update, measure, move_step)
"""The numba-subset functions above, for the compiled episode to compile."""


# ---------------------------------------------------------------------- the stepper
class StepResult(NamedTuple):
    """What one ``Stepper.step`` did.

    Attributes:
        v_mps, w_radps: the twist the robot really drove (after the delay, the wheel
            limits, the slip and any drive fault; before a contact cut the step short).
        pose: the pose at the end of the step (yaw wrapped into ``[-pi, pi)``).
        s_m: cumulative path length then, metres.
        true_wall_dist_m, clearance_m: ``measure`` at that pose.
        blocked: a contact stopped the step (the pose is the contact point).
        new_collision: the contact is a new collision (see the module docstring).
        lap_completed: this step completed the first lap.
        lap_time_s: the first lap's time, None while no lap is complete.
        scan_due: a new scan falls in this step (or at its end), to be taken at
            ``scan_pose`` and stamped ``scan_stamp_s``; the stepper counts it as taken.
        scan_pose: the pose at the scan's time (yaw not wrapped); the end pose when no
            scan is due.
        scan_stamp_s: the due scan's time, seconds.
    """

    v_mps: float
    w_radps: float
    pose: Pose
    s_m: float
    true_wall_dist_m: float
    clearance_m: float
    blocked: bool
    new_collision: bool
    lap_completed: bool
    lap_time_s: float | None
    scan_due: bool
    scan_pose: Pose
    scan_stamp_s: float


class Stepper:
    """One robot in one world, stepped one control step at a time (see the module
    docstring).

    Args:
        segments, circles: the world as C-contiguous ``(M, 4)`` and ``(K, 3)`` float64
            arrays (``simulation.world_arrays``).
        robot: the ``RobotParams``.
        dt_s: control period, seconds (> 0).
        scan_period_s: time between scans, seconds (> 0).
        side_sign: the followed side for the true wall distance, -1.0 right, +1.0 left
            (``wallfollow.side.side_sign``).
        grid: the spatial index of ``segments`` and ``circles`` for every geometry query
            of the steps (attribute ``grid``; ``world.grid_of`` gives a ``World``'s own),
            or None to build it here (``spatial_index.build_grid``).

    The arguments are not checked again here: ``Simulation`` and the env check them
    where they enter.
    """

    def __init__(
        self,
        segments: NDArray[np.float64],
        circles: NDArray[np.float64],
        robot: RobotParams,
        *,
        dt_s: float,
        scan_period_s: float,
        side_sign: float,
        grid: SegmentGrid | None = None,
    ) -> None:
        self.segments = segments
        self.circles = circles
        self.grid = grid if grid is not None else build_grid(segments, circles)
        self.robot = robot
        self.dt_s = dt_s
        self.scan_period_s = scan_period_s
        self.side_sign = side_sign
        self._delay_steps = robot.delay_steps(dt_s)
        self._max_change = robot.wheel_accel_max_mps2 * dt_s
        self._rng: np.random.Generator | None = None

    def reset(self, start: Pose, rng: np.random.Generator, *, injector: Any = None) -> None:
        """Start an episode at ``start`` (a free pose, e.g. ``simulation.validate_start``'s),
        at rest, with the lap gate there.

        Args:
            start: the start pose; also the lap gate.
            rng: the episode's generator, for the wheel slip.
            injector: a ``faults.FaultInjector`` (or anything with its ``on_command``
                and ``on_drive`` hooks) acting on every step, or None.
        """
        self._fifo = np.zeros((self._delay_steps, 2))
        self._head = 0
        self._wheels = np.zeros(2)
        self._x, self._y, self._yaw = start
        self._gate = start
        self._s = 0.0
        self._k = 0
        self._last_scan = 0
        self._in_contact = False
        self._lap_time = math.nan
        self._collisions: list[tuple[float, float, float]] = []
        self._rng = rng
        self._injector = injector
        self._true_d, self._clear = measure(
            self._x, self._y, self._yaw, self.side_sign, self.segments, self.circles, self.grid,
            self.robot.body_radius_m,
        )  # fmt: skip

    def step(self, v_cmd_mps: float, w_cmd_radps: float) -> StepResult:
        """Apply the command issued at ``t_k`` for one control step.

        Raises:
            RuntimeError: before the first ``reset``.
        """
        rng = self._rng
        if rng is None:
            raise RuntimeError("call Stepper.reset(start, rng) before step()")
        rp = self.robot
        inj = self._injector
        if inj is not None:
            v_cmd_mps, w_cmd_radps = inj.on_command(v_cmd_mps, w_cmd_radps)
        v, w, self._head = actuate(
            v_cmd_mps, w_cmd_radps, self._fifo, self._head, self._wheels, rp.axle_m, rp.wheel_speed_max_mps,
            self._max_change, rp.slip_sigma, rng,
        )  # fmt: skip
        if inj is not None:
            v, w = inj.on_drive(v, w)
        gx, gy, gyaw = self._gate
        (
            x, y, yaw, s, self._true_d, self._clear, blocked, new_hit, self._in_contact, contact_t,
            self._lap_time, lap_now, j, sx, sy, syaw, stamp,
        ) = move_step(
            self._k, self._x, self._y, self._yaw, self._s, self._clear, v, w, self._wheels, self._in_contact,
            self._lap_time, self._last_scan, self.dt_s, self.scan_period_s, self.segments, self.circles,
            self.grid, rp.body_radius_m, self.side_sign, gx, gy, gyaw,
        )  # fmt: skip
        if new_hit:
            self._collisions.append((contact_t, x, y))
        due = j > self._last_scan
        self._last_scan = j
        self._x, self._y, self._yaw, self._s = x, y, yaw, s
        self._k += 1
        return StepResult(
            v,
            w,
            Pose(x, y, yaw),
            s,
            self._true_d,
            self._clear,
            blocked,
            new_hit,
            lap_now,
            self.lap_time_s,
            due,
            Pose(sx, sy, syaw),
            stamp,
        )

    @property
    def k(self) -> int:
        """Control steps done since ``reset`` (the next step is step ``k``)."""
        return self._k

    @property
    def t_s(self) -> float:
        """``k * dt_s``: the time of the next step, seconds."""
        return self._k * self.dt_s

    @property
    def pose(self) -> Pose:
        """The robot's pose now."""
        return Pose(self._x, self._y, self._yaw)

    @property
    def s_m(self) -> float:
        """Cumulative path length of the robot centre, metres."""
        return self._s

    @property
    def true_wall_dist_m(self) -> float:
        """Distance to the nearest surface on the followed side now (``inf``: none)."""
        return self._true_d

    @property
    def clearance_m(self) -> float:
        """Distance from the body's rim to the nearest surface now, metres."""
        return self._clear

    @property
    def in_contact(self) -> bool:
        """Whether the body is in contact (see the module docstring)."""
        return self._in_contact

    @property
    def lap_time_s(self) -> float | None:
        """The first lap's time, seconds, or None while no lap is complete."""
        return None if self._lap_time != self._lap_time else self._lap_time

    @property
    def collisions(self) -> tuple[tuple[float, float, float], ...]:
        """``(t_s, x_m, y_m)`` of each collision so far, in time order."""
        return tuple(self._collisions)
