"""A switching wall follower in the spirit of Toibero et al.

Source: J. M. Toibero, R. Carelli, B. Kuchen, "Switching control of mobile robots for
autonomous navigation in unknown environments", ICRA 2007, and J. M. Toibero,
F. Roberti, F. Auat Cheein, C. Soria, R. Carelli, "Stable switching control of wheeled
mobile robots", in *Mobile Robots Navigation* (InTech, 2010): a contour-following
controller built on the laser's distance and wall angle, a separate obstacle-avoidance
controller, explicit handling of open corners ("loss of wall") and interior corners,
and a supervisor that switches between them. The paper we implement (ref. [13] there)
contrasts DVW with exactly this structure. We keep the structure and the kind of laws;
the thresholds and gains are ours (``docs/baselines.md``).

Measurements, canonical frame (wall on the right, see ``common``):

* the side wall: a total-least-squares line through the points in the side sector
  ``[-90 - side_half_angle, -90 + side_half_angle]`` nearer than ``side_range_m``
  (``common.fit_side_wall``): distance ``d`` and angle ``theta`` (positive when the wall
  closes in ahead);
* ``d_front``: the free lane straight ahead (``common.front_clearance``);
* ``d_near``: the nearest known range ahead of the axle (``|angle| <= 90 deg``).

Modes (each a continuous law; the supervisor switches on thresholds with hysteresis):

* ``"follow"``: the heading-to-line law of the contour-following family. With the
  heading relative to the wall ``psi = -theta`` and ``d~ = d - d_wall``, the reference
  heading is ``psi_ref = -atan(k_dist d~)`` and ``w = w_max tanh(k_heading (psi_ref -
  psi) / w_max)``. Linearised on a straight wall this is ``d~'' + k_heading d~' +
  k_heading k_dist v d~ = 0``: the tuned defaults give omega_n = 1.4 rad/s and a damping
  ratio of 0.71 at 1 m/s.
  Speed: ``v_max`` less ``turn_slowdown`` of it at full yaw rate, and capped by the lane
  ahead, ``v <= v_max (d_front - r_stop) / (d_slow - r_stop)``.
* ``"avoid"`` (entered when ``d_near < avoid_enter_m``, left above ``avoid_exit_m``):
  slow in proportion to ``d_near`` and turn away from the nearest point, harder the
  nearer it is.
* ``"inner-corner"`` (entered when ``d_front < inner_enter_m``, left when ``d_front >
  inner_exit_m`` and the wall on the side is roughly parallel again): a left arc of
  radius ``inner_radius_m`` at ``inner_speed`` of ``v_max`` (the yaw rate at most
  ``w_max``, which widens the arc when it binds), slowed by the lane ahead.
* ``"outer-corner"`` (entered when the side wall is lost: no fit, or ``d >
  lost_enter_m``; left when a wall is back within ``lost_exit_m``): a right arc of
  radius ``d_wall`` at ``outer_speed`` of ``v_max`` (yaw rate at most ``w_max``) around
  where the wall ended.
* ``"search"``: at the start, before any wall is seen on the side: straight ahead at
  ``search_speed`` of ``v_max`` (a wall met ahead becomes an inner corner).

Where it is weak: each corner is a hand-made manoeuvre, so a corner that is not the
assumed shape (an acute one, a short wall stub) is handled by the wrong arc; switching
itself makes the yaw rate jump at every mode change; thresholds interact (a narrow gap
can trigger avoid and inner-corner in turn).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ...errors import ConfigError
from .common import (
    P_CAP,
    P_COMMON,
    P_D_WALL,
    P_V_MAX,
    P_W_LAW,
    S_COMMON,
    BaselineParams,
    CachedController,
    FloatBuf,
    FloatSeq,
    check_fraction,
    check_less,
    check_positive,
    compile_kernel,
    finish_command,
    fit_side_wall,
    front_clearance,
    larger,
    pairwise_sum,
    sector_indices,
    sector_min,
    sector_trig,
    smaller,
)

__all__ = ["MODE_NAMES", "SwitchingController", "SwitchingParams", "compile_core", "switching_step"]

MODE_NAMES = ("follow", "avoid", "inner-corner", "outer-corner", "search")
FOLLOW, AVOID, INNER, OUTER, SEARCH = range(5)

#: The ``SwitchingParams`` fields packed after the common ones, at ``P_COMMON + i``.
_PACKED = ("k_dist_per_m", "k_heading_per_s", "turn_slowdown", "r_stop_m", "d_slow_m",
           "lane_half_width_m", "side_range_m", "min_points", "avoid_enter_m", "avoid_exit_m",
           "avoid_gain", "avoid_speed", "inner_enter_m", "inner_exit_m", "inner_radius_m",
           "inner_speed", "aligned_rad", "lost_enter_m", "lost_exit_m", "outer_speed",
           "search_speed")  # fmt: skip
(P_K_DIST, P_K_HEADING, P_SLOWDOWN, P_R_STOP, P_D_SLOW, P_LANE, P_SIDE_RANGE, P_MIN_POINTS,
 P_AVOID_ENTER, P_AVOID_EXIT, P_AVOID_GAIN, P_AVOID_SPEED, P_INNER_ENTER, P_INNER_EXIT,
 P_INNER_RADIUS, P_INNER_SPEED, P_ALIGNED, P_LOST_ENTER, P_LOST_EXIT, P_OUTER_SPEED,
 P_SEARCH_SPEED) = range(P_COMMON, P_COMMON + len(_PACKED))  # fmt: skip
# State: the mode, an index into MODE_NAMES.
S_MODE = S_COMMON
STATE_SIZE = S_COMMON + 1
# Tables (``SwitchingController.kernel_tables``): the side sector's beams with cos and
# sin, the lane ahead's, and the beams ahead of the axle with their canonical angles.
T_SIDE, T_SIDE_COS, T_SIDE_SIN, T_AHEAD, T_AHEAD_COS, T_AHEAD_SIN, T_NEAR, T_NEAR_ANGLE = range(8)


@dataclass(frozen=True)
class SwitchingParams(BaselineParams):
    """Parameters of the switching controller (SI units; defaults tuned in paper-sim,
    see ``docs/baselines.md``).

    Attributes:
        (``side``, ``v_max_mps``, ``axle_m``, ``d_wall_m``, ``range_cap_m`` and
        ``control_period_s`` come from ``BaselineParams``.)
        law_w_max_radps: yaw-rate bound of every mode, rad/s.
        k_dist_per_m: ``k_dist``, reference heading slope per metre of distance error.
        k_heading_per_s: ``k_heading``, yaw rate per radian of heading error, 1/s.
        turn_slowdown: fraction of ``v_max`` given up at full yaw rate in ``follow``.
        r_stop_m, d_slow_m: the lane-ahead speed cap is 0 at ``r_stop`` and ``v_max`` at
            ``d_slow``, metres.
        lane_half_width_m: half width of the lane ahead read as ``d_front``, metres.
        side_half_angle_rad: half width of the side sector around -90 deg.
        side_range_m: side points farther than this are not wall, metres.
        min_points: fewest side points that make a wall.
        avoid_enter_m, avoid_exit_m: the avoid hysteresis band on ``d_near``, metres.
        avoid_speed: top speed fraction in ``avoid`` (0 at ``r_stop``).
        avoid_gain: yaw rate in ``avoid`` is ``w_max * clip(avoid_gain * (avoid_exit -
            d_near) / avoid_exit, 0.3, 1)`` away from the nearest point.
        inner_enter_m, inner_exit_m: the inner-corner band on ``d_front``, metres.
        inner_radius_m, inner_speed: the inner-corner arc radius (m) and speed fraction.
        aligned_rad: the side wall counts as parallel again below this ``|theta|``.
        lost_enter_m, lost_exit_m: the outer-corner band on the side distance, metres.
        outer_speed: the outer-corner speed fraction (the radius is ``d_wall``).
        search_speed: the search speed fraction.

    Raises:
        ConfigError: naming the field for a value out of range or a band whose
            enter/exit thresholds are the wrong way round.
    """

    law_w_max_radps: float = 1.5
    k_dist_per_m: float = 1.0
    k_heading_per_s: float = 2.0
    turn_slowdown: float = 0.5
    r_stop_m: float = 0.3
    d_slow_m: float = 2.0
    lane_half_width_m: float = 0.3
    side_half_angle_rad: float = math.radians(30.0)
    side_range_m: float = 2.0
    min_points: int = 5
    avoid_enter_m: float = 0.45
    avoid_exit_m: float = 0.6
    avoid_gain: float = 2.0
    avoid_speed: float = 0.4
    inner_enter_m: float = 1.6
    inner_exit_m: float = 1.8
    inner_radius_m: float = 0.25
    inner_speed: float = 0.4
    aligned_rad: float = math.radians(20.0)
    lost_enter_m: float = 1.6
    lost_exit_m: float = 1.3
    outer_speed: float = 0.5
    search_speed: float = 0.6

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(
            self, "law_w_max_radps", "k_dist_per_m", "lane_half_width_m",
            "k_heading_per_s", "d_slow_m", "side_half_angle_rad", "side_range_m",
            "avoid_enter_m", "avoid_exit_m", "avoid_gain", "inner_enter_m", "inner_exit_m",
            "inner_radius_m", "aligned_rad", "lost_enter_m", "lost_exit_m",
        )
        check_positive(self, "r_stop_m", "turn_slowdown", allow_zero=True)
        check_fraction(self, "avoid_speed", "inner_speed", "outer_speed", "search_speed")
        if self.turn_slowdown >= 1.0:
            raise ConfigError(f"must be < 1, got {self.turn_slowdown}", field="turn_slowdown")
        check_less(self, "r_stop_m", "d_slow_m")
        check_less(self, "avoid_enter_m", "avoid_exit_m")
        check_less(self, "r_stop_m", "avoid_exit_m")
        check_less(self, "inner_enter_m", "inner_exit_m")
        check_less(self, "lost_exit_m", "lost_enter_m")
        if isinstance(self.min_points, bool) or not isinstance(self.min_points, int) or self.min_points < 2:
            raise ConfigError(f"must be an integer >= 2, got {self.min_points!r}", field="min_points")

    def to_vector(self) -> npt.NDArray[np.float64]:
        """The kernel's packed parameters (``P_*``)."""
        return np.array(self.common_vector(self.law_w_max_radps) + [float(getattr(self, f)) for f in _PACKED])


def next_mode(mode: int, wall_d: float, aligned: bool, d_front: float, d_near: float, params: FloatSeq) -> int:
    """The supervisor: thresholds with hysteresis, most urgent first."""
    if d_near < params[P_AVOID_ENTER] or (mode == AVOID and d_near < params[P_AVOID_EXIT]):
        return AVOID
    if d_front < params[P_INNER_ENTER] or (
        mode == INNER and (d_front < params[P_INNER_EXIT] or not aligned)
    ):
        return INNER
    if math.isinf(wall_d):
        return SEARCH if mode == SEARCH else OUTER
    if mode == SEARCH or wall_d <= params[P_LOST_EXIT] or (mode == FOLLOW and wall_d <= params[P_LOST_ENTER]):
        return FOLLOW
    return OUTER  # the wall fell away to the side: arc around its end


def away_sign(view: FloatSeq, idx: Any, angles: FloatSeq, d_near: float) -> float:
    """+1 (turn left) when the nearest points ahead (``idx``, canonical ``angles``) lie
    on the wall side or dead ahead on average, -1 when on the open side."""
    near = [0.0] * len(idx)
    n = 0
    for k in range(len(idx)):
        if view[idx[k]] <= d_near + 1e-9:
            near[n] = angles[k]
            n += 1
    if n == 0:
        return 1.0
    return 1.0 if pairwise_sum(near, 0, n) / n <= 0.0 else -1.0


def switching_step(view: FloatSeq, stamp_s: float, tables: Any, params: FloatSeq, state: FloatBuf, out: FloatBuf) -> None:
    """One step of the switching scheme of the module docstring on the wall-side view of
    a new scan (``common.CachedController`` describes the arguments)."""
    cap_m = params[P_CAP]
    v_max = params[P_V_MAX]
    w_law = params[P_W_LAW]
    ok, wall_dist, wall_angle, _, _ = fit_side_wall(
        view, tables[T_SIDE], tables[T_SIDE_COS], tables[T_SIDE_SIN],
        smaller(params[P_SIDE_RANGE], cap_m), int(params[P_MIN_POINTS]),
    )  # fmt: skip
    wall_d = wall_dist if ok else math.inf
    # With no wall on the side there is nothing to align with: the corner turn ends
    # on the front clearance alone.
    aligned = not ok or abs(wall_angle) < params[P_ALIGNED]
    d_front = front_clearance(
        view, tables[T_AHEAD], tables[T_AHEAD_COS], tables[T_AHEAD_SIN], params[P_LANE], cap_m
    )
    d_near = sector_min(view, tables[T_NEAR])
    if d_near != d_near:
        d_near = 0.0  # nothing known ahead: treat as blocked
    mode = next_mode(int(state[S_MODE]), wall_d, aligned, d_front, d_near, params)
    state[S_MODE] = mode
    r_stop = params[P_R_STOP]
    cap = v_max * smaller(1.0, larger(0.0, (d_front - r_stop) / (params[P_D_SLOW] - r_stop)))
    if mode == AVOID:
        avoid_exit = params[P_AVOID_EXIT]
        closeness = smaller(1.0, params[P_AVOID_GAIN] * (avoid_exit - d_near) / avoid_exit)
        sign = away_sign(view, tables[T_NEAR], tables[T_NEAR_ANGLE], d_near)
        w = w_law * larger(closeness, 0.3) * sign
        v = v_max * params[P_AVOID_SPEED] * larger(0.0, (d_near - r_stop) / (avoid_exit - r_stop))
    elif mode == INNER:
        v = params[P_INNER_SPEED] * v_max
        w = smaller(v / params[P_INNER_RADIUS], w_law)
    elif mode == OUTER:
        v = params[P_OUTER_SPEED] * v_max
        w = -smaller(v / params[P_D_WALL], w_law)
    elif mode == SEARCH:
        v = params[P_SEARCH_SPEED] * v_max
        w = 0.0
    else:
        psi_ref = -math.atan(params[P_K_DIST] * (wall_dist - params[P_D_WALL]))
        w = w_law * math.tanh(params[P_K_HEADING] * (psi_ref + wall_angle) / w_law)
        v = v_max * (1.0 - params[P_SLOWDOWN] * abs(w) / w_law)
    finish_command(smaller(v, cap), w, mode, d_front, params, out)


_KERNEL = ("next_mode", "away_sign", "switching_step")


def compile_core(jit: Any) -> Any:
    """``switching_step`` and its callees compiled with ``jit`` (``common.compile_kernel``)."""
    return compile_kernel(jit, globals(), _KERNEL)


class SwitchingController(CachedController):
    """The switching scheme of the module docstring behind the ``Controller`` protocol.

    ``mode`` (the current mode name) is public for inspection.
    """

    mode_names: tuple[str, ...] = MODE_NAMES
    kernel = staticmethod(switching_step)

    def __init__(self, params: SwitchingParams | None = None) -> None:
        super().__init__(params if params is not None else SwitchingParams())

    @property
    def mode(self) -> str:
        """The supervisor's current mode."""
        return MODE_NAMES[int(self._state[S_MODE])]

    def initial_state(self) -> npt.NDArray[np.float64]:
        state = np.full(STATE_SIZE, math.nan)
        state[S_MODE] = SEARCH
        return state

    def kernel_tables(self, angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> tuple[npt.NDArray[Any], ...]:
        half = self.params.side_half_angle_rad
        angles = self.canonical_angles(angle_min_rad, angle_increment_rad, num_beams)
        near = sector_indices(angles, -0.5 * math.pi, 0.5 * math.pi)
        return (
            *sector_trig(angles, -0.5 * math.pi - half, -0.5 * math.pi + half),
            *sector_trig(angles, -0.5 * math.pi + 1e-9, 0.5 * math.pi - 1e-9),
            near,
            angles[near],
        )
