"""A Mamdani fuzzy wall follower controlling both speed and yaw rate.

Source: the fuzzy wall-following family the DVW paper surveys (refs. [7], [16]-[19]
there: Carelli and Oliveira Freire's fuzzy corridor navigation, Juang, Hsu, Chen).
Those learn their rule bases (ant colonies, particle swarms); as the issue asks, ours is
hand-written, the way Carelli's first one was. Mamdani inference as in the textbooks
(Mamdani and Assilian 1975; Passino and Yurkovich, *Fuzzy Control*, 1998): triangular
and shoulder (trapezoidal) memberships, ``min`` for AND and implication, ``max``
aggregation, centroid defuzzification, here on fixed grids.

Inputs (canonical frame, wall on the right, see ``common``):

* ``e = d_side - d_wall``, metres, with ``d_side`` the nearest known range in
  ``[-135, -45]`` degrees (the range cap when there is none): sets ``NB NS Z PS PB``
  (negative = too close), breakpoints at multiples of ``e_scale_m``;
* ``theta``, the wall angle of a total-least-squares line through the side sector
  ``[-120, -60]`` degrees (``common.fit_side_wall``; 0 when there is no wall), positive
  when the robot heads into the wall: sets ``AWAY PAR INTO`` (``angle_scale_rad``);
* ``d_front``, the free lane ahead (``common.front_clearance``): sets ``NEAR MED FAR``
  with peaks/shoulders at ``front_near_m``, ``front_med_m``, ``front_far_m``.

Outputs: ``w`` in units of ``w_max`` with sets ``RB RS Z LS LB`` peaking at -1, -0.5,
0, 0.5, 1 (R = toward the wall), and ``v`` in units of ``v_max`` with sets ``STOP SLOW
MED FAST`` peaking at 0, 0.3, 0.6, 1. The universes reach half a set beyond the outer
peaks so that one fully fired outer set defuzzifies to its peak (a universe that ended
at the peak would cap the top speed near 0.9 ``v_max``); the result is clipped to
``[0, v_max]`` and ``[-w_max, w_max]``.

Rules (32): with ``d_front`` MED or FAR, ``w`` from the table

    e \\ theta   AWAY   PAR   INTO
    NB           LS     LB    LB
    NS           Z      LS    LB
    Z            RS     Z     LS
    PS           RB     RS    Z
    PB           RB     RB    Z

and ``v`` FAST when ``d_front`` is FAR, ``e`` is NS, Z or PS and ``theta`` is PAR, MED for
the other FAR cases, SLOW when ``d_front`` is MED; plus ``d_front MED -> w LS`` (start
turning out of an inner corner) and ``d_front NEAR -> w LB, v STOP`` (turn on the spot).

Mode strings name the strongest front set: ``"follow"`` (FAR), ``"slow"`` (MED),
``"turn"`` (NEAR).

Where it is weak: the side distance is a sector minimum, so at an outer corner the
robot turns only once the wall has ended (``e`` goes PB), and the centroid blends rules
so responses are smooth but never crisp: the speed drops gradually well before it is
needed near a wall ahead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ...errors import ConfigError
from .common import (
    OUT_SIZE,
    P_CAP,
    P_COMMON,
    P_D_WALL,
    P_PERIOD,
    P_V_MAX,
    P_W_LAW,
    BaselineParams,
    CachedController,
    FloatBuf,
    FloatSeq,
    check_less,
    check_positive,
    compile_kernel,
    finish_command,
    fit_side_wall,
    front_clearance,
    pairwise_sum,
    sector_indices,
    sector_min,
    sector_trig,
    smaller,
    step_time,
)

__all__ = ["MIN_GRID_STEP", "MODE_NAMES", "FuzzyController", "FuzzyParams", "compile_core", "fuzzy_infer", "fuzzy_step"]

MODE_NAMES = ("follow", "slow", "turn")

# Set indices.
NB, NS, Z, PS, PB = range(5)
AWAY, PAR, INTO = range(3)
NEAR, MED, FAR = range(3)
RB, RS, WZ, LS, LB = range(5)
STOP, SLOW, VMED, FAST = range(4)
ANY = -1  # an antecedent that always holds

_W_TABLE = (  # rows e NB..PB, columns theta AWAY, PAR, INTO
    (LS, LB, LB),
    (WZ, LS, LB),
    (RS, WZ, LS),
    (RB, RS, WZ),
    (RB, RB, WZ),
)


def _rule_base() -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """The rules as ``(antecedents (R, 3), w consequent (R,), v consequent (R,))``; a
    consequent of -1 means the rule says nothing about that output."""
    ante, w_out, v_out = [], [], []
    for front in (MED, FAR):
        for e in range(5):
            for th in range(3):
                ante.append((e, th, front))
                w_out.append(_W_TABLE[e][th])
                if front == MED:
                    v_out.append(SLOW)
                else:
                    v_out.append(FAST if e in (NS, Z, PS) and th == PAR else VMED)
    ante.append((ANY, ANY, MED))
    w_out.append(LS)
    v_out.append(-1)
    ante.append((ANY, ANY, NEAR))
    w_out.append(LB)
    v_out.append(STOP)
    return np.array(ante, dtype=np.intp), np.array(w_out, dtype=np.intp), np.array(v_out, dtype=np.intp)


class _Sets:
    """Membership functions as trapezoids ``(a, b, c, d)``: 0 left of ``a``, rising to 1
    at ``b``, 1 to ``c``, falling to 0 at ``d``; ``a = b = -inf`` is a left shoulder,
    ``c = d = inf`` a right one. ``__call__`` evaluates set ``k`` at ``x[k]`` for all
    sets in one pass: ``clip(min(rise x + up0, down0 - fall x), 0, 1)``, where a
    shoulder's slope is 0 and its offset 1, so there is no branch."""

    def __init__(self, trapezoids: list[tuple[float, float, float, float]]) -> None:
        a, b, c, d = np.array(trapezoids, dtype=np.float64).T
        left, right = ~np.isfinite(a), ~np.isfinite(d)
        with np.errstate(divide="ignore", invalid="ignore"):  # the inf ends, masked out
            self.rise = np.where(left, 0.0, 1.0 / (b - a))
            self.fall = np.where(right, 0.0, 1.0 / (d - c))
            self.up0 = np.where(left, 1.0, -a * self.rise)
            self.down0 = np.where(right, 1.0, d * self.fall)
        self.size = int(a.size)

    def __call__(self, x: npt.ArrayLike) -> npt.NDArray[np.float64]:
        mu = np.minimum(x * self.rise + self.up0, self.down0 - x * self.fall)
        return np.clip(mu, 0.0, 1.0, out=mu)

    def on_grid(self, grid: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """``(K, G)`` memberships of every set on ``grid``."""
        return np.stack([self(np.full(self.size, g)) for g in grid], axis=1)


def _tri(a: float, b: float, c: float) -> tuple[float, float, float, float]:
    return (a, b, b, c)


#: The finest output grid (``FuzzyParams.grid_step``): 3001 points per axis.
MIN_GRID_STEP = 1e-3


@dataclass(frozen=True)
class FuzzyParams(BaselineParams):
    """Parameters of the fuzzy controller (SI units; defaults tuned in paper-sim, see
    ``docs/baselines.md``).

    Attributes:
        (``side``, ``v_max_mps``, ``axle_m``, ``d_wall_m``, ``range_cap_m`` and
        ``control_period_s`` come from ``BaselineParams``.)
        law_w_max_radps: the yaw rate of the LB / RB peaks, rad/s.
        e_scale_m: distance-error scale: NS/PS peak at half of it, NB/PB saturate at it.
        angle_scale_rad: AWAY/INTO saturate at it, PAR reaches 0 there.
        front_near_m, front_med_m, front_far_m: the front sets' breakpoints, metres,
            increasing.
        lane_half_width_m: half width of the lane ahead read as ``d_front``, metres.
        grid_step: spacing of both output grids, in units of ``v_max`` / ``w_max``, at
            least ``MIN_GRID_STEP``;
            ``0.1`` must be a whole multiple of it so that every set's peak and feet
            lie on the grid (a lone set then defuzzifies exactly to its peak).

    Raises:
        ConfigError: naming the field for a value out of range.
    """

    law_w_max_radps: float = 2.5
    e_scale_m: float = 0.5
    angle_scale_rad: float = math.radians(55.0)
    front_near_m: float = 0.6
    front_med_m: float = 1.0
    front_far_m: float = 1.2
    lane_half_width_m: float = 0.3
    grid_step: float = 0.01

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive(
            self, "law_w_max_radps", "e_scale_m",
            "angle_scale_rad", "front_near_m", "front_med_m", "front_far_m",
            "lane_half_width_m",
        )
        check_less(self, "front_near_m", "front_med_m")
        check_less(self, "front_med_m", "front_far_m")
        check_positive(self, "grid_step")
        if self.grid_step < MIN_GRID_STEP:  # the output grids hold 3 / grid_step + 1 points
            raise ConfigError(f"must be >= {MIN_GRID_STEP:g}, got {self.grid_step:g}", field="grid_step")
        per_tenth = 0.1 / self.grid_step
        if abs(per_tenth - round(per_tenth)) > 1e-6:
            raise ConfigError(f"0.1 must be a whole multiple of it, got {self.grid_step}", field="grid_step")

    def to_vector(self) -> npt.NDArray[np.float64]:
        """The kernel's packed parameters (``P_*``; the sets are in the tables)."""
        return np.array(self.common_vector(self.law_w_max_radps) + [self.lane_half_width_m])



# Packed parameters after the common ones (``FuzzyParams.to_vector``).
P_LANE = P_COMMON
#: ``out`` after the common entries: the 5 w sets' and the 5 v rows' strengths (the 5th
#: v row is no set and stays 0).
O_STRENGTH = OUT_SIZE
FUZZY_OUT_SIZE = OUT_SIZE + 10
# Tables (``FuzzyController.kernel_tables``): the sectors', then the tuple of the sets'.
T_SIDE, T_FIT, T_FIT_COS, T_FIT_SIN, T_AHEAD, T_AHEAD_COS, T_AHEAD_SIN, T_SETS = range(8)
# The sets' tables (``FuzzyController.fuzzy_sets``).
F_IN_RISE, F_IN_UP0, F_IN_FALL, F_IN_DOWN0, F_ANTE, F_RULE_SET, F_OUT_MU, F_GRID, F_SUPPORT = range(9)


def membership(x: float, rise: float, up0: float, fall: float, down0: float) -> float:
    """One trapezoid's membership at ``x`` (``_Sets``): ``clip(min(rise x + up0,
    down0 - fall x), 0, 1)``."""
    up = x * rise + up0
    down = down0 - x * fall
    mu = down if down < up else up
    if mu < 0.0:
        return 0.0
    return 1.0 if mu > 1.0 else mu


def fuzzy_infer(e_m: float, theta_rad: float, d_front_m: float, sets: Any, out: FloatBuf) -> tuple[float, float, int]:
    """One Mamdani inference on the fixed grids with the tables ``sets``
    (``FuzzyController.fuzzy_sets``); the output sets' strengths go to
    ``out[O_STRENGTH:]``.

    Firing strengths ``alpha_r = min`` of the rule's antecedent memberships; each
    output set's strength is the ``max`` over the rules concluding it; the aggregate
    ``mu(z) = max_k min(strength_k, mu_k(z))`` on the fixed grid; the centroid
    ``sum(mu z) / sum(mu)``.

    Returns:
        ``(v / v_max, w / w_max, strongest front set)`` (unclipped; NaN when no rule
        fired, which the shoulders of every input make impossible).
    """
    rise = sets[F_IN_RISE]
    up0 = sets[F_IN_UP0]
    fall = sets[F_IN_FALL]
    down0 = sets[F_IN_DOWN0]
    ante = sets[F_ANTE]
    rule_set = sets[F_RULE_SET]
    out_mu = sets[F_OUT_MU]
    grid = sets[F_GRID]
    support = sets[F_SUPPORT]
    # The 12 input memberships: e (NB..PB), theta (AWAY, PAR, INTO), front (NEAR, MED,
    # FAR) and the constant 1 of an ANY antecedent.
    mu = [0.0] * 12
    for k in range(12):
        x = e_m if k < 5 else (theta_rad if k < 8 else (d_front_m if k < 11 else 0.0))
        mu[k] = membership(x, rise[k], up0[k], fall[k], down0[k])
    for k in range(10):
        out[O_STRENGTH + k] = 0.0
    for r in range(len(rule_set) // 2):
        alpha = smaller(smaller(mu[ante[3 * r]], mu[ante[3 * r + 1]]), mu[ante[3 * r + 2]])
        for o in range(2):
            k = rule_set[2 * r + o]
            if k >= 0 and alpha > out[O_STRENGTH + 5 * o + k]:
                out[O_STRENGTH + 5 * o + k] = alpha
    n_grid = len(grid) // 2
    centroid = [0.0, 0.0]
    for o in range(2):
        # Each fired set raises the aggregate where it is above 0 (min(0, mu) adds
        # nothing to the max); elsewhere the aggregate stays 0.
        agg = [0.0] * n_grid
        lo = n_grid
        hi = 0
        for k in range(5):
            strength = out[O_STRENGTH + 5 * o + k]
            if strength > 0.0:
                row = (5 * o + k) * n_grid
                first = support[2 * (5 * o + k)]
                end = support[2 * (5 * o + k) + 1]
                lo = min(lo, first)
                hi = max(hi, end)
                for g in range(first, end):
                    m = out_mu[row + g]
                    c = m if m < strength else strength
                    if c > agg[g]:
                        agg[g] = c
        moment = [0.0] * n_grid
        for g in range(lo, hi):
            moment[g] = agg[g] * grid[o * n_grid + g]
        total = pairwise_sum(agg, 0, n_grid)
        centroid[o] = pairwise_sum(moment, 0, n_grid) / total if total > 0.0 else math.nan
    front_set = 0
    for k in (1, 2):
        if mu[8 + k] > mu[8 + front_set]:
            front_set = k
    return centroid[1], centroid[0], front_set


def fuzzy_step(view: FloatSeq, stamp_s: float, tables: Any, params: FloatSeq, state: FloatBuf, out: FloatBuf) -> None:
    """One step of the controller of the module docstring on the wall-side view of a new
    scan (``common.CachedController`` describes the arguments)."""
    step_time(stamp_s, state, params[P_PERIOD])  # the rules use no step time
    cap = params[P_CAP]
    d_wall = params[P_D_WALL]
    d_side = sector_min(view, tables[T_SIDE])
    if d_side != d_side:
        d_side = cap
    ok, _, angle, _, _ = fit_side_wall(
        view, tables[T_FIT], tables[T_FIT_COS], tables[T_FIT_SIN], smaller(d_wall + 1.2, cap), 3
    )
    theta = angle if ok else 0.0
    d_front = front_clearance(
        view, tables[T_AHEAD], tables[T_AHEAD_COS], tables[T_AHEAD_SIN], params[P_LANE], cap
    )
    v, w, front_set = fuzzy_infer(d_side - d_wall, theta, d_front, tables[T_SETS], out)
    if v != v or w != w:  # no rule fired: cannot happen with these sets
        finish_command(0.0, 0.0, 2, d_front, params, out)
    else:
        # Modes name the strongest front set: FAR follow, MED slow, NEAR turn.
        finish_command(v * params[P_V_MAX], w * params[P_W_LAW], 2 - front_set, d_front, params, out)


_KERNEL = ("membership", "fuzzy_infer", "fuzzy_step")


def compile_core(jit: Any) -> Any:
    """``fuzzy_step`` and its callees compiled with ``jit`` (``common.compile_kernel``)."""
    return compile_kernel(jit, globals(), _KERNEL)


class FuzzyController(CachedController):
    """The Mamdani controller of the module docstring behind the ``Controller`` protocol."""

    mode_names: tuple[str, ...] = MODE_NAMES
    kernel = staticmethod(fuzzy_step)
    out_size = FUZZY_OUT_SIZE

    def __init__(self, params: FuzzyParams | None = None) -> None:
        super().__init__(params if params is not None else FuzzyParams())
        self._sets = tuple(t.tolist() for t in self.fuzzy_sets())

    def fuzzy_sets(self) -> tuple[npt.NDArray[Any], ...]:
        """The tables of the rule base and the sets (``F_*``), the same for every lidar
        layout."""
        p = self.params
        inf = math.inf
        s, a = p.e_scale_m, p.angle_scale_rad
        n, m, f = p.front_near_m, p.front_med_m, p.front_far_m
        # All 11 input sets in one vector: e (NB..PB), theta (AWAY, PAR, INTO), front
        # (NEAR, MED, FAR); index 11 holds the constant 1.0 of an ANY antecedent.
        in_sets = _Sets([
            (-inf, -inf, -s, -0.5 * s), _tri(-s, -0.5 * s, 0.0), _tri(-0.5 * s, 0.0, 0.5 * s),
            _tri(0.0, 0.5 * s, s), (0.5 * s, s, inf, inf),
            (-inf, -inf, -a, 0.0), _tri(-a, 0.0, a), (0.0, a, inf, inf),
            (-inf, -inf, n, m), _tri(n, m, f), (m, f, inf, inf),
            (-inf, -inf, inf, inf),
        ])
        ante, w_out, v_out = _rule_base()
        offsets = np.array([0, 5, 8], dtype=np.intp)
        ante = np.where(ante == ANY, 11, ante + offsets)  # (R, 3) into the 12
        per_tenth = round(0.1 / p.grid_step)
        # Both universes 3 units wide, so the two grids have the same size.
        w_grid = np.linspace(-1.5, 1.5, 30 * per_tenth + 1)
        v_grid = np.linspace(-0.8, 2.2, 30 * per_tenth + 1)
        w_sets = _Sets([_tri(c - 0.5, c, c + 0.5) for c in (-1.0, -0.5, 0.0, 0.5, 1.0)])
        v_sets = _Sets([_tri(-0.3, 0.0, 0.3), _tri(0.0, 0.3, 0.6), _tri(0.3, 0.6, 1.0),
                        _tri(0.6, 1.0, 1.4)])
        # (10, G): the w sets, then the v sets and a 5th v row that is 0 everywhere.
        out_mu = np.vstack([w_sets.on_grid(w_grid), v_sets.on_grid(v_grid), np.zeros_like(v_grid)])
        # Each row's grid points [lo, hi) outside which it is 0.
        support = np.zeros((10, 2), dtype=np.int64)
        for k, row in enumerate(out_mu):
            above = np.flatnonzero(row > 0.0)
            if above.size:
                support[k] = above[0], above[-1] + 1
        return (
            in_sets.rise, in_sets.up0, in_sets.fall, in_sets.down0,
            ante.astype(np.int64).ravel(),
            np.stack([w_out, v_out], axis=1).astype(np.int64).ravel(),
            out_mu.ravel(),
            np.concatenate([w_grid, v_grid]),
            support.ravel(),
        )  # fmt: skip

    def infer(self, e_m: float, theta_rad: float, d_front_m: float) -> tuple[float, float, int]:
        """One Mamdani inference (``fuzzy_infer``).

        Returns:
            ``(v / v_max, w / w_max, strongest front set)``.
        """
        return fuzzy_infer(e_m, theta_rad, d_front_m, self._sets, [0.0] * FUZZY_OUT_SIZE)

    def kernel_tables(self, angle_min_rad: float, angle_increment_rad: float, num_beams: int) -> tuple[Any, ...]:
        angles = self.canonical_angles(angle_min_rad, angle_increment_rad, num_beams)
        return (
            sector_indices(angles, -0.75 * math.pi, -0.25 * math.pi),
            *sector_trig(angles, -math.radians(120.0), -math.radians(60.0)),
            *sector_trig(angles, -0.5 * math.pi + 1e-9, 0.5 * math.pi - 1e-9),
            self.fuzzy_sets(),
        )
