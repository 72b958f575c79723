"""The dynamic-virtual-wall maths as pure functions in the numba ``njit`` subset.

Everything here works on floats, ints and flat sequences indexed by ints (float64 /
int64 numpy arrays, or plain Python lists, which are faster in CPython), uses only the
``math`` module, explicit loops, no exceptions and no Python objects. The module does
not import numba: :class:`wallfollow.control.dvw.DVWController` calls these functions
as plain Python, and the simulator's fast path compiles the very same source with
:func:`compile_core`, so the two paths cannot drift apart.

Frames (REP 103): robot frame, x forward, y left, angles counter-clockwise. The paper
follows a wall on the right (negative beam angles); a left wall uses mirrored beam
angles (see :class:`wallfollow.control.dvw_params.DVWParams`).

Sign convention (docs/paper.md §4). With the fitted line ``y = a x + b`` (eq. 4),
``d = |b| / sqrt(1 + a^2)`` and ``theta = atan(a)``, the distance error is signed by the
side::

    d1 = s * (d - d_wall),  s = -1 for a right wall, +1 for a left wall   (eq. 9, signed)
    dv = Kp_theta*theta + Kd_theta*theta' + Kp_d*d1 + Kd_d*d1'            (eq. 12)

so eq. (12) holds literally on both sides: too far from a right wall gives ``d1 < 0``,
``dv < 0``, a right turn toward the wall; a wall turning left ahead gives ``theta > 0``,
``dv > 0``, a left turn, on either side. ``theta'`` and ``d1'`` are the changes since
the previous call (not divided by the step), 0 on the first call with a wall.

Packed vectors (all float64; lists work too):

* ``params``: ``P_SIZE`` entries at the ``P_*`` indices, built by
  ``DVWParams.to_vector()``.
* ``state``: ``STATE_SIZE`` entries at the ``S_*`` indices, all 0 after a reset
  (:func:`new_state`); :func:`dvw_step` updates it in place.
* ``out``: ``out_size(n_wall)`` entries: the ``O_*`` scalars, then from ``O_POINTS``
  the robot-frame wall points ``x0, y0, x1, y1, ...`` of this scan (``out[O_N_VALID]``
  of them).

Modes (``out[O_MODE]``, names in ``MODE_NAMES``):

* ``MODE_FOLLOW`` ("follow"): a wall was fitted, v > 0.
* ``MODE_STOP_TURN`` ("stop-turn"): a wall was fitted, v = 0 (obstacle at r_safe); the
  PD law still turns the robot in place (the paper's dead-end escape, no switch), at
  least at ``stop_turn_w_radps`` away from the wall (:func:`stop_turn_dv`, a safety
  addition: where eq. (12)'s angle and distance terms cancel, the paper's law alone
  would stand still for good). On a drive with a wheel acceleration limit the stop
  also fires when the path the body sweeps while it brakes reaches a return
  (:func:`swept_path_blocked`), and while the wheels a command meets still move (the
  drive model's prediction, :func:`drive_predict`) it first brakes: ``v = 0`` on the
  wheel difference they drive, in any mode (safety additions).
* ``MODE_HOLD`` ("hold"): no usable fit this call; for up to ``hold_steps`` consecutive
  calls the last wall's d and theta drive eq. (12) with derivative terms 0.
* ``MODE_SEARCH`` ("search"): no usable fit for longer than that: a slow arc toward the
  wall side, ``v = min(search_v, speed law)``, ``w = s * search_w``.
* ``MODE_NO_WALL`` ("no-wall"): like search, but no wall has been seen since the reset.

Every command then passes :func:`limit_turn_rate`: with ``|w| > w_max_radps`` both v and
w are scaled by ``w_max / |w|``, so the robot stays on the arc eq. (12) asked for (``inf``:
no limit, the paper's setting).
"""

from __future__ import annotations

import math
import types
from collections.abc import Callable, MutableSequence, Sequence
from typing import Any

__all__ = [
    "MODE_FOLLOW",
    "MODE_HOLD",
    "MODE_NAMES",
    "MODE_NO_WALL",
    "MODE_SEARCH",
    "MODE_STOP_TURN",
    "OUT_SCALARS",
    "O_A",
    "O_B",
    "O_D",
    "O_DV",
    "O_D_FRONT",
    "O_MODE",
    "O_N",
    "O_N_VALID",
    "O_POINTS",
    "O_RESIDUAL",
    "O_THETA",
    "O_V",
    "O_W",
    "PARAM_NAMES",
    "P_AXLE",
    "P_BODY_LEAD",
    "P_DELAY_STEPS",
    "P_D_EFFECT",
    "P_D_WALL",
    "P_FIT_RANGE",
    "P_FRONT_CLIP",
    "P_HOLD_STEPS",
    "P_KD_D",
    "P_KD_THETA",
    "P_KP_D",
    "P_KP_THETA",
    "P_N_FRONT",
    "P_R_SAFE",
    "P_SEARCH_V",
    "P_SEARCH_W",
    "P_SIDE",
    "P_SIZE",
    "P_STOP_TURN_W",
    "P_V_MAX",
    "P_WHEEL_CHANGE",
    "P_WHEEL_MAX",
    "P_W_MAX",
    "P_DT",
    "MAX_DRIVE_DELAY_STEPS",
    "STATE_SIZE",
    "S_FIFO",
    "S_FIFO_HEAD",
    "S_HAS_PREV",
    "S_HAS_WALL",
    "S_MISSES",
    "S_PREV_D1",
    "S_PREV_THETA",
    "S_WALL_A",
    "S_WALL_B",
    "S_WALL_D",
    "S_WALL_N",
    "S_WALL_RESIDUAL",
    "S_WALL_THETA",
    "S_WHEEL_L",
    "S_WHEEL_R",
    "body_blocked",
    "compile_core",
    "distance_error",
    "drive_predict",
    "drive_record",
    "drive_wheels",
    "dvw_step",
    "fit_line",
    "fit_residual",
    "front_distance",
    "front_reading",
    "limit_turn_rate",
    "line_distance_angle",
    "new_state",
    "out_size",
    "pd_delta_v",
    "speed_law",
    "swept_path_blocked",
    "swept_path_steps",
    "stop_turn_dv",
    "wall_points",
    "wheel_speeds",
]

FloatSeq = Sequence[float]
IntSeq = Sequence[int]
FloatBuf = MutableSequence[float]

# ---------------------------------------------------------------------- packed layouts
P_FIT_RANGE = 0
P_FRONT_CLIP = 1
P_R_SAFE = 2
P_D_EFFECT = 3
P_V_MAX = 4
P_D_WALL = 5
P_KP_THETA = 6
P_KD_THETA = 7
P_KP_D = 8
P_KD_D = 9
P_AXLE = 10
P_SIDE = 11  # s: -1.0 right wall, +1.0 left wall
P_HOLD_STEPS = 12
P_SEARCH_V = 13
P_SEARCH_W = 14
P_STOP_TURN_W = 15
P_W_MAX = 16  # inf: no turn-rate limit
P_N_FRONT = 17  # how many of the front beams are eq. (3)'s; the body stop's beams follow
P_BODY_LEAD = 18  # s of travel at eq. (8)'s speed the body stop adds to r_safe (0: none)
P_DELAY_STEPS = 19  # the drive's delay, whole control steps (0: commands act at once)
P_WHEEL_MAX = 20  # the drive's wheel speed limit, m/s (inf: none)
P_WHEEL_CHANGE = 21  # the largest change of a wheel's speed in one control step, m/s (inf: none)
P_DT = 22  # the control step the drive model assumes, s
P_SIZE = 23
#: ``DVWParams`` field (or property) behind each ``P_*`` index (``side`` is packed as -1 / +1).
PARAM_NAMES = (
    "fit_range_m",
    "front_clip_m",
    "r_safe_m",
    "d_effect_m",
    "v_max_mps",
    "d_wall_m",
    "kp_theta",
    "kd_theta",
    "kp_d",
    "kd_d",
    "axle_m",
    "side",
    "hold_steps",
    "search_v_mps",
    "search_w_radps",
    "stop_turn_w_radps",
    "w_max_radps",
    "n_front_beams",
    "body_stop_lead_s",
    "drive_delay_steps",
    "wheel_speed_max_mps",
    "wheel_step_change_mps",
    "control_period_s",
)

S_HAS_PREV = 0  # 1.0 when the previous call fitted a wall (derivative memory is valid)
S_PREV_THETA = 1
S_PREV_D1 = 2
S_MISSES = 3  # consecutive calls without a usable fit (capped at hold_steps + 1)
S_HAS_WALL = 4  # 1.0 once a wall has been fitted since the reset
S_WALL_A = 5  # the last fitted wall, held in "hold" mode
S_WALL_B = 6
S_WALL_D = 7
S_WALL_THETA = 8
S_WALL_N = 9
S_WALL_RESIDUAL = 10
# The drive model (see drive_record): the wheel speeds the motors drive this step, m/s
# (left, right; 0 after a reset: at rest), and the commands still in the drive's delay,
# a ring of (v, w) pairs with its oldest at S_FIFO_HEAD.
S_WHEEL_L = 11
S_WHEEL_R = 12
S_FIFO_HEAD = 13
S_FIFO = 14
#: The longest drive delay the state holds, control steps.
MAX_DRIVE_DELAY_STEPS = 10
STATE_SIZE = S_FIFO + 2 * MAX_DRIVE_DELAY_STEPS

O_V = 0  # forward speed v, m/s (eq. 8)
O_W = 1  # yaw rate w, rad/s (eq. 11)
O_DV = 2  # wheel speed difference dv, m/s (eq. 12); v_l = v - dv, v_r = v + dv (eq. 10)
O_MODE = 3  # one of the MODE_* codes
O_A = 4  # the wall in the command (this fit, or the held wall): slope a (eq. 5)
O_B = 5  # intercept b, m (eq. 7)
O_D = 6  # distance d, m
O_THETA = 7  # angle theta, rad
O_N = 8  # its number of points N (0 without a wall)
O_D_FRONT = 9  # d_o, m (eq. 3)
O_RESIDUAL = 10  # its RMS perpendicular residual, m
O_N_VALID = 11  # valid wall points in this scan
OUT_SCALARS = 12
O_POINTS = OUT_SCALARS  # x0, y0, x1, y1, ... of this scan's valid wall points

MODE_FOLLOW = 0
MODE_STOP_TURN = 1
MODE_HOLD = 2
MODE_SEARCH = 3
MODE_NO_WALL = 4
MODE_NAMES = ("follow", "stop-turn", "hold", "search", "no-wall")

#: The body stop's corridor: returns ahead within ``r_safe_m`` and within this share of
#: ``r_safe_m`` of the heading line (0.25 m of the paper's 0.3 m: the 0.2 m body and 5 cm)
#: lie in the path the body sweeps; one beside the body is passed, not hit.
BODY_HALF_WIDTH_SHARE = 5.0 / 6.0

# Eq. (5) is singular when all x_i are (numerically) equal: a wall straight ahead seen
# by collinear-x beams. The tolerance is relative to sum x^2 so it is scale-free.
_SINGULAR_REL = 1e-9
_SINGULAR_ABS = 1e-12


def out_size(n_wall: int) -> int:
    """Length of the ``out`` vector for ``n_wall`` wall beams."""
    return OUT_SCALARS + 2 * n_wall


def new_state() -> list[float]:
    """A fresh (reset) state vector: ``STATE_SIZE`` zeros."""
    return [0.0] * STATE_SIZE


# ---------------------------------------------------------------------- front: eq. (3)
def front_reading(r: float, range_min_m: float, range_max_m: float, clip_m: float) -> float:
    """One front beam's range for eq. (3), metres, or NaN when it is unknown.

    REP 117: a measurement (``range_min <= r <= range_max``) is clipped to ``clip_m``;
    ``+inf`` (no return) and a finite value above ``range_max`` (nothing within range)
    count as ``clip_m``; ``-inf`` (too close to measure) counts as 0. NaN (an error) and
    a finite value below ``range_min`` are unknown (NaN).
    """
    if r != r:
        return math.nan
    if r == math.inf or r > range_max_m:
        return clip_m
    if r == -math.inf:
        return 0.0
    if r < range_min_m:
        return math.nan
    return r if r < clip_m else clip_m


def front_distance(
    ranges: FloatSeq,
    range_min_m: float,
    range_max_m: float,
    front_idx: IntSeq,
    front_cos: FloatSeq,
    clip_m: float,
    r_safe_m: float,
) -> tuple[float, bool]:
    """``d_o`` of eq. (3), ``sum(r_i cos(theta_i)) / n``, and a "blocked" flag.

    Args:
        ranges: the scan's ranges (any length), metres.
        front_idx: shape ``(n,)`` index into ``ranges`` of each front beam, -1 when the
            beam is outside the field of view (unknown).
        front_cos: shape ``(n,)`` cosine of each chosen beam's actual angle.
        clip_m: the clip of P_o (the paper's 5 m).
        r_safe_m: the safety radius.

    Each reading goes through :func:`front_reading`. An unknown beam must never make
    the robot faster, so it takes the smallest known reading; with no known beam at
    all ``d_o = r_safe`` (the speed law then stops the robot). ``blocked`` is True when
    any known reading is ``<= r_safe``: eq. (3) averages, and one beam seeing a thin
    obstacle must still stop the robot (a safety addition beyond the paper).

    Returns:
        ``(d_o_m, blocked)``.
    """
    n = len(front_idx)
    known_sum = 0.0
    unknown_cos = 0.0
    smallest = math.inf
    known = 0
    blocked = False
    for k in range(n):
        i = front_idx[k]
        value = math.nan
        if i >= 0:
            value = front_reading(ranges[i], range_min_m, range_max_m, clip_m)
        if value == value:
            known += 1
            known_sum += value * front_cos[k]
            if value < smallest:
                smallest = value
            if value <= r_safe_m:
                blocked = True
        else:
            unknown_cos += front_cos[k]
    if known == 0:
        return r_safe_m, blocked
    return (known_sum + smallest * unknown_cos) / n, blocked


def body_blocked(
    ranges: FloatSeq,
    range_min_m: float,
    range_max_m: float,
    front_idx: IntSeq,
    front_cos: FloatSeq,
    start: int,
    r_safe_m: float,
    lead_m: float,
) -> bool:
    """True when a beam ahead of the axle reads ``<= r_safe_m + lead_m`` inside the path
    the body sweeps: within ``BODY_HALF_WIDTH_SHARE * r_safe_m`` of the heading line (a
    safety addition).

    ``front_idx[start:]`` are the beams ahead of the axle (``|angle| < 90 deg``), with
    their cosines in ``front_cos``. The
    one-beam stop of :func:`front_distance` looks along three beams only; a box corner or
    a rack leg that comes in at 30-80 degrees passes between them, and a robot that drives
    on touches it. A circular body that moves forward can only touch what is ahead of its
    axle, in the corridor it sweeps, so a return there within ``r_safe_m`` stops the robot
    too; the stop turn then turns it on the spot until that return is beside it. A return
    beside the body, outside that corridor, is passed and stops nothing. ``lead_m`` (>= 0)
    is the way the robot still goes after the scan before it stands (its speed times
    ``DVWParams.body_stop_lead_s``): a robot whose scans are old or whose drive acts late
    must stop that much earlier. Readings follow :func:`front_reading` (``-inf`` is 0, an
    error or ``< range_min`` is unknown and stops nothing).
    """
    stop_m = r_safe_m + lead_m
    for k in range(start, len(front_idx)):
        i = front_idx[k]
        # front_reading turns a reading above the stop (or NaN) into itself, inf or NaN,
        # none of them at or below the stop; most beams of a scan read so and skip it.
        if i >= 0 and ranges[i] <= stop_m:
            value = front_reading(ranges[i], range_min_m, range_max_m, math.inf)
            if value <= stop_m:
                c = front_cos[k]
                if value * math.sqrt(max(0.0, 1.0 - c * c)) <= BODY_HALF_WIDTH_SHARE * r_safe_m:
                    return True
    return False


# ---------------------------------------------------------------------- wall points: eq. (1)
def wall_points(
    ranges: FloatSeq,
    range_min_m: float,
    range_max_m: float,
    wall_idx: IntSeq,
    wall_cos: FloatSeq,
    wall_sin: FloatSeq,
    fit_range_m: float,
    xy: FloatBuf,
    start: int,
) -> int:
    """Collect P_w of eq. (1) into ``xy[start:]`` as ``x0, y0, x1, y1, ...``; return N.

    A wall beam is valid iff its index is >= 0 (inside the field of view), its reading
    is a measurement (``range_min <= r <= range_max``, so NaN and +-inf are out) and
    ``r < fit_range_m`` (the paper's "smaller than the maximum range", kept at 5 m even
    for a longer-range lidar). ``x = r cos(angle)``, ``y = r sin(angle)`` in the robot
    frame, using the chosen beam's actual angle.
    """
    n = 0
    for k in range(len(wall_idx)):
        i = wall_idx[k]
        if i < 0:
            continue
        r = ranges[i]
        if range_min_m <= r <= range_max_m and r < fit_range_m:
            xy[start + 2 * n] = r * wall_cos[k]
            xy[start + 2 * n + 1] = r * wall_sin[k]
            n += 1
    return n


# ---------------------------------------------------------------------- line fit: eqs. (4)-(7)
def fit_line(xy: FloatSeq, start: int, n: int) -> tuple[float, float, bool]:
    """Least-squares line ``y = a x + b`` through ``n`` points (eqs. 4, 5, 7).

    ``xy[start:start + 2n]`` holds ``x0, y0, x1, y1, ...`` in metres. Eq. (5) is
    evaluated in its centred form ``a = sum((x - mx)(y - my)) / sum((x - mx)^2)``,
    which is algebraically the paper's expression and loses fewer digits; then
    ``b = my - a mx`` (eq. 7).

    Returns:
        ``(a, b_m, ok)``; ``ok`` is False (and a, b NaN) when ``n < 2`` or the
        denominator is ``<= 1e-9 * sum(x^2) + 1e-12`` (all x equal: a wall straight
        ahead, where eq. (5) is undefined).
    """
    if n < 2:
        return math.nan, math.nan, False
    sx = 0.0
    sy = 0.0
    for k in range(n):
        sx += xy[start + 2 * k]
        sy += xy[start + 2 * k + 1]
    mx = sx / n
    my = sy / n
    sxx = 0.0
    sxy = 0.0
    sq = 0.0
    for k in range(n):
        x = xy[start + 2 * k]
        dx = x - mx
        sxx += dx * dx
        sxy += dx * (xy[start + 2 * k + 1] - my)
        sq += x * x
    if not sxx > _SINGULAR_REL * sq + _SINGULAR_ABS:
        return math.nan, math.nan, False
    a = sxy / sxx
    return a, my - a * mx, True


def line_distance_angle(a: float, b_m: float) -> tuple[float, float]:
    """``(d_m, theta_rad)`` of the line ``y = a x + b``: ``d = |b| / sqrt(1 + a^2)``
    (the axle centre's distance to the line) and ``theta = atan(a)`` in
    ``(-pi/2, pi/2)``, positive when the wall turns left ahead."""
    return abs(b_m) / math.sqrt(1.0 + a * a), math.atan(a)


def fit_residual(xy: FloatSeq, start: int, n: int, a: float, b_m: float) -> float:
    """Root-mean-square perpendicular distance (m) of the ``n`` points to the line."""
    s = 0.0
    for k in range(n):
        e = a * xy[start + 2 * k] + b_m - xy[start + 2 * k + 1]
        s += e * e
    return math.sqrt(s / ((1.0 + a * a) * n))


# ---------------------------------------------------------------------- control laws
def speed_law(d_o_m: float, r_safe_m: float, d_effect_m: float, v_max_mps: float) -> float:
    """Eq. (8): ``v = (d_o - r_safe) / (d_effect - r_safe) * v_max``, clamped to
    ``[0, v_max]`` (0 at ``d_o <= r_safe``, ``v_max`` beyond ``d_effect``)."""
    v = (d_o_m - r_safe_m) / (d_effect_m - r_safe_m) * v_max_mps
    if not v > 0.0:  # also maps NaN to a stop
        return 0.0
    return v if v < v_max_mps else v_max_mps


def distance_error(d_m: float, d_wall_m: float, side: float) -> float:
    """Signed eq. (9): ``d1 = s * (d - d_wall)``, ``s = -1`` right wall, ``+1`` left."""
    return side * (d_m - d_wall_m)


def pd_delta_v(
    theta_rad: float,
    dtheta_rad: float,
    d1_m: float,
    dd1_m: float,
    kp_theta: float,
    kd_theta: float,
    kp_d: float,
    kd_d: float,
) -> float:
    """Eq. (12): ``dv = (Kp_theta theta + Kd_theta theta') + (Kp_d d1 + Kd_d d1')``, m/s.

    ``dtheta_rad`` and ``dd1_m`` are the changes since the previous control step.
    """
    return (kp_theta * theta_rad + kd_theta * dtheta_rad) + (kp_d * d1_m + kd_d * dd1_m)


def wheel_speeds(v_mps: float, dv_mps: float, axle_m: float) -> tuple[float, float, float]:
    """Eqs. (10)-(11): ``(v_l, v_r, w) = (v - dv, v + dv, 2 dv / axle)``."""
    return v_mps - dv_mps, v_mps + dv_mps, 2.0 * dv_mps / axle_m


def stop_turn_dv(dv_mps: float, side: float, w_min_radps: float, axle_m: float) -> float:
    """The wheel difference while the front stop holds ``v = 0``, m/s (a safety addition).

    At ``v = 0`` only eq. (12) turns the robot, and in a corner its angle term and its
    distance term can cancel (``Kp_d d1 = -Kp_theta theta``): ``dv ~ 0`` and the robot
    stands still for good. So the turn is kept away from the followed wall (``w`` of
    sign ``-side``: left for a right wall), at eq. (12)'s own rate when that already
    turns away at least ``w_min_radps``, else at ``w_min_radps``. Turning away from the
    wall on the spot clears the front: the wall and whatever stands at it fall behind
    the wall side. ``w_min_radps <= 0`` returns ``dv_mps`` unchanged (the paper's law).
    """
    half = 0.5 * w_min_radps * axle_m  # the dv of the minimum turn (eq. 11)
    if not half > 0.0:
        return dv_mps
    if -side * dv_mps >= half:
        return dv_mps
    return -side * half


def drive_wheels(
    v_mps: float, w_radps: float, left_mps: float, right_mps: float, axle_m: float, wheel_max_mps: float,
    change_max_mps: float,
) -> tuple[float, float]:
    """The wheel speeds ``(left, right)``, m/s, a drive gives a command ``(v, w)`` that
    reaches its motors while they turn at ``(left_mps, right_mps)``: eq. (10)'s wheels,
    both scaled by one factor to ``wheel_max_mps``, then their change scaled by one factor
    to ``change_max_mps`` (the wheel acceleration limit over a control step). This is the
    controller's model of the drive, the same rule as the simulator's actuation (``inf``:
    no limit)."""
    half = 0.5 * w_radps * axle_m
    left = v_mps - half
    right = v_mps + half
    top = max(abs(left), abs(right))
    if top > wheel_max_mps:
        k = wheel_max_mps / top
        left *= k
        right *= k
    dl = left - left_mps
    dr = right - right_mps
    top = max(abs(dl), abs(dr))
    if top > change_max_mps:
        k = change_max_mps / top
        return left_mps + dl * k, right_mps + dr * k
    return left, right


def drive_predict(state: FloatSeq, params: FloatSeq) -> tuple[float, float]:
    """The wheel speeds ``(left, right)``, m/s, the motors turn at when a command issued
    now reaches them: the model's wheels of this step (``drive_record``) carried through
    the commands still in the delay. With no delay they are this step's wheels."""
    n = int(params[P_DELAY_STEPS])
    axle = params[P_AXLE]
    left = state[S_WHEEL_L]
    right = state[S_WHEEL_R]
    head = int(state[S_FIFO_HEAD])
    for j in range(n):
        at = S_FIFO + 2 * ((head + j) % n)
        left, right = drive_wheels(
            state[at], state[at + 1], left, right, axle, params[P_WHEEL_MAX], params[P_WHEEL_CHANGE]
        )
    return left, right


def drive_record(state: FloatBuf, params: FloatSeq, v_mps: float, w_radps: float) -> None:
    """Pass the command issued now through the drive model (a safety addition's memory).

    The command enters the delay ring (``drive_delay_steps`` long) and the one issued that
    many steps ago leaves it and sets the model's wheels of the next step through
    :func:`drive_wheels`, as the drive itself does. Only the controller's own commands go
    in, so the model is exact for a drive that follows this rule, and slip or a drive the
    model does not know only shifts the wheel speeds it predicts.
    """
    n = int(params[P_DELAY_STEPS])
    v = v_mps
    w = w_radps
    if n > 0:
        head = int(state[S_FIFO_HEAD])
        at = S_FIFO + 2 * head
        v = state[at]
        w = state[at + 1]
        state[at] = v_mps
        state[at + 1] = w_radps
        state[S_FIFO_HEAD] = float((head + 1) % n)
    left, right = drive_wheels(
        v, w, state[S_WHEEL_L], state[S_WHEEL_R], params[P_AXLE], params[P_WHEEL_MAX], params[P_WHEEL_CHANGE]
    )
    state[S_WHEEL_L] = left
    state[S_WHEEL_R] = right


def _pose_hits(
    ranges: FloatSeq, range_min_m: float, range_max_m: float, front_idx: IntSeq, front_cos: FloatSeq, start: int,
    x_m: float, y_m: float, radius_m: float,
) -> bool:
    """True when a beam ahead of the axle returns within ``radius_m`` of ``(x_m, y_m)``."""
    n = len(front_idx)
    reach = math.sqrt(x_m * x_m + y_m * y_m) + radius_m
    r2 = radius_m * radius_m
    for k in range(start, n):
        i = front_idx[k]
        if i >= 0:
            value = front_reading(ranges[i], range_min_m, range_max_m, math.inf)
            if value <= reach:
                dx = value * front_cos[k] - x_m
                dy = value * front_cos[n + k] - y_m
                if dx * dx + dy * dy <= r2:
                    return True
    return False


def swept_path_steps(delay_steps: int, v_max_mps: float, wheel_step_change_mps: float) -> int:
    """How many control steps :func:`swept_path_blocked` follows the body: the delayed
    commands, this step's, and a brake from ``v_max_mps`` at ``wheel_step_change_mps``
    per step (two steps more, for the last partial step and the stand)."""
    steps = delay_steps + 3
    if wheel_step_change_mps < math.inf:
        steps += int(math.ceil(v_max_mps / wheel_step_change_mps))
    return steps


def swept_path_blocked(
    ranges: FloatSeq,
    range_min_m: float,
    range_max_m: float,
    front_idx: IntSeq,
    front_cos: FloatSeq,
    start: int,
    radius_m: float,
    state: FloatSeq,
    params: FloatSeq,
    v_mps: float,
    w_radps: float,
) -> bool:
    """True when the body, driving the command ``(v, w)`` for one step and braking after
    it, would come within ``radius_m`` of a return ahead (a safety addition).

    The drive model (:func:`drive_record`) gives the path: the commands still in the delay,
    then this one, then the brake, ``v = 0`` on the wheel difference the model then drives
    (both wheels slow alike, at the acceleration limit), until the wheels stand. A robot
    that turns while it stops moves on an arc, and the heading it swings to can carry the
    body onto a return that the straight corridor of :func:`body_blocked` has beside it.
    Each step's end pose is checked (the steps are at most a few centimetres). Beam ``k``
    of ``front_idx[start:]`` has its cosine at ``front_cos[k]`` and its sine at
    ``front_cos[len(front_idx) + k]``. The path ends within ``drive_delay_steps + 1 +
    ceil(v_max / wheel_step_change_mps)`` steps.
    """
    n = int(params[P_DELAY_STEPS])
    axle = params[P_AXLE]
    wheel_max = params[P_WHEEL_MAX]
    change = params[P_WHEEL_CHANGE]
    dt = params[P_DT]
    left = state[S_WHEEL_L]
    right = state[S_WHEEL_R]
    head = int(state[S_FIFO_HEAD])
    x = 0.0
    y = 0.0
    heading = 0.0
    for j in range(swept_path_steps(n, params[P_V_MAX], change)):
        if j < n:
            at = S_FIFO + 2 * ((head + j) % n)
            left, right = drive_wheels(state[at], state[at + 1], left, right, axle, wheel_max, change)
        elif j == n:
            left, right = drive_wheels(v_mps, w_radps, left, right, axle, wheel_max, change)
        else:
            if not left + right > 0.0:
                break
            left, right = drive_wheels(0.0, (right - left) / axle, left, right, axle, wheel_max, change)
        v = 0.5 * (left + right)
        w = (right - left) / axle
        x += v * dt * math.cos(heading + 0.5 * w * dt)
        y += v * dt * math.sin(heading + 0.5 * w * dt)
        heading += w * dt
        if _pose_hits(ranges, range_min_m, range_max_m, front_idx, front_cos, start, x, y, radius_m):
            return True
    return False


def limit_turn_rate(v_mps: float, w_radps: float, w_max_radps: float) -> tuple[float, float]:
    """``(v, w)`` within the turn-rate limit, on the same arc: ``|w| <= w_max_radps``.

    A command turning faster than ``w_max`` is scaled, v and w by the same factor
    ``w_max / |w|``, so its curvature ``w / v`` (the path) is kept and only the pace
    drops; clipping w alone would widen the arc and leave the intended path. ``w_max``
    of ``inf`` leaves every command as it is.
    """
    a = abs(w_radps)
    if not a > w_max_radps:
        return v_mps, w_radps
    return v_mps * (w_max_radps / a), math.copysign(w_max_radps, w_radps)


# ---------------------------------------------------------------------- one control step
def dvw_step(
    ranges: FloatSeq,
    range_min_m: float,
    range_max_m: float,
    wall_idx: IntSeq,
    wall_cos: FloatSeq,
    wall_sin: FloatSeq,
    front_idx: IntSeq,
    front_cos: FloatSeq,
    params: FloatSeq,
    state: FloatBuf,
    out: FloatBuf,
) -> None:
    """One DVW control step (eqs. 1-12) on one scan; writes ``out``, updates ``state``.

    Args:
        ranges: the scan's ranges, metres (REP 117 values).
        range_min_m, range_max_m: the scan's valid range interval.
        wall_idx: shape ``(n_wall,)`` beam index per wall angle, -1 outside the view.
        wall_cos, wall_sin: shape ``(n_wall,)`` cos / sin of each chosen beam's angle.
        front_idx: shape ``(n_front,)`` beam index per front angle, -1 outside the view.
        front_cos: shape ``(n_front,)`` cos of each chosen front beam's angle.
        params: ``P_SIZE`` packed parameters (``DVWParams.to_vector()``).
        state: ``STATE_SIZE`` state, mutated in place (zeros = reset).
        out: ``out_size(n_wall)`` outputs (see the module docstring), overwritten.

    The command is always finite with ``0 <= v <= v_max``: v is 0 when a known front
    reading is ``<= r_safe``. See the module docstring for the modes and signs.
    """
    side = params[P_SIDE]
    r_safe = params[P_R_SAFE]
    axle = params[P_AXLE]
    d_wall = params[P_D_WALL]
    kp_theta = params[P_KP_THETA]
    kp_d = params[P_KP_D]

    n_front = int(params[P_N_FRONT])
    d_o, blocked = front_distance(
        ranges, range_min_m, range_max_m, front_idx[:n_front], front_cos[:n_front], params[P_FRONT_CLIP], r_safe
    )
    v = speed_law(d_o, r_safe, params[P_D_EFFECT], params[P_V_MAX])
    if not blocked:
        lead_m = v * params[P_BODY_LEAD]
        blocked = body_blocked(ranges, range_min_m, range_max_m, front_idx, front_cos, n_front, r_safe, lead_m)
    if blocked:
        v = 0.0

    n_valid = wall_points(
        ranges, range_min_m, range_max_m, wall_idx, wall_cos, wall_sin,
        params[P_FIT_RANGE], out, O_POINTS,
    )  # fmt: skip
    a, b, ok = fit_line(out, O_POINTS, n_valid)

    if ok:
        d, theta = line_distance_angle(a, b)
        d1 = distance_error(d, d_wall, side)
        dtheta = 0.0
        dd1 = 0.0
        if state[S_HAS_PREV] != 0.0:
            dtheta = theta - state[S_PREV_THETA]
            dd1 = d1 - state[S_PREV_D1]
        dv = pd_delta_v(theta, dtheta, d1, dd1, kp_theta, params[P_KD_THETA], kp_d, params[P_KD_D])
        residual = fit_residual(out, O_POINTS, n_valid, a, b)
        mode = MODE_FOLLOW if v > 0.0 else MODE_STOP_TURN
        if mode == MODE_STOP_TURN:
            dv = stop_turn_dv(dv, side, params[P_STOP_TURN_W], axle)
        n_wall = n_valid
        state[S_HAS_PREV] = 1.0
        state[S_PREV_THETA] = theta
        state[S_PREV_D1] = d1
        state[S_MISSES] = 0.0
        state[S_HAS_WALL] = 1.0
        state[S_WALL_A] = a
        state[S_WALL_B] = b
        state[S_WALL_D] = d
        state[S_WALL_THETA] = theta
        state[S_WALL_N] = n_valid
        state[S_WALL_RESIDUAL] = residual
    else:
        # Reacquiring a wall later restarts the derivative terms at 0 (no kick).
        state[S_HAS_PREV] = 0.0
        hold_steps = params[P_HOLD_STEPS]
        misses = state[S_MISSES] + 1.0
        if misses > hold_steps + 1.0:
            misses = hold_steps + 1.0
        state[S_MISSES] = misses
        if state[S_HAS_WALL] != 0.0 and misses <= hold_steps:
            a = state[S_WALL_A]
            b = state[S_WALL_B]
            d = state[S_WALL_D]
            theta = state[S_WALL_THETA]
            n_wall = int(state[S_WALL_N])
            residual = state[S_WALL_RESIDUAL]
            d1 = distance_error(d, d_wall, side)
            dv = pd_delta_v(theta, 0.0, d1, 0.0, kp_theta, 0.0, kp_d, 0.0)
            mode = MODE_HOLD
        else:
            a = math.nan
            b = math.nan
            d = math.nan
            theta = math.nan
            n_wall = 0
            residual = math.nan
            search_v = params[P_SEARCH_V]
            if search_v < v:
                v = search_v
            dv = side * (0.5 * params[P_SEARCH_W] * axle)
            mode = MODE_SEARCH if state[S_HAS_WALL] != 0.0 else MODE_NO_WALL

    if params[P_WHEEL_CHANGE] < math.inf:
        if not blocked:
            v_c, w_c = limit_turn_rate(v, 2.0 * dv / axle, params[P_W_MAX])
            radius = BODY_HALF_WIDTH_SHARE * r_safe
            if swept_path_blocked(
                ranges, range_min_m, range_max_m, front_idx, front_cos, n_front, radius, state, params, v_c, w_c
            ):
                blocked = True
                v = 0.0
                if mode == MODE_FOLLOW:
                    mode = MODE_STOP_TURN
                    dv = stop_turn_dv(dv, side, params[P_STOP_TURN_W], axle)
        if blocked:
            # The brake: while the wheels the command meets still move, keep their
            # difference at v = 0, which slows both alike at the acceleration limit.
            left, right = drive_predict(state, params)
            if left + right > 0.0:
                dv = 0.5 * (right - left)

    v_left, v_right, w = wheel_speeds(v, dv, axle)
    v_lim, w_lim = limit_turn_rate(v, w, params[P_W_MAX])
    if w_lim != w:
        v = v_lim
        w = w_lim
        dv = 0.5 * w * axle
    drive_record(state, params, v, w)
    out[O_V] = v
    out[O_W] = w
    out[O_DV] = dv
    out[O_MODE] = mode
    out[O_A] = a
    out[O_B] = b
    out[O_D] = d
    out[O_THETA] = theta
    out[O_N] = n_wall
    out[O_D_FRONT] = d_o
    out[O_RESIDUAL] = residual
    out[O_N_VALID] = n_valid


# ---------------------------------------------------------------------- compilation
#: Every function of the kernel, callees before callers.
_KERNEL = (
    "front_reading",
    "front_distance",
    "body_blocked",
    "wall_points",
    "fit_line",
    "line_distance_angle",
    "fit_residual",
    "speed_law",
    "distance_error",
    "pd_delta_v",
    "wheel_speeds",
    "stop_turn_dv",
    "drive_wheels",
    "drive_predict",
    "drive_record",
    "_pose_hits",
    "swept_path_blocked",
    "swept_path_steps",
    "limit_turn_rate",
    "dvw_step",
)


def compile_core(jit: Callable[[Callable[..., Any]], Any]) -> types.SimpleNamespace:
    """Compile the kernel with ``jit`` (e.g. ``numba.njit``) from this module's source.

    ``numba.njit(dvw_step)`` alone fails, because numba cannot call the plain Python
    helpers ``dvw_step`` is built from. This clones every kernel function into a
    private namespace in which each name refers to its compiled version, so the
    compiled ``dvw_step`` calls the compiled helpers. The module's own functions stay
    plain Python.

    Example (in the simulator's fast path)::

        core = dvw_core.compile_core(numba.njit)          # or njit(cache=True) via partial
        core.dvw_step(ranges, rmin, rmax, *tables, pvec, state, out)

    Returns:
        A namespace with one attribute per kernel function (``dvw_step``, ``fit_line``,
        ...), each callable from Python and from other jitted code.
    """
    namespace: dict[str, Any] = dict(globals())
    compiled: dict[str, Any] = {}
    for name in _KERNEL:
        original = globals()[name]
        clone = types.FunctionType(
            original.__code__, namespace, original.__name__, original.__defaults__, original.__closure__
        )
        clone.__qualname__ = original.__qualname__
        clone.__module__ = original.__module__
        clone.__doc__ = original.__doc__
        compiled[name] = namespace[name] = jit(clone)
    return types.SimpleNamespace(**compiled)
