"""A reactive finite-state-machine wall follower on scan sectors.

Sources: Y. Ando and S. Yuta, "Following a wall by an autonomous mobile robot with a
sonar-ring", ICRA 1995 (ref. [12] of the DVW paper): a ring of 12 sonars, situations
classified from their readings, if-then rules per situation; and the Player/Stage
wall-following example clients (libplayerc++; states wall-following, collision
avoidance, wall searching), the usual laser version of the same idea. We read the
lidar as Ando's ring: 12 sectors of 30 degrees, each reading its nearest known range.

Sectors used (canonical frame, wall on the right, see ``common``; centre +- 15 deg):
``F`` at 0, ``FR`` at -30, ``R60`` at -60, ``R`` at -90, ``R120`` at -120 degrees.
``side = min(R60, R, R120)`` (the nearest wall point on the side, which for a heading
within 45 degrees of the wall is the perpendicular distance). An unknown front sector
reads 0 (blocked), an unknown side sector reads the range cap (no wall).

States and rules (checked in this order every step):

* any state: ``F < stop_m`` or ``FR < stop_m`` -> ``"inner-corner"`` (turn on the spot).
* ``"find-wall"``: straight ahead at ``find_speed``; ``side < found_m`` -> follow;
  ``F < inner_enter_m`` -> inner-corner.
* ``"follow"``: ``F < inner_enter_m`` or ``FR < d_wall`` (something nearer ahead on the
  wall side than the wall itself) -> inner-corner; ``side > lost_m`` -> outer-corner;
  else ``w = k_dist (d_wall - side) + k_angle (R120 - R60)`` (too close: turn away;
  the front half of the wall nearer than the rear half: turn away), saturated at
  ``w_max``, and the speed rule: ``v_max`` when ``|w| < w_max / 2``, else half of it.
* ``"inner-corner"``: turn left at ``w_max`` creeping at ``turn_speed`` (standing when
  ``F < stop_m``); ``F > inner_exit_m`` and ``FR > d_wall`` -> follow.
* ``"outer-corner"``: a right arc of radius ``outer_radius_m`` at ``outer_speed`` (the
  yaw rate at most ``w_max``, which widens the arc when it binds);
  ``side < found_m`` -> follow; ``F < inner_enter_m`` -> inner-corner.

Speeds are fractions of ``v_max``.

Where it is weak: every state has one fixed action, so the yaw rate jumps at every
transition and the path at a corner is the same arc whatever the corner looks like;
30-degree sectors blur the wall angle; a narrow gap on the wall side reads as an outer
corner and the robot turns into it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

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
    larger,
    sector_indices,
    sector_min,
    smaller,
)

__all__ = ["MODE_NAMES", "FSMController", "FSMParams", "compile_core", "fsm_step"]

_HALF_SECTOR = math.radians(15.0)

MODE_NAMES = ("follow", "inner-corner", "outer-corner", "find-wall")
FOLLOW, INNER, OUTER, FIND = range(4)

#: The ``FSMParams`` fields packed after the common ones, at ``P_COMMON + i``.
_PACKED = ("k_dist_radps_per_m", "k_angle_radps_per_m", "stop_m", "inner_enter_m", "inner_exit_m",
           "found_m", "lost_m", "find_speed", "turn_speed", "outer_speed", "outer_radius_m")  # fmt: skip
(P_K_DIST, P_K_ANGLE, P_STOP, P_INNER_ENTER, P_INNER_EXIT, P_FOUND, P_LOST, P_FIND_SPEED,
 P_TURN_SPEED, P_OUTER_SPEED, P_OUTER_RADIUS) = range(P_COMMON, P_COMMON + len(_PACKED))  # fmt: skip
# State: the FSM's state, an index into MODE_NAMES.
S_STATE = S_COMMON
STATE_SIZE = S_COMMON + 1
# Tables: the sectors F, FR, R60, R (R90), R120 (``FSMController.kernel_tables``).
T_F, T_FR, T_R60, T_R90, T_R120 = range(5)
_SECTOR_CENTRES_DEG = (0.0, -30.0, -60.0, -90.0, -120.0)


@dataclass(frozen=True)
class FSMParams(BaselineParams):
    """Parameters of the reactive FSM (SI units; defaults tuned in paper-sim, see
    ``docs/baselines.md``).

    Attributes:
        (``side``, ``v_max_mps``, ``axle_m``, ``d_wall_m``, ``range_cap_m`` and
        ``control_period_s`` come from ``BaselineParams``.)
        law_w_max_radps: the turn rate of the turning states and the follow saturation.
        k_dist_radps_per_m: follow yaw rate per metre of side-distance error.
        k_angle_radps_per_m: follow yaw rate per metre of ``R120 - R60``.
        stop_m: nearer than this ahead: stand and turn, metres.
        inner_enter_m, inner_exit_m: the inner-corner band on ``F``, metres.
        found_m: a side reading below this is a wall to follow, metres.
        lost_m: a side reading above this means the wall ended, metres.
        find_speed, turn_speed, outer_speed: speed fractions of the states.
        outer_radius_m: the outer-corner arc radius, metres.

    Raises:
        ConfigError: naming the field for a value out of range or thresholds in the
            wrong order.
    """

    law_w_max_radps: float = 1.2
    k_dist_radps_per_m: float = 1.5
    k_angle_radps_per_m: float = 2.0
    stop_m: float = 0.35
    inner_enter_m: float = 1.2
    inner_exit_m: float = 1.6
    found_m: float = 1.2
    lost_m: float = 1.6
    find_speed: float = 0.6
    turn_speed: float = 0.2
    outer_speed: float = 0.5
    outer_radius_m: float = 0.3

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(
            self, "law_w_max_radps", "stop_m", "inner_enter_m", "inner_exit_m", "found_m", "lost_m",
            "outer_radius_m",
        )
        check_positive(self, "k_dist_radps_per_m", "k_angle_radps_per_m", allow_zero=True)
        check_fraction(self, "find_speed", "turn_speed", "outer_speed")
        check_less(self, "stop_m", "inner_enter_m")
        check_less(self, "inner_enter_m", "inner_exit_m")
        check_less(self, "found_m", "lost_m")

    def to_vector(self) -> npt.NDArray[np.float64]:
        """The kernel's packed parameters (``P_*``)."""
        return np.array(self.common_vector(self.law_w_max_radps) + [getattr(self, f) for f in _PACKED])


def sector_or(view: FloatSeq, idx: Any, unknown: float) -> float:
    """``sector_min`` of the sector ``idx``, ``unknown`` when it reads nothing."""
    r = sector_min(view, idx)
    return unknown if r != r else r


def next_state(state: int, front: float, front_right: float, side: float, params: FloatSeq) -> int:
    """The transition rules of the module docstring."""
    stop = params[P_STOP]
    if front < stop or front_right < stop:
        return INNER
    if state == INNER:
        done = front > params[P_INNER_EXIT] and front_right > params[P_D_WALL]
        return FOLLOW if done else INNER
    if front < params[P_INNER_ENTER]:
        return INNER
    if state == FOLLOW:
        if front_right < params[P_D_WALL]:
            return INNER
        return OUTER if side > params[P_LOST] else FOLLOW
    # find-wall and outer-corner both end when a wall is found on the side.
    return FOLLOW if side < params[P_FOUND] else state


def fsm_step(view: FloatSeq, stamp_s: float, tables: Any, params: FloatSeq, state: FloatBuf, out: FloatBuf) -> None:
    """One step of the FSM of the module docstring on the wall-side view of a new scan
    (``common.CachedController`` describes the arguments)."""
    cap = params[P_CAP]
    front = sector_or(view, tables[T_F], 0.0)
    front_right = sector_or(view, tables[T_FR], 0.0)
    r60 = sector_or(view, tables[T_R60], cap)
    r90 = sector_or(view, tables[T_R90], cap)
    r120 = sector_or(view, tables[T_R120], cap)
    side = smaller(smaller(r60, r90), r120)
    s = next_state(int(state[S_STATE]), front, front_right, side, params)
    state[S_STATE] = s
    v_max = params[P_V_MAX]
    w_law = params[P_W_LAW]
    if s == INNER:
        v = 0.0 if smaller(front, front_right) < params[P_STOP] else params[P_TURN_SPEED] * v_max
        finish_command(v, w_law, s, front, params, out)
    elif s == OUTER:
        v = params[P_OUTER_SPEED] * v_max
        finish_command(v, -smaller(v / params[P_OUTER_RADIUS], w_law), s, front, params, out)
    elif s == FIND:
        finish_command(params[P_FIND_SPEED] * v_max, 0.0, s, front, params, out)
    else:
        w = params[P_K_DIST] * (params[P_D_WALL] - side) + params[P_K_ANGLE] * (r120 - r60)
        w = smaller(larger(w, -w_law), w_law)
        v = v_max if abs(w) < 0.5 * w_law else 0.5 * v_max
        finish_command(v, w, s, front, params, out)


_KERNEL = ("sector_or", "next_state", "fsm_step")


def compile_core(jit: Any) -> Any:
    """``fsm_step`` and its callees compiled with ``jit`` (``common.compile_kernel``)."""
    return compile_kernel(jit, globals(), _KERNEL)


class FSMController(CachedController):
    """The sector FSM of the module docstring behind the ``Controller`` protocol.

    ``state`` (the current state name) is public for inspection.
    """

    mode_names: tuple[str, ...] = MODE_NAMES
    kernel = staticmethod(fsm_step)

    def __init__(self, params: FSMParams | None = None) -> None:
        super().__init__(params if params is not None else FSMParams())

    @property
    def state(self) -> str:
        """The FSM's current state."""
        return MODE_NAMES[int(self._state[S_STATE])]

    def initial_state(self) -> npt.NDArray[np.float64]:
        state = np.full(STATE_SIZE, math.nan)
        state[S_STATE] = FIND
        return state

    def kernel_tables(self, angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> tuple[npt.NDArray[Any], ...]:
        angles = self.canonical_angles(angle_min_rad, angle_increment_rad, num_beams)
        return tuple(
            sector_indices(angles, math.radians(c) - _HALF_SECTOR, math.radians(c) + _HALF_SECTOR)
            for c in _SECTOR_CENTRES_DEG
        )
