"""The simulation loop: ``Simulation(world, robot, lidar, controller, ...).run(duration_s)``.

Timing (all in simulated seconds; there is no wall clock anywhere):

* Control steps at ``t_k = k * dt_s``. Step ``k`` hands the controller the newest scan
  completed at or before ``t_k`` and gives its command to the ``Stepper``
  (``wallfollow.sim.stepper``), which actuates it (delay FIFO, wheel speed limit,
  acceleration limit, slip), drives the resulting ``(v, w)`` for ``dt_s`` along the
  exact arc with collision checks, and keeps the contact and lap books.
* Scans at ``t_j = j * scan_period_s``, each taken at the pose the robot has at that
  instant: the stepper splits the step's arc there and reports the pose. A scan taken
  exactly at ``t_k`` is already available to step ``k``. A lidar slower than the loop
  (5.5 Hz under a 10 Hz controller) gives the *same* ``LaserScan`` object again to the
  steps in between; a lidar faster than the loop is only simulated at the newest scan
  before each step (the others would never be read, and skipping them draws no noise
  for them).
* Randomness: the one ``rng`` given feeds the wheel slip (two normals per step, drawn
  at the start of the step) and the lidar noise (drawn when the scan is taken), in
  that order. Same inputs and seed, same trace, bit for bit.

Collisions: the stepper stops the body at the contact point. The collision is
recorded as ``(t_s, x_m, y_m)`` at the contact time and place; by default the episode
then ends (``end_reason = "collision"``). With ``stop_on_collision=False`` the run goes
on: the robot stays in contact until a command leads away from the surface (or turns
it on the spot), the motor speeds drop to 0 at every blocked step, and a new collision
is recorded only after the body has been more than ``stepper.CONTACT_RELEASE_M`` (1 mm)
clear of every surface, so pushing, turning on the spot and pushing again against one
wall is one collision.

Laps: ``lap.gate_crossing`` on each step's chord. The first completed lap sets
``lap_time_s`` (the crossing time, interpolated along the step) and, with
``stop_at_lap=True`` (the default), ends the episode (``end_reason = "lap"``).

Stuck: an episode whose last ``progress.STUCK_WINDOW_S`` (30 s) hold less than
``progress.STUCK_MIN_PATH_M`` (0.5 m) of path ends there (``end_reason = "stuck"``,
``progress.progress_stuck``, the check the compiled episode and the env make too).

Faults (``faults=``, ``wallfollow.sim.faults``): a ``FaultInjector`` built per run
corrupts each new scan right after the lidar takes it, picks the scan the controller
gets each step, and, inside the stepper, alters the command before actuation and the
twist after it. Its random numbers come from generators spawned from ``rng`` (the
episode's own stream is not advanced), so with no faults, or faults at level 0, the
trace is unchanged bit for bit. The compiled episode (``wallfollow.runs.compiled``) has
no fault hooks: ``runs.episode.run`` runs episodes with faults on this loop.

Long runs (``run(duration_s, sink=...)``): the rows are handed to a sink (e.g.
``wallfollow.sim.tracesink.TraceSink``, which streams them to CSV) in chunks of
``sink.chunk_rows``, and only the last chunk is kept, so memory does not grow with the
duration.

The controller is anything with ``reset()`` and ``compute_command(scan)``
(``ControllerLike``); the mode names of the trace are the controller's ``mode_names``
when it declares them, then any other mode in the order the episode meets it.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from .._checks import positive_number
from ..errors import ConfigError
from ..scan import LaserScan
from ..side import check_side, side_sign
from .faults import FaultInjector, check_faults
from .lidar import world_arrays as lidar_world_arrays
from .pose import Pose, as_pose
from .progress import STUCK_MIN_PATH_M, STUCK_WINDOW_S, new_progress, progress_stuck, window_steps
from .robot import RobotParams
from .spatial_index import min_distance
from .stepper import Stepper, num_steps
from .trace import (
    END_COLLISION,
    END_DURATION,
    END_LAP,
    END_REASONS,
    END_STUCK,
    TRACE_COLUMNS,
    Trace,
    trace_from_columns,
)
from .world import grid_of

__all__ = ["ControllerLike", "Simulation", "record_row", "resolve_side", "validate_start", "world_arrays"]


class ControllerLike(Protocol):
    """What ``Simulation`` needs of a controller (``wallfollow.Controller`` is one).

    ``compute_command`` returns a command with ``v_mps``, ``w_radps``, ``mode`` (str),
    ``d_front_m`` and ``wall`` (None, or an object with ``distance_m``, ``angle_rad``,
    ``slope``, ``intercept_m``, ``num_points``). A controller may declare its modes in a
    ``mode_names`` attribute.
    """

    def reset(self) -> None: ...

    def compute_command(self, scan: LaserScan) -> Any: ...


def _declared_modes(controller: Any) -> list[str]:
    """The mode names ``controller`` declares (``mode_names``), empty when it declares
    none; the run appends every other mode in the order it meets it."""
    names = getattr(controller, "mode_names", None)
    return [] if names is None else [str(n) for n in names]


class Simulation:
    """One robot, one world, one lidar, one controller; ``run`` simulates an episode.

    Args:
        world: a ``World`` (``segments`` (M, 4), ``circles`` (K, 3), optional ``start``,
            ``side``, ``source``).
        robot: the ``RobotParams``.
        lidar: a ``wallfollow.sim.Lidar`` (anything with ``scan(world, pose, rng,
            stamp_s=...) -> LaserScan``).
        controller: any ``ControllerLike`` (e.g. a ``wallfollow.Controller``); ``run``
            resets it first.
        dt_s: control period, seconds (> 0).
        scan_period_s: time between scans, seconds (> 0); ``1 / 5.5`` for the paper's
            lidar.
        rng: the only source of randomness (slip and lidar noise). ``run`` continues
            from its current state: pass a fresh ``np.random.default_rng(seed)`` to
            repeat an episode.
        start: start pose, default ``world.start``.
        side: followed side for the ground-truth wall distance, default ``world.side``
            or ``"right"``.
        d_wall_m: the wall distance the errors are measured against, metres (> 0).
        stop_at_lap: end the episode when the first lap is complete.
        stop_on_collision: end the episode at the first contact.
        faults: ``wallfollow.sim.faults.Fault`` objects, applied in this order at
            their hook points (see the module docstring); empty for none.

    Raises:
        ConfigError: naming the field: ``start`` missing, in a wall or closer to one
            than the body radius; ``side`` not right/left; a non-positive or
            non-finite ``dt_s``, ``scan_period_s`` or ``d_wall_m``; ``rng`` not a
            ``np.random.Generator``; ``field="faults[i]"`` for an entry that is not a
            fault.
        TypeError: for a robot that is not ``RobotParams``.
    """

    def __init__(
        self,
        world: Any,
        robot: RobotParams,
        lidar: Any,
        controller: ControllerLike,
        *,
        dt_s: float = 0.1,
        scan_period_s: float = 0.1,
        rng: np.random.Generator,
        start: Any = None,
        side: str | None = None,
        d_wall_m: float = 0.8,
        stop_at_lap: bool = True,
        stop_on_collision: bool = True,
        faults: Any = (),
    ) -> None:
        if not isinstance(robot, RobotParams):
            raise TypeError(f"robot must be RobotParams, got {type(robot).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise ConfigError(
                f"expected a numpy.random.Generator (np.random.default_rng(seed)), got {type(rng).__name__}",
                field="rng",
            )
        self.world = world
        self.robot = robot
        self.lidar = lidar
        self.controller = controller
        self.dt_s = positive_number(dt_s, "dt_s")
        self.scan_period_s = positive_number(scan_period_s, "scan_period_s")
        self.d_wall_m = positive_number(d_wall_m, "d_wall_m")
        self.rng = rng
        self.stop_at_lap = bool(stop_at_lap)
        self.stop_on_collision = bool(stop_on_collision)
        self.faults = check_faults(faults)
        self.segments, self.circles = world_arrays(world)
        self.side = resolve_side(side, world)
        self.start = validate_start(world, start, robot.body_radius_m, self.segments, self.circles)
        self.stepper = Stepper(
            self.segments,
            self.circles,
            robot,
            dt_s=self.dt_s,
            scan_period_s=self.scan_period_s,
            side_sign=side_sign(self.side),
            grid=grid_of(world, self.segments, self.circles),
        )

    def run(self, duration_s: float, *, sink: Any = None) -> Trace:
        """Simulate up to ``duration_s`` seconds (``floor(duration_s / dt_s)`` control
        steps, fewer after a collision, a completed lap or when stuck) and return the
        ``Trace``.

        With ``sink`` (anything with ``chunk_rows: int >= 1`` and
        ``write_chunk(columns, mode_names)``, e.g. ``TraceSink``), every row goes to
        the sink, ``{column: (rows,) array}`` at a time in step order, and the returned
        ``Trace`` holds only the last ``1..chunk_rows`` rows (its non-column fields:
        collisions, end reason, lap time, final pose, are those of the whole run).

        Raises:
            ConfigError: ``field="duration_s"`` when it is not a finite number of at
                least one control step.
            ValueError: when the controller returns a non-finite command.
        """
        duration = positive_number(duration_s, "duration_s")
        n = num_steps(duration, self.dt_s)
        if n < 1:
            raise ConfigError(
                f"must be at least one control step ({self.dt_s} s), got {duration_s!r}",
                field="duration_s",
            )
        dt = self.dt_s
        d_wall = self.d_wall_m
        rng = self.rng
        world, lidar, controller, stepper = self.world, self.lidar, self.controller, self.stepper

        chunk = n if sink is None else max(1, min(n, int(sink.chunk_rows)))
        base = 0  # step index of cols' row 0
        cols = {name: np.empty(chunk, dtype=np.float64) for name in TRACE_COLUMNS}
        mode_names = _declared_modes(controller)
        mode_code = {name: i for i, name in enumerate(mode_names)}
        end = END_DURATION

        progress = new_progress(window_steps(STUCK_WINDOW_S, dt))
        inj = FaultInjector(self.faults, rng, dt_s=dt, axle_m=self.robot.axle_m) if self.faults else None
        stepper.reset(self.start, rng, injector=inj)
        controller.reset()
        scan = lidar.scan(world, self.start, rng, stamp_s=0.0)
        if inj is not None:
            scan = inj.on_scan(scan)
        rows = 0
        for k in range(n):
            t = k * dt
            seen = scan if inj is None else inj.on_step(scan, t)
            cmd = controller.compute_command(seen)
            v_cmd = float(cmd.v_mps)
            w_cmd = float(cmd.w_radps)
            if not (math.isfinite(v_cmd) and math.isfinite(w_cmd)):
                raise ValueError(
                    f"{type(controller).__name__} returned a non-finite command "
                    f"(v={v_cmd}, w={w_cmd}) at t={t:.3f} s"
                )
            x, y, yaw = stepper.pose
            s = stepper.s_m
            true_d = stepper.true_wall_dist_m
            clear = stepper.clearance_m
            step = stepper.step(v_cmd, w_cmd)
            code = mode_code.get(cmd.mode)
            if code is None:
                code = mode_code[cmd.mode] = len(mode_names)
                mode_names.append(cmd.mode)
            if k - base == chunk:
                sink.write_chunk(cols, tuple(mode_names))
                base = k
            record_row(
                cols,
                k - base,
                t,
                x,
                y,
                yaw,
                v_cmd,
                w_cmd,
                step.v_mps,
                step.w_radps,
                s,
                float(cmd.d_front_m),
                cmd.wall,
                d_wall,
                true_d,
                clear,
                code,
                seen.stamp_s,
            )
            rows = k + 1 - base
            if step.blocked and self.stop_on_collision:
                end = END_COLLISION
                break
            if step.lap_completed and self.stop_at_lap:
                end = END_LAP
                break
            if progress_stuck(progress, k + 1, step.s_m, STUCK_MIN_PATH_M):
                end = END_STUCK
                break
            if step.scan_due and k + 1 < n:
                scan = lidar.scan(world, step.scan_pose, rng, stamp_s=step.scan_stamp_s)
                if inj is not None:
                    scan = inj.on_scan(scan)

        if sink is not None:
            sink.write_chunk({name: col[:rows] for name, col in cols.items()}, tuple(mode_names))

        return trace_from_columns(
            {name: col[:rows] for name, col in cols.items()},
            mode_names=tuple(mode_names),
            collisions=stepper.collisions,
            end_reason=END_REASONS[end],
            lap_time_s=stepper.lap_time_s,
            final_pose=stepper.pose,
            dt_s=dt,
            side=self.side,
            start=self.start,
            d_wall_m=d_wall,
            sim_path="plain",
        )


def record_row(
    cols: dict[str, NDArray[np.float64]],
    k: int,
    t: float,
    x: float,
    y: float,
    yaw: float,
    v_cmd: float,
    w_cmd: float,
    v: float,
    w: float,
    s: float,
    d_front: float,
    wall: Any,
    d_wall: float,
    true_d: float,
    clear: float,
    code: int,
    stamp: float | None,
) -> None:
    """Write row ``k`` of the trace columns ``cols``: the state at ``t``, the command
    ``(v_cmd, w_cmd)`` and the twist driven, the command's ``wall`` (None: NaN columns)
    and mode ``code``, and the stamp of the scan the command was computed from."""
    cols["t_s"][k] = t
    cols["x_m"][k] = x
    cols["y_m"][k] = y
    cols["yaw_rad"][k] = yaw
    cols["v_cmd_mps"][k] = v_cmd
    cols["w_cmd_radps"][k] = w_cmd
    cols["v_mps"][k] = v
    cols["w_radps"][k] = w
    cols["s_m"][k] = s
    cols["d_front_m"][k] = d_front
    if wall is None:
        for name in ("wall_d_m", "wall_theta_rad", "wall_a", "wall_b_m", "virtual_error_m"):
            cols[name][k] = math.nan
        cols["wall_n"][k] = 0
    else:
        cols["wall_d_m"][k] = wall.distance_m
        cols["wall_theta_rad"][k] = wall.angle_rad
        cols["wall_a"][k] = wall.slope
        cols["wall_b_m"][k] = wall.intercept_m
        cols["wall_n"][k] = wall.num_points
        cols["virtual_error_m"][k] = wall.distance_m - d_wall
    cols["true_wall_dist_m"][k] = true_d
    cols["true_wall_error_m"][k] = true_d - d_wall
    cols["clearance_m"][k] = clear
    cols["mode"][k] = code
    cols["scan_stamp_s"][k] = math.nan if stamp is None else stamp


# ---------------------------------------------------------------------- input checks
def world_arrays(world: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(segments (M, 4), circles (K, 3))`` C-contiguous float64 arrays of ``world``
    (``lidar.world_arrays``), with a ``ConfigError(field="world")`` for a bad world."""
    try:
        return lidar_world_arrays(world)
    except ValueError as err:
        raise ConfigError(str(err), source=getattr(world, "source", None), field="world") from None


def resolve_side(side: str | None, world: Any) -> str:
    """``side``, else ``world.side``, else ``"right"``; ConfigError(field="side") unless
    the result is ``"right"`` or ``"left"``."""
    if side is None:
        side = getattr(world, "side", None) or "right"
    return check_side(side)


def validate_start(
    world: Any,
    start: Any,
    body_radius_m: float,
    segments: NDArray[np.float64],
    circles: NDArray[np.float64],
) -> Pose:
    """The start pose (``start``, else ``world.start``) once it is known to be free.

    A start is refused when it is missing, not a pose, inside a circle, or closer to
    a wall or circle rim than ``body_radius_m`` (the body would be in or touching a
    wall), and when the world's own check (``World.pose_problem``) finds it inside a
    box.

    Raises:
        ConfigError: ``field="start"``, ``source`` = the world's file.
    """
    source = getattr(world, "source", None)
    if start is None:
        start = getattr(world, "start", None)
    if start is None:
        raise ConfigError("the world has no start pose; give one", source=source, field="start")
    try:
        pose = as_pose(start)
    except ValueError as err:
        raise ConfigError(str(err), source=source, field="start") from None
    for k in range(circles.shape[0]):
        if math.hypot(pose.x - circles[k, 0], pose.y - circles[k, 1]) < circles[k, 2]:
            raise ConfigError(
                f"start ({pose.x:.3f}, {pose.y:.3f}) is inside circles[{k}]", source=source, field="start"
            )
    if segments.shape[0] + circles.shape[0] == 0:
        c = math.inf
    else:
        # Compiled over the grid (a World keeps its own): the float a pass over every
        # item gives, without a Python pass over a map of thousands of segments.
        grid = grid_of(world, segments, circles)
        c = min_distance(pose.x, pose.y, segments, circles, grid) - body_radius_m
    if not c > 0.0:
        raise ConfigError(
            f"start ({pose.x:.3f}, {pose.y:.3f}) is {c + body_radius_m:.3f} m from the nearest "
            f"wall, within the robot's body radius ({body_radius_m} m)",
            source=source,
            field="start",
        )
    problem = getattr(world, "pose_problem", None)
    if callable(problem):
        msg = problem(pose, clearance_m=body_radius_m)
        if msg is not None:
            raise ConfigError(msg, source=source, field="start")
    return pose
