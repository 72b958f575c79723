"""Two-beam PD wall following: the F1TENTH / MIT RACECAR wall-following lab controller.

Source: the F1TENTH course's "Lab: Wall Following" (University of Pennsylvania, derived
from MIT's RACECAR labs), which every F1TENTH team starts from. In the canonical frame
(wall on the right, see ``common``), with beam ``b`` perpendicular to the wall side at
-90 degrees and beam ``a`` at ``-90 + theta`` degrees (``0 < theta <= 70``):

    alpha   = atan((a cos(theta) - b) / (a sin(theta)))    wall angle to the heading
    D_t     = b cos(alpha)                                  distance to the wall now
    D_t+1   = D_t + L sin(alpha)                            ... projected L metres ahead
    e       = D_t+1 - d_wall                                (> 0: too far)
    delta   = -(Kp e + Kd de/dt)                            steering angle, saturated
    speed   = 1.5, 1.0, 0.5 m/s for |delta| in [0, 10), [10, 20), [20, ...) degrees

The lab drives a car; a differential-drive robot has no steering angle. We keep the
lab's law in steering units and map it through the car's bicycle kinematics,
``w = v_step tan(delta) / wheelbase``, with ``v_step`` the stepped speed. So the robot
drives the same curvature the car would (and the lab's gains keep their meaning), the
speed steps are the lab's 1.5 / 1.0 / 0.5 m/s scaled to ``v_max`` (1, 2/3, 1/3), and the
yaw rate is bounded by ``v_max tan(delta_max) / wheelbase``.

The lab pairs wall following with its automatic emergency braking (AEB) node; we fold
that in as a speed cap from the free lane ahead, ``v <= (x_free - stop_distance) / ttc``
(``common.front_clearance``). The braking caps ``v`` but not ``w``: a diff-drive robot
keeps turning when it brakes, so at an inner corner it turns on the spot instead of
stopping dead (the car could not). A no-return beam reads the range cap (5 m), as the
lab's ``inf`` replacement does, which makes the law turn toward the wall at an outer
corner. An unknown beam (NaN) leaves ``alpha`` undefined: the robot then goes straight
at the lowest step speed (mode ``"blind"``) until both beams read again.

Modes: ``"follow"``, ``"brake"`` (the AEB cap is below the step speed), ``"no-wall"``
(beam ``b`` sees nothing within the cap; the law then turns toward the wall side),
``"blind"``.

Where it is weak: two beams see one small patch of wall, so a wall that ends or turns is
found late (outer corners are cut wide, inner corners are met by braking); an obstacle
ahead that is not on the wall side only brakes the robot, it does not steer around it.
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
    P_PERIOD,
    P_V_MAX,
    S_COMMON,
    BaselineParams,
    CachedController,
    FloatBuf,
    FloatSeq,
    check_positive,
    compile_kernel,
    finish_command,
    front_clearance,
    larger,
    nearest_known,
    sector_trig,
    smaller,
    step_time,
    window_indices,
)

__all__ = ["MODE_NAMES", "TwoBeamPDController", "TwoBeamPDParams", "compile_core", "two_beam_pd_step"]

_DEFAULT_STEPS = ((math.radians(10.0), 1.0), (math.radians(20.0), 2.0 / 3.0), (math.inf, 1.0 / 3.0))

MODE_NAMES = ("follow", "brake", "no-wall", "blind")
MODE_FOLLOW, MODE_BRAKE, MODE_NO_WALL, MODE_BLIND = range(4)

# Packed parameters after the common ones (``TwoBeamPDParams.to_vector``).
P_BEAM_GAP = P_COMMON
P_LOOKAHEAD = P_COMMON + 1
P_KP = P_COMMON + 2
P_KD = P_COMMON + 3
P_STEER_MAX = P_COMMON + 4
P_WHEELBASE = P_COMMON + 5
P_TTC = P_COMMON + 6
P_STOP = P_COMMON + 7
P_LANE = P_COMMON + 8
P_N_STEPS = P_COMMON + 9
P_STEPS = P_COMMON + 10  # (limit_rad, fraction) pairs of the speed table
# State: the previous error, m (NaN: none, after a reset or a blind step).
S_PREV_ERROR = S_COMMON
STATE_SIZE = S_COMMON + 1
# Tables (``TwoBeamPDController.kernel_tables``).
T_BEAM_A, T_BEAM_B, T_AHEAD, T_AHEAD_COS, T_AHEAD_SIN = range(5)


@dataclass(frozen=True)
class TwoBeamPDParams(BaselineParams):
    """Parameters of the two-beam PD controller (SI units; the defaults are the tuned
    paper-sim values, see ``docs/baselines.md``).

    Attributes:
        (``side``, ``v_max_mps``, ``axle_m``, ``d_wall_m``, ``range_cap_m`` and
        ``control_period_s`` come from ``BaselineParams``; ``v_max_mps`` plays the lab's
        1.5 m/s step, ``control_period_s`` is the D term's step without stamps.)
        beam_gap_rad: ``theta``, angle from beam ``b`` (-90 deg) forward to beam ``a``.
        lookahead_m: ``L``, how far ahead the distance is projected, metres.
        kp_rad_per_m: ``Kp``, steering radians per metre of error.
        kd_rad_s_per_m: ``Kd``, steering radians per metre/second of error rate.
        steer_max_rad: steering saturation (the F1TENTH car's 0.4189 rad).
        wheelbase_m: the virtual car's wheelbase for the bicycle mapping (F1TENTH 0.33).
        speed_steps: ``((|delta| limit, fraction of v_max), ...)`` in increasing limits,
            the last limit ``inf``: the lab's speed table.
        ttc_s: AEB time to collision: speed at most ``(x_free - stop_distance) / ttc``.
        stop_distance_m: AEB free distance at which the robot stands still, metres.
        lane_half_width_m: half width of the lane ahead the AEB watches, metres.
        beam_window_rad: a beam that reads unknown (NaN) is replaced by the nearest
            known beam within this angle of it.

    Raises:
        ConfigError: naming the field for a value out of range.
    """

    beam_gap_rad: float = math.radians(70.0)
    lookahead_m: float = 1.25
    kp_rad_per_m: float = 1.0
    kd_rad_s_per_m: float = 0.2
    steer_max_rad: float = 0.4189
    wheelbase_m: float = 0.33
    speed_steps: tuple[tuple[float, float], ...] = _DEFAULT_STEPS
    ttc_s: float = 1.0
    stop_distance_m: float = 0.3
    lane_half_width_m: float = 0.25
    beam_window_rad: float = math.radians(1.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(
            self, "beam_gap_rad", "lookahead_m", "steer_max_rad", "wheelbase_m", "ttc_s",
            "lane_half_width_m",
        )
        check_positive(self, "kp_rad_per_m", "kd_rad_s_per_m", "stop_distance_m",
                       "beam_window_rad", allow_zero=True)
        if self.beam_gap_rad >= 0.5 * math.pi:
            raise ConfigError(f"must be < pi/2 (90 deg), got {self.beam_gap_rad}", field="beam_gap_rad")
        if self.steer_max_rad >= 0.5 * math.pi:
            raise ConfigError(f"must be < pi/2, got {self.steer_max_rad}", field="steer_max_rad")
        self._check_steps()

    def _check_steps(self) -> None:
        try:
            steps = tuple((float(lim), float(frac)) for lim, frac in self.speed_steps)
        except (TypeError, ValueError):
            raise ConfigError("expected ((limit_rad, fraction), ...)", field="speed_steps") from None
        if not steps or steps[-1][0] != math.inf:
            raise ConfigError("the last step's limit must be inf", field="speed_steps")
        limits = [lim for lim, _ in steps]
        if any(not lo < hi for lo, hi in zip(limits[:-1], limits[1:], strict=True)) or limits[0] <= 0:
            raise ConfigError(f"limits must be > 0 and increasing, got {limits}", field="speed_steps")
        if any(not 0.0 < frac <= 1.0 for _, frac in steps):
            raise ConfigError("fractions of v_max must be in (0, 1]", field="speed_steps")
        object.__setattr__(self, "speed_steps", steps)

    @property
    def law_w_max_radps(self) -> float:
        """The largest yaw rate the law commands, rad/s."""
        return self.v_max_mps * math.tan(self.steer_max_rad) / self.wheelbase_m

    def to_vector(self) -> npt.NDArray[np.float64]:
        """The kernel's packed parameters (``P_*``), the speed table last."""
        vec = self.common_vector(self.law_w_max_radps) + [0.0] * (P_STEPS - P_COMMON)
        vec[P_BEAM_GAP] = self.beam_gap_rad
        vec[P_LOOKAHEAD] = self.lookahead_m
        vec[P_KP] = self.kp_rad_per_m
        vec[P_KD] = self.kd_rad_s_per_m
        vec[P_STEER_MAX] = self.steer_max_rad
        vec[P_WHEELBASE] = self.wheelbase_m
        vec[P_TTC] = self.ttc_s
        vec[P_STOP] = self.stop_distance_m
        vec[P_LANE] = self.lane_half_width_m
        vec[P_N_STEPS] = len(self.speed_steps)
        for limit, fraction in self.speed_steps:
            vec += [limit, fraction]
        return np.array(vec)


def step_fraction(steer_rad: float, params: FloatSeq) -> float:
    """The speed table's fraction of ``v_max`` for the steering angle ``steer_rad``."""
    n = int(params[P_N_STEPS])
    for k in range(n):
        if abs(steer_rad) < params[P_STEPS + 2 * k]:
            return params[P_STEPS + 2 * k + 1]
    return params[P_STEPS + 2 * n - 1]


def two_beam_pd_step(view: FloatSeq, stamp_s: float, tables: Any, params: FloatSeq, state: FloatBuf, out: FloatBuf) -> None:
    """One step of the law of the module docstring on the wall-side view of a new scan
    (``common.CachedController`` describes the arguments)."""
    dt_s = step_time(stamp_s, state, params[P_PERIOD])
    cap = params[P_CAP]
    theta = params[P_BEAM_GAP]
    a = nearest_known(view, tables[T_BEAM_A])
    b = nearest_known(view, tables[T_BEAM_B])
    if a != a or b != b:
        mode = MODE_BLIND
        steer = 0.0
        state[S_PREV_ERROR] = math.nan
    else:
        alpha = math.atan2(a * math.cos(theta) - b, a * math.sin(theta))
        error = b * math.cos(alpha) + params[P_LOOKAHEAD] * math.sin(alpha) - params[P_D_WALL]
        prev = state[S_PREV_ERROR]
        rate = 0.0 if prev != prev else (error - prev) / dt_s
        state[S_PREV_ERROR] = error
        steer = -(params[P_KP] * error + params[P_KD] * rate)
        steer_max = params[P_STEER_MAX]
        steer = smaller(larger(steer, -steer_max), steer_max)
        mode = MODE_NO_WALL if b >= cap else MODE_FOLLOW
    if mode == MODE_BLIND:
        fraction = params[P_STEPS + 2 * int(params[P_N_STEPS]) - 1]
    else:
        fraction = step_fraction(steer, params)
    v_step = fraction * params[P_V_MAX]
    w = v_step * math.tan(steer) / params[P_WHEELBASE]
    d_front = front_clearance(
        view, tables[T_AHEAD], tables[T_AHEAD_COS], tables[T_AHEAD_SIN], params[P_LANE], cap
    )
    v_aeb = (d_front - params[P_STOP]) / params[P_TTC]
    if v_aeb < 0.0:
        v_aeb = 0.0
    if v_aeb < v_step:
        finish_command(v_aeb, w, MODE_BRAKE, d_front, params, out)
    else:
        finish_command(v_step, w, mode, d_front, params, out)


_KERNEL = ("step_fraction", "two_beam_pd_step")


def compile_core(jit: Any) -> Any:
    """``two_beam_pd_step`` and its callees compiled with ``jit`` (``common.compile_kernel``)."""
    return compile_kernel(jit, globals(), _KERNEL)


class TwoBeamPDController(CachedController):
    """The F1TENTH two-beam PD law (module docstring) behind the ``Controller`` protocol."""

    mode_names: tuple[str, ...] = MODE_NAMES
    kernel = staticmethod(two_beam_pd_step)

    def __init__(self, params: TwoBeamPDParams | None = None) -> None:
        super().__init__(params if params is not None else TwoBeamPDParams())

    def initial_state(self) -> npt.NDArray[np.float64]:
        return np.full(STATE_SIZE, math.nan)  # no stamp, no previous error

    def kernel_tables(self, angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> tuple[npt.NDArray[Any], ...]:
        p = self.params
        angles = self.canonical_angles(angle_min_rad, angle_increment_rad, num_beams)
        ahead = sector_trig(angles, -0.5 * math.pi + 1e-9, 0.5 * math.pi - 1e-9)
        return (
            window_indices(angles, -0.5 * math.pi + p.beam_gap_rad, p.beam_window_rad),
            window_indices(angles, -0.5 * math.pi, p.beam_window_rad),
            *ahead,
        )
