"""``WallFollowEnv``: the wall-following task as a Gymnasium environment (``WallFollow-v0``).

One ``step`` is one control step of ``wallfollow.sim``'s ``Stepper``, the step
``Simulation`` runs: the same actuation pipeline (delay FIFO, wheel limits, slip), the
same exact-arc motion with collision checks, contact bookkeeping and lap gate, and the
same scan timing (a lidar slower than the loop repeats its last scan), so an episode
driven by ``DVWController`` here is the episode ``Simulation`` runs. Settings
come from a run profile (``paper-sim``: 1 m/s, noiseless 1-degree 5 m lidar every
0.1 s step, ideal drive; ``paper-robot``: 0.6 m/s, noise, delay, wheel limits, 5.5 Hz).

Spaces (``n`` = the profile lidar's beams, 360 for both built-in profiles):

* **action** ``Box([0, -w_max], [v_max, w_max], float32)``: ``(v_mps, w_radps)``, the
  forward speed and the yaw rate (CCW positive). ``v_max`` is the profile's;
  ``w_max = 2 v_max / axle`` (turning on the spot with both wheels at ``v_max``).
  Actions outside the box are clipped to it.
* **observation** ``Box(0, range_max, (n,), float32)``: the scan's ranges, beam ``i``
  at ``angle_min + i * increment`` (``scan_angles_rad``). "No return" (``+inf``) reads
  ``range_max`` and "too close" (``-inf``) reads 0, so the box is bounded;
  ``observation_to_scan`` turns an observation back into a REP 117 ``LaserScan``.
  With ``observe_wall=True`` the observation is a ``Dict`` instead: ``"scan"`` as
  above and ``"wall"``, ``Box(float32, (5,))`` = ``[d_m, theta_rad, n_points, d_o_m,
  has_wall]`` from the DVW fit of that scan (eqs. 3-7; ``d``, ``theta`` 0 and
  ``has_wall`` 0 when no line could be fitted).

Reward per step (``RewardParams``, defaults in brackets)::

    r = progress_weight [1.0] * progress_m
        - wall_error_weight [1.0] * min(|d_true - d_w|, wall_error_cap_m [2.0]) * dt_s
        - collision_penalty [10.0] * (1 if the step ended in a new collision)

``progress_m`` is the step's displacement projected on the followed wall's direction
at the start of the step: the tangent at the nearest wall point on the followed side
(robot-frame ``y <= 0`` for a right wall), oriented so that the wall stays on that side.
Driving along the wall earns the full distance, driving at it or away from it nothing,
and with no wall on that side there is nothing to earn. ``d_true`` is the
exact distance to that wall (``robot.side_wall_distance``), ``d_w`` the DVW default
0.8 m (``d_wall_m``). So a policy earns about 1 per metre of wall followed and loses
1 per second per metre of distance error.

Episodes end (``terminated``) at the first collision, once a lap is complete (the
start gate crossed after more than 10 m, ``sim.lap``) or when stuck (less than
``sim.progress.STUCK_MIN_PATH_M`` of path in the last ``STUCK_WINDOW_S``, the check of
``Simulation``; ``end_reason`` ``"stuck"``), and are ``truncated`` at
``time_limit_s``. ``info`` carries ``t_s``, ``pose`` (x, y, yaw), ``s_m`` (path
length), ``true_wall_dist_m``, ``clearance_m``, ``progress_m``, ``collisions``,
``lap_time_s`` and ``end_reason`` (``None`` while running); ``last_scan`` is the
``LaserScan`` behind the latest observation.

Randomness: ``reset(seed=...)`` seeds ``self.np_random``, the only generator (lidar
noise and wheel slip, drawn in the simulator's order). Same seed, same actions, same
episode, bit for bit. ``reset(options={"start": ...})`` overrides the world's start
pose for one episode.

Start poses (``start=`` and ``options["start"]``) are a ``Pose`` (radians) or a mapping
that names the yaw's unit, ``{"x_m": 2.0, "y_m": 0.8, "yaw_deg": 90}`` or ``{..,
"yaw_rad": 1.571}``, as in a world file; a bare ``(x, y, yaw)`` is refused because it
does not say which. A world without a start pose of its own (a map_server map) needs one.

Rendering: ``render_mode="rgb_array"`` returns a ``(H, W, 3)`` uint8 top view drawn by
a small numpy rasteriser (walls, lidar hits, the robot and its heading); no matplotlib.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from .._checks import positive_number
from ..errors import ConfigError
from ..scan import LaserScan
from ..side import side_sign

if TYPE_CHECKING:
    from ..sim.pose import Pose

__all__ = ["RewardParams", "WallFollowEnv", "env_start", "side_wall_tangent"]

_WALL_OBS_SIZE = 5


@dataclass(frozen=True)
class RewardParams:
    """Weights of the reward (see the module docstring).

    Attributes:
        progress_weight: reward per metre of progress along the wall (>= 0).
        wall_error_weight: penalty per metre of wall-distance error per second (>= 0).
        wall_error_cap_m: the error is capped here, metres (> 0), so that losing the
            wall costs a bounded amount per second.
        collision_penalty: penalty of a step that ends in a new collision (>= 0).

    Raises:
        ConfigError: naming the field for a negative, non-finite or non-number value.
    """

    progress_weight: float = 1.0
    wall_error_weight: float = 1.0
    wall_error_cap_m: float = 2.0
    collision_penalty: float = 10.0

    def __post_init__(self) -> None:
        for name in ("progress_weight", "wall_error_weight", "wall_error_cap_m", "collision_penalty"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ConfigError(f"must be a finite number >= 0, got {value!r}", field=name)
            object.__setattr__(self, name, float(value))
        if self.wall_error_cap_m == 0.0:
            raise ConfigError("must be > 0", field="wall_error_cap_m")


def side_wall_tangent(
    x_m: float,
    y_m: float,
    yaw_rad: float,
    side_sign: float,
    segments: npt.NDArray[np.float64],
    circles: npt.NDArray[np.float64],
) -> tuple[float, float, float]:
    """``(tx, ty, distance_m)``: the world-frame unit direction along the nearest wall
    on the followed side, and its distance (``robot.side_wall_distance``'s half-plane:
    ``side_sign = -1`` right, ``+1`` left). The direction is the unit vector from the
    robot to that wall point turned by 90 degrees so the wall stays on the followed
    side when moving along it. ``(0, 0, inf)`` when nothing is on that side."""
    nx = -side_sign * math.sin(yaw_rad)
    ny = side_sign * math.cos(yaw_rad)
    best = math.inf
    qx = qy = math.nan
    seg = segments.reshape(-1, 4)
    if seg.shape[0]:
        a = seg[:, 0:2].copy()
        b = seg[:, 2:4].copy()
        sa = (a[:, 0] - x_m) * nx + (a[:, 1] - y_m) * ny
        sb = (b[:, 0] - x_m) * nx + (b[:, 1] - y_m) * ny
        keep = (sa >= 0.0) | (sb >= 0.0)
        # Clip each kept segment to the half-plane (the part on the followed side); one
        # end is then on the boundary line, so sa != sb wherever a division happens.
        ta = np.zeros_like(sa)
        tb = np.zeros_like(sb)
        cut_a = keep & (sa < 0.0)
        cut_b = keep & (sb < 0.0)
        ta[cut_a] = sa[cut_a] / (sa[cut_a] - sb[cut_a])
        tb[cut_b] = sb[cut_b] / (sb[cut_b] - sa[cut_b])
        a2 = a + ta[:, None] * (b - a)
        b2 = b + tb[:, None] * (a - b)
        d = b2 - a2
        len2 = np.einsum("ij,ij->i", d, d)
        p = np.array([x_m, y_m])
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip(np.where(len2 > 0.0, np.einsum("ij,ij->i", p - a2, d) / len2, 0.0), 0.0, 1.0)
        q = a2 + t[:, None] * d
        dist = np.where(keep, np.hypot(q[:, 0] - x_m, q[:, 1] - y_m), np.inf)
        k = int(np.argmin(dist))
        if dist[k] < best:
            best, qx, qy = float(dist[k]), float(q[k, 0]), float(q[k, 1])
    for cx, cy, r in circles.reshape(-1, 3):
        ex, ey = x_m - cx, y_m - cy
        dc = math.hypot(ex, ey)
        if dc == 0.0:
            continue
        px, py = cx + r * ex / dc, cy + r * ey / dc
        if (px - x_m) * nx + (py - y_m) * ny >= 0.0 and abs(dc - r) < best:
            best, qx, qy = abs(dc - r), px, py
    if not math.isfinite(best) or best == 0.0:
        return 0.0, 0.0, best
    ux, uy = (qx - x_m) / best, (qy - y_m) / best
    # right wall (side -1): the wall is to the right of the motion, t = rot(+90)(u)
    if side_sign < 0:
        return -uy, ux, best
    return uy, -ux, best


def env_start(value: Any, field: str = "start") -> Pose:
    """A start pose given to the environment: a ``Pose`` (radians) as it is, a mapping
    ``{x_m, y_m, yaw_rad | yaw_deg}`` read as a world file's ``start``.

    Raises:
        ConfigError: naming ``field``, for a bare tuple or list (with the two forms that
            say its unit, filled in with its numbers) or anything else.
    """
    from ..sim.pose import Pose
    from ..sim.yaml_fields import start_from_mapping

    if isinstance(value, Pose):
        return value
    if isinstance(value, Mapping):
        return start_from_mapping(value, None, field)
    if isinstance(value, (list, tuple)) and len(value) == 3:
        x, y, yaw = value
        raise ConfigError(
            f"a bare {tuple(value)!r} does not say the yaw's unit; pass Pose({x}, {y}, {yaw}) "
            f"(radians) or {{'x_m': {x}, 'y_m': {y}, 'yaw_rad': {yaw}}} ('yaw_deg' for degrees)",
            field=field,
        )
    raise ConfigError(
        f"expected a Pose or a mapping {{x_m, y_m, yaw_rad | yaw_deg}}, got {value!r}", field=field
    )


class WallFollowEnv(gym.Env):  # type: ignore[type-arg]
    """Follow a wall in a ``wallfollow.sim`` world (see the module docstring).

    Args:
        world: a built-in world name, a world YAML path or a ``World`` (default scene1).
        profile: a run profile name or ``Profile`` (``paper-sim``, ``paper-robot``).
        side: the wall to follow; default the world's, else ``"right"``.
        start: start pose, a ``Pose`` or ``{x_m, y_m, yaw_deg | yaw_rad}`` (``env_start``);
            default the world's (required for a world without one, e.g. a map).
        observe_wall: add the DVW virtual-wall state to the observation (a ``Dict``).
        time_limit_s: the episode is truncated after this much simulated time.
        d_wall_m: the wall distance the error is measured against, metres.
        reward: the reward weights.
        render_mode: ``None`` or ``"rgb_array"``.
        render_size_px: side of the square rendered image, pixels.

    Raises:
        ConfigError: for a bad world, profile, side, start, time limit or render mode.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: Any = "scene1",
        profile: Any = "paper-sim",
        *,
        side: str | None = None,
        start: Any = None,
        observe_wall: bool = False,
        time_limit_s: float = 120.0,
        d_wall_m: float = 0.8,
        reward: RewardParams | None = None,
        render_mode: str | None = None,
        render_size_px: int = 400,
    ) -> None:
        from ..control.dvw import DVWController
        from ..runs.spec import resolve_episode
        from ..sim.lidar import Lidar
        from ..sim.progress import STUCK_WINDOW_S, window_steps
        from ..sim.simulation import validate_start, world_arrays
        from ..sim.stepper import Stepper, num_steps
        from ..sim.world import grid_of

        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"expected None or 'rgb_array', got {render_mode!r}", field="render_mode")
        d_wall_m = positive_number(d_wall_m, "d_wall_m")
        # The episode is described and checked by the one resolver; the policy is the
        # agent, so it names no controller.
        try:
            pose = env_start(start) if start is not None else None
            episode = resolve_episode(world, None, profile, side=side, start=pose, duration_s=time_limit_s)
        except ConfigError as err:
            raise err.renamed({"duration_s": "time_limit_s"}) from None
        self.episode = episode
        self.render_mode = render_mode
        self.profile = episode.profile
        self.world = episode.world
        self.side = episode.side
        self.robot = self.profile.robot
        self.lidar = Lidar(self.profile.lidar)
        self.dt_s = self.profile.dt_s
        self.scan_period_s = self.profile.scan_period_s
        self.d_wall_m = float(d_wall_m)
        self.reward_params = reward if reward is not None else RewardParams()
        self.observe_wall = bool(observe_wall)
        self.render_size_px = int(render_size_px)
        self._segments, self._circles = world_arrays(self.world)
        self._validate_start = validate_start
        self.start = episode.start
        self.max_steps = num_steps(episode.duration_s, self.dt_s)
        self._stuck_steps = window_steps(STUCK_WINDOW_S, self.dt_s)
        self._sign = side_sign(self.side)
        self._stepper = Stepper(
            self._segments,
            self._circles,
            self.robot,
            dt_s=self.dt_s,
            scan_period_s=self.scan_period_s,
            side_sign=self._sign,
            grid=grid_of(self.world, self._segments, self._circles),
        )
        # The DVW fit only describes the scan here; it is not the policy.
        self._fitter = DVWController(self.profile.dvw_params(self.side)) if self.observe_wall else None

        q = self.profile.lidar
        self.range_max_m = float(q.range_max_m)
        v_max = float(self.profile.v_max_mps)
        w_max = 2.0 * v_max / float(self.robot.axle_m)
        self.action_space = spaces.Box(
            low=np.array([0.0, -w_max], dtype=np.float32),
            high=np.array([v_max, w_max], dtype=np.float32),
            dtype=np.float32,
        )
        scan_space = spaces.Box(0.0, self.range_max_m, shape=(q.num_beams,), dtype=np.float32)
        if self.observe_wall:
            big = np.float32(1e6)
            self.observation_space = spaces.Dict(
                {"scan": scan_space, "wall": spaces.Box(-big, big, shape=(_WALL_OBS_SIZE,), dtype=np.float32)}
            )
        else:
            self.observation_space = scan_space
        self._episode_ready = False
        self._scan: LaserScan | None = None

    # ------------------------------------------------------------------ helpers
    @property
    def last_scan(self) -> LaserScan | None:
        """The REP 117 ``LaserScan`` behind the latest observation (None before reset)."""
        return getattr(self, "_scan", None)

    def scan_angles_rad(self) -> npt.NDArray[np.float64]:
        """Shape ``(n,)`` sensor-frame angle of each observation entry, radians."""
        q = self.profile.lidar
        return q.angle_min_rad + q.angle_increment_rad * np.arange(q.num_beams)

    def observation_to_scan(self, obs: Any) -> LaserScan:
        """A REP 117 ``LaserScan`` from an observation (the array or the ``Dict``):
        ``range_max`` reads as no return (``+inf``), 0 as too close (``-inf``)."""
        r = np.asarray(obs["scan"] if isinstance(obs, dict) else obs, dtype=np.float64).copy()
        r[r >= np.float32(self.range_max_m)] = math.inf
        r[r <= 0.0] = -math.inf
        q = self.profile.lidar
        return LaserScan(q.angle_min_rad, q.angle_increment_rad, r, q.range_min_m, q.range_max_m)

    def _observe(self, scan: LaserScan) -> Any:
        r = np.nan_to_num(scan.ranges_m, nan=0.0, posinf=self.range_max_m, neginf=0.0)
        ranges = np.clip(r, 0.0, self.range_max_m).astype(np.float32)
        if not self.observe_wall:
            return ranges
        assert self._fitter is not None
        cmd = self._fitter.compute_command(scan)
        wall = cmd.wall if cmd.mode in ("follow", "stop-turn") else None
        d_o = float(cmd.d_front_m) if math.isfinite(cmd.d_front_m) else 0.0
        if wall is None:
            state = [0.0, 0.0, 0.0, d_o, 0.0]
        else:
            state = [wall.distance_m, wall.angle_rad, float(wall.num_points), d_o, 1.0]
        return {"scan": ranges, "wall": np.clip(np.array(state, dtype=np.float32), -1e6, 1e6)}

    def _info(self, progress_m: float = 0.0) -> dict[str, Any]:
        st = self._stepper
        x, y, yaw = st.pose
        return {
            "t_s": st.t_s,
            "pose": (x, y, yaw),
            "s_m": st.s_m,
            "true_wall_dist_m": st.true_wall_dist_m,
            "clearance_m": st.clearance_m,
            "progress_m": progress_m,
            "collisions": len(st.collisions),
            "lap_time_s": st.lap_time_s,
            "end_reason": self._end,
        }

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """Start an episode at the start pose (``options["start"]`` overrides it)."""
        from ..sim.progress import new_progress

        super().reset(seed=seed)
        start = self.start
        if options and options.get("start") is not None:
            start = self._validate_start(
                self.world, env_start(options["start"]), self.robot.body_radius_m, self._segments, self._circles
            )
        self._stepper.reset(start, self.np_random)
        self._progress = new_progress(self._stuck_steps)
        self._end: str | None = None
        if self._fitter is not None:
            self._fitter.reset()
        self._scan = self.lidar.scan(self.world, start, self.np_random, stamp_s=0.0)
        self._episode_ready = True
        return self._observe(self._scan), self._info()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One control step of ``action = (v_mps, w_radps)`` (clipped to the box)."""
        from ..sim.progress import STUCK_MIN_PATH_M, progress_stuck

        if not self._episode_ready:
            raise RuntimeError("call reset() before step(), and again after an episode ended")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.isfinite(a).all():
            raise ValueError(f"expected a finite action (v_mps, w_radps), got {action!r}")
        low = self.action_space.low.astype(np.float64)
        high = self.action_space.high.astype(np.float64)
        v_cmd, w_cmd = (float(c) for c in np.clip(a, low, high))
        dt = self.dt_s
        stepper = self._stepper
        x0, y0, yaw0 = stepper.pose
        tx, ty, _ = side_wall_tangent(x0, y0, yaw0, self._sign, self._segments, self._circles)
        true_d = stepper.true_wall_dist_m
        r = stepper.step(v_cmd, w_cmd)
        blocked, new_hit, lap_done = r.blocked, r.new_collision, r.lap_completed
        x1, y1, _ = r.pose
        stuck = progress_stuck(self._progress, stepper.k, r.s_m, STUCK_MIN_PATH_M)
        terminated = blocked or lap_done or stuck
        truncated = not terminated and stepper.k >= self.max_steps
        if r.scan_due and not (terminated or truncated):
            self._scan = self.lidar.scan(self.world, r.scan_pose, self.np_random, stamp_s=r.scan_stamp_s)

        rw = self.reward_params
        progress = (x1 - x0) * tx + (y1 - y0) * ty
        error = abs(true_d - self.d_wall_m) if math.isfinite(true_d) else math.inf
        reward = (
            rw.progress_weight * progress
            - rw.wall_error_weight * min(error, rw.wall_error_cap_m) * dt
            - rw.collision_penalty * float(new_hit)
        )
        if terminated or truncated:
            self._end = "collision" if blocked else "lap" if lap_done else "stuck" if stuck else "time_limit"
            self._episode_ready = False
        return self._observe(self._scan), float(reward), terminated, truncated, self._info(progress)

    def render(self) -> npt.NDArray[np.uint8] | None:
        """The top view as ``(H, W, 3)`` uint8 for ``render_mode="rgb_array"``, else None."""
        if self.render_mode != "rgb_array":
            return None
        return _rasterise(self, self.render_size_px)


def _rasterise(env: WallFollowEnv, size: int) -> npt.NDArray[np.uint8]:
    """Walls (dark), lidar hits (blue), body (orange) and heading (red) on white."""
    img = np.full((size, size, 3), 255, dtype=np.uint8)
    xmin, ymin, xmax, ymax = env.world.bounds()
    span = max(xmax - xmin, ymax - ymin) * 1.05 or 1.0
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
    scale = (size - 1) / span

    def px(x: npt.NDArray[np.float64], y: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        col = np.round((x - cx) * scale + 0.5 * (size - 1)).astype(np.intp)
        row = np.round(0.5 * (size - 1) - (y - cy) * scale).astype(np.intp)
        ok = (col >= 0) & (col < size) & (row >= 0) & (row < size)
        return row[ok], col[ok]

    def line(x0: float, y0: float, x1: float, y1: float, colour: tuple[int, int, int]) -> None:
        n = max(2, int(math.hypot(x1 - x0, y1 - y0) * scale * 2) + 1)
        t = np.linspace(0.0, 1.0, n)
        r, c = px(x0 + t * (x1 - x0), y0 + t * (y1 - y0))
        img[r, c] = colour

    for x0, y0, x1, y1 in env._segments.reshape(-1, 4):
        line(x0, y0, x1, y1, (30, 30, 30))
    for ccx, ccy, rad in env._circles.reshape(-1, 3):
        ang = np.linspace(0.0, 2.0 * math.pi, max(16, int(2 * math.pi * rad * scale * 2)))
        r, c = px(ccx + rad * np.cos(ang), ccy + rad * np.sin(ang))
        img[r, c] = (30, 30, 30)
    scan = env.last_scan
    if scan is None:  # before the first reset: the world only
        return img
    pose = env._stepper.pose
    ok = scan.valid_mask()
    if ok.any():
        o = env.lidar.sensor_pose(pose)
        ang = scan.angles_rad()[ok] + o.yaw
        rr = scan.ranges_m[ok]
        r, c = px(o.x + rr * np.cos(ang), o.y + rr * np.sin(ang))
        img[r, c] = (40, 90, 220)
    rad_px = env.robot.body_radius_m * scale
    rows, cols = np.mgrid[0:size, 0:size]
    col0 = (pose.x - cx) * scale + 0.5 * (size - 1)
    row0 = 0.5 * (size - 1) - (pose.y - cy) * scale
    img[(rows - row0) ** 2 + (cols - col0) ** 2 <= max(rad_px, 2.0) ** 2] = (240, 150, 40)
    h = 2.0 * env.robot.body_radius_m
    line(pose.x, pose.y, pose.x + h * math.cos(pose.yaw), pose.y + h * math.sin(pose.yaw), (210, 30, 30))
    return img
