"""The simulator behind ``wallfollow sim-ros``, free of ROS: an episode driven by the
commands an outside node sends, the bridge's clock, and what it publishes when.

``BridgeEpisode`` is an ``Episode`` of ``resolve_episode`` without a controller (as the
Gymnasium environment builds it), stepped by ``sim.stepper.Stepper`` with the latest
command received. It records the trace the way ``Simulation`` does (one row per
control step, ``simulation.record_row``), so ``finish`` gives the same ``Trace`` and
``metrics.json`` as ``wallfollow run``; a row has no virtual wall and no front distance
(the node keeps those to itself), and its one mode is ``COMMAND_MODE``.

``run_bridge`` is the loop, written once for both ROS versions against a ``Transport``
(``sim_bridge_ros1`` and ``sim_bridge_ros2`` are the rospy and rclpy ones). At each
control step ``k`` it publishes the clock ``t_k``, the odometry and, when the lidar took
a scan by ``t_k``, that scan; then the step is driven by the newest command:

* **real time**: the step starts ``k * dt_s`` of wall time after the first one, so a
  command that answers scan ``k`` a few milliseconds later drives step ``k``;
* **lockstep**: after publishing a scan the bridge waits until a command arrives or
  ``timeout_s`` of wall time passes, then steps at once. A step without a new scan (a
  lidar slower than the control loop) waits for nothing. The node's own timing does
  not enter, so a run is deterministic for a node that answers each scan once, and
  as fast as the node answers.

A step with a non-finite command drives a zero one (a motor driver refuses it too)
and is counted in ``BridgeEpisode.refused_commands``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ..runs.episode import EpisodeResult, episode_metrics
from ..runs.spec import Episode
from ..scan import LaserScan
from ..side import side_sign
from ..sim.pose import Pose

__all__ = [
    "COMMAND_MODE",
    "DEFAULT_LOCKSTEP_TIMEOUT_S",
    "DEFAULT_WAIT_NODE_S",
    "FRAME_BASE",
    "FRAME_LASER",
    "FRAME_MAP",
    "FRAME_ODOM",
    "BridgeEpisode",
    "Transport",
    "episode_map",
    "run_bridge",
    "yaw_quaternion",
]

#: The trace's mode of every step: the command came in on ``/cmd_vel``.
COMMAND_MODE = "cmd_vel"
#: Lockstep: wall seconds to wait for the command that answers a scan.
DEFAULT_LOCKSTEP_TIMEOUT_S = 1.0
#: Lockstep: wall seconds to wait for a node to subscribe to ``/scan`` before the first step.
DEFAULT_WAIT_NODE_S = 30.0

FRAME_MAP = "map"
FRAME_ODOM = "odom"
FRAME_BASE = "base_link"
FRAME_LASER = "laser"

_FIRST_ROWS = 1024  # trace rows allocated at first; doubled when full


def yaw_quaternion(yaw_rad: float) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of the rotation by ``yaw_rad`` about +z."""
    return (0.0, 0.0, math.sin(0.5 * yaw_rad), math.cos(0.5 * yaw_rad))


def episode_map(world: Any) -> Any:
    """The ``sim.maps.OccupancyMap`` of a world loaded from a map_server YAML (a file or
    a built-in one), else None.

    The odometry frame is the world frame, so the map's origin is where the file puts it.
    """
    from collections.abc import Mapping

    from ..sim.maps import occupancy_map
    from ..sim.world_loader import builtin_world_path
    from ..sim.yaml_fields import read_yaml

    source = getattr(world, "source", None) or ""
    path = builtin_world_path(source[len("builtin:") :]) if source.startswith("builtin:") else Path(source)
    if path is None or path.suffix not in (".yaml", ".yml") or not path.is_file():
        return None
    data = read_yaml(path)
    if not (isinstance(data, Mapping) and "image" in data):
        return None
    return occupancy_map(data, path, source=source)


class BridgeEpisode:
    """One episode of ``episode`` (no controller), stepped by outside commands.

    Args:
        episode: from ``resolve_episode(world, None, profile, ...)``.
        controller: the name ``metrics.json`` gives the outside controller.
    """

    def __init__(self, episode: Episode, *, controller: str) -> None:
        from ..sim.lidar import Lidar
        from ..sim.progress import STUCK_WINDOW_S, new_progress, window_steps
        from ..sim.simulation import world_arrays
        from ..sim.stepper import Stepper, num_steps
        from ..sim.trace import TRACE_COLUMNS
        from ..sim.world import grid_of

        prof = episode.profile
        self.episode = episode
        self.controller = controller
        self.dt_s = prof.dt_s
        self.scan_period_s = prof.scan_period_s
        self.max_steps = num_steps(episode.duration_s, prof.dt_s)
        self.lidar = Lidar(prof.lidar)
        segments, circles = world_arrays(episode.world)
        self.stepper = Stepper(
            segments, circles, prof.robot, dt_s=prof.dt_s, scan_period_s=prof.scan_period_s,
            side_sign=side_sign(episode.side), grid=grid_of(episode.world, segments, circles),
        )  # fmt: skip
        self._rng = episode.rng()
        self.stepper.reset(episode.start, self._rng)
        self.scan: LaserScan = self.lidar.scan(episode.world, episode.start, self._rng, stamp_s=0.0)
        self.new_scan = True
        self.twist = (0.0, 0.0)  # what the robot drove over the last step
        self.end_reason: str | None = None
        self.refused_commands = 0
        self._progress = new_progress(window_steps(STUCK_WINDOW_S, prof.dt_s))
        self._cols: dict[str, NDArray[np.float64]] = {
            name: np.empty(min(self.max_steps, _FIRST_ROWS)) for name in TRACE_COLUMNS
        }
        self._rows = 0

    @property
    def done(self) -> bool:
        """The episode has ended (duration, collision, lap or stuck)."""
        return self.end_reason is not None

    def take_scan(self) -> LaserScan | None:
        """The scan taken since the last call (the first one at the start), else None."""
        if not self.new_scan:
            return None
        self.new_scan = False
        return self.scan

    def step(self, v_cmd_mps: float, w_cmd_radps: float) -> None:
        """Drive one control step with the command ``(v, w)`` and record its row."""
        from ..sim.progress import STUCK_MIN_PATH_M, progress_stuck
        from ..sim.simulation import record_row
        from ..sim.trace import END_COLLISION, END_DURATION, END_LAP, END_REASONS, END_STUCK

        if not (math.isfinite(v_cmd_mps) and math.isfinite(w_cmd_radps)):
            self.refused_commands += 1
            v_cmd_mps = w_cmd_radps = 0.0
        st = self.stepper
        k = st.k
        x, y, yaw = st.pose
        s, true_d, clear = st.s_m, st.true_wall_dist_m, st.clearance_m
        r = st.step(v_cmd_mps, w_cmd_radps)
        if self._rows == len(self._cols["t_s"]):
            grown = min(self.max_steps, 2 * self._rows)
            self._cols = {name: np.resize(col, grown) for name, col in self._cols.items()}
        record_row(
            self._cols, self._rows, k * self.dt_s, x, y, yaw, v_cmd_mps, w_cmd_radps, r.v_mps, r.w_radps, s,
            math.nan, None, self.episode.d_wall_m, true_d, clear, 0, self.scan.stamp_s,
        )  # fmt: skip
        self._rows += 1
        self.twist = (r.v_mps, r.w_radps)
        if r.blocked and self.episode.stop_on_collision:
            self.end_reason = END_REASONS[END_COLLISION]
        elif r.lap_completed and self.episode.stop_at_lap:
            self.end_reason = END_REASONS[END_LAP]
        elif progress_stuck(self._progress, st.k, r.s_m, STUCK_MIN_PATH_M):
            self.end_reason = END_REASONS[END_STUCK]
        elif st.k >= self.max_steps:
            self.end_reason = END_REASONS[END_DURATION]
        elif r.scan_due:
            self.scan = self.lidar.scan(
                self.episode.world, r.scan_pose, self._rng, stamp_s=r.scan_stamp_s
            )
            self.new_scan = True

    def finish(self, *, interrupted: bool = False) -> EpisodeResult:
        """The trace and metrics of the steps driven so far.

        ``interrupted``: the run was stopped (Ctrl-C) before the episode ended; the trace
        then ends with its last step, ``end_reason`` ``"interrupted"``, and ``metrics.json``
        also says ``"interrupted": true``.
        """
        from ..sim.trace import END_DURATION, END_INTERRUPTED, END_REASONS, trace_from_columns

        ep = self.episode
        st = self.stepper
        trace = trace_from_columns(
            {name: col[: self._rows] for name, col in self._cols.items()},
            mode_names=(COMMAND_MODE,),
            collisions=st.collisions,
            end_reason=self.end_reason or END_REASONS[END_INTERRUPTED if interrupted else END_DURATION],
            lap_time_s=st.lap_time_s,
            final_pose=st.pose,
            dt_s=self.dt_s,
            side=ep.side,
            start=ep.start,
            d_wall_m=ep.d_wall_m,
            sim_path="plain",
        )
        metrics = episode_metrics(ep, trace, controller=self.controller)
        metrics["interrupted"] = bool(interrupted)
        metrics["refused_commands"] = self.refused_commands
        return EpisodeResult(
            trace=trace,
            metrics=metrics,
            world=ep.world,
            profile=ep.profile,
            controller=self.controller,
            episode=ep,
        )


class Transport(Protocol):
    """What ``run_bridge`` needs of a ROS version (``sim_bridge_ros1``, ``sim_bridge_ros2``)."""

    def publish_static(self, mount: Pose, grid: Any) -> None:
        """``/tf_static`` (base_link -> laser at ``mount``), and ``/map`` for a grid."""

    def publish_step(
        self, t_s: float, pose: Pose, twist: tuple[float, float], scan: LaserScan | None
    ) -> None:
        """``/clock`` at ``t_s``, ``/odom`` and ``/tf`` of ``pose`` and ``twist``, and
        ``scan`` on ``/scan`` when it is not None."""

    def command(self) -> tuple[int, float, float]:
        """``(commands received so far, v_mps, w_radps)`` of the newest ``/cmd_vel``
        (``(0, 0.0, 0.0)`` before the first)."""

    def scan_subscribers(self) -> int:
        """How many subscribers ``/scan`` has."""

    def wait(self, seconds: float, until: Callable[[], bool]) -> None:
        """Handle incoming messages for up to ``seconds`` of wall time, or until
        ``until()`` is true."""


def run_bridge(
    sim: BridgeEpisode,
    transport: Transport,
    *,
    lockstep: bool,
    timeout_s: float = DEFAULT_LOCKSTEP_TIMEOUT_S,
    wait_node_s: float = DEFAULT_WAIT_NODE_S,
    log: Callable[[str], None] = print,
) -> EpisodeResult:
    """Run ``sim`` to its end over ``transport`` (see the module docstring) and return
    its result; Ctrl-C ends it early (``finish(interrupted=True)``).

    Raises:
        ConfigError: in lockstep, when no node subscribes to ``/scan`` in ``wait_node_s``.
    """
    from ..errors import ConfigError

    lidar = sim.episode.profile.lidar
    transport.publish_static(
        Pose(lidar.mount_x_m, lidar.mount_y_m, lidar.mount_yaw_rad), episode_map(sim.episode.world)
    )
    interrupted = False
    try:
        if lockstep:
            transport.wait(wait_node_s, lambda: transport.scan_subscribers() > 0)
            if transport.scan_subscribers() == 0:
                raise ConfigError(
                    f"no node subscribed to it within {wait_node_s:g} s", field="/scan"
                )
        mode = "lockstep" if lockstep else "real time"
        log(f"sim-ros: {sim.episode.world.name}, {sim.max_steps} steps of {sim.dt_s:g} s, {mode}")
        t0 = time.monotonic()
        while not sim.done:
            st = sim.stepper
            scan = sim.take_scan()
            count, _, _ = transport.command()
            transport.publish_step(st.t_s, st.pose, sim.twist, scan)
            if lockstep:
                if scan is not None:
                    transport.wait(timeout_s, lambda n=count: transport.command()[0] > n)
            else:
                transport.wait(t0 + (st.k + 1) * sim.dt_s - time.monotonic(), lambda: False)
            _, v, w = transport.command()
            sim.step(v, w)
    except KeyboardInterrupt:
        interrupted = True
    result = sim.finish(interrupted=interrupted)
    m = result.metrics
    log(
        f"sim-ros: ended ({'interrupted' if interrupted else m['end_reason']}) after {m['duration_s']:.1f} s simulated"
    )
    return result
