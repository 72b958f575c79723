"""``DVWPlusController``: the DVW step composed from strategies (``control/strategies/``).

The structure is the paper's step (wall points, a virtual wall, a speed, eq. 12 on
distance and angle, eqs. 10-11 for the wheels); at each of its seven decision points
the step calls the strategy's method: ``fit`` for the wall, the bound measure law for
the distance and angle measured (the fitted wall's, or the nearest surface's), the
bound target law for what eq. (9) regulates and to which wall distance (the paper's
``d_wall_m``, or one lowered to pass an obstacle beyond the robot), the bound
derivative law for the D inputs, the bound steer law for ``dv`` (eq. 12's
place), the bound speed law for ``v`` (and, last, for a turn while the corridor is
blocked), and the bound lost-wall law when nothing is measured. Wall points, the signed
distance error (eq. 9) and eq. (12) itself come from ``dvw_core``, so a step with only
some strategies swapped differs from the paper exactly where the swapped strategy acts,
and ``Strategies()`` (the paper's) gives the paper controller's commands bit for bit.

The step runs in Python (not in the compiled fast path), over plain lists: on the
simulator's plain loop with the ``paper-sim`` profile it runs at the rate measured by
``benchmarks/bench_ablation.py``.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import positive_number
from ..scan import LaserScan
from . import dvw_core as core
from .dvw_params import DVWParams, beam_tables
from .protocol import Command, VirtualWall
from .strategies import DVW_PLUS, Strategies

__all__ = ["DVWPlusController"]


class DVWPlusController:
    """A strategy-composed DVW controller (implements ``wallfollow.Controller``).

    Args:
        params: the DVW parameters (gains, distances, beams, side; the paper's
            strategies also read ``hold_steps`` and the search numbers).
        strategies: one strategy per decision point (default ``DVW_PLUS``, the
            ``dvw-plus`` preset).
        dt_s: the control period the controller is called at, seconds (finite, > 0):
            the acceleration limit and the lost-wall timers count in it, and rates use
            it when scans carry no ``stamp_s``.

    Raises:
        TypeError: ``params`` is not a ``DVWParams`` or ``strategies`` not a
            ``Strategies``.
        ConfigError: ``field="dt_s"`` for a bad period.

    ``Command.mode`` is one of ``mode_names``: the paper's five, and the last two phases
    of ``ArcRecovery``.
    """

    #: Every mode ``compute_command`` can report, whatever the strategies.
    mode_names: tuple[str, ...] = (*core.MODE_NAMES, "turn-in-place", "approach")

    def __init__(self, params: DVWParams, strategies: Strategies = DVW_PLUS, *, dt_s: float) -> None:
        if not isinstance(params, DVWParams):
            raise TypeError(f"expected DVWParams, got {type(params).__name__}")
        if not isinstance(strategies, Strategies):
            raise TypeError(f"expected Strategies, got {type(strategies).__name__}")
        dt_s = positive_number(dt_s, "dt_s")
        self._params = params
        self._strategies = strategies
        self._dt_s = dt_s
        self._fit = strategies.fit
        self._measure = strategies.measure.bind(params, dt_s)
        self._target = strategies.target.bind(params, dt_s)
        self._steer = strategies.steer.bind(params, dt_s)
        self._speed = strategies.speed.bind(params, dt_s)
        self._derivative = strategies.derivative.bind(params, dt_s)
        self._lost_wall = strategies.lost_wall.bind(params, dt_s)
        self._buf = [0.0] * core.out_size(len(params.wall_beam_angles_rad))
        self._key: tuple[float, float, int] | None = None
        self._wall_idx: list[int] = []
        self._wall_cos: list[float] = []
        self._wall_sin: list[float] = []
        self.reset()

    @property
    def params(self) -> DVWParams:
        """The parameters (immutable)."""
        return self._params

    @property
    def strategies(self) -> Strategies:
        """The composed strategies (immutable)."""
        return self._strategies

    def reset(self) -> None:
        """A new episode: no wall, no derivative memory, at rest, nothing lost."""
        self._wall: VirtualWall | None = None
        self._v_prev = 0.0
        self._speed.reset()
        self._derivative.reset()
        self._lost_wall.reset()

    def compute_command(self, scan: LaserScan) -> Command:
        """One control step on ``scan``; always a finite command with ``0 <= v <= v_max``."""
        p = self._params
        if scan.metadata_key != self._key:
            t = beam_tables(p, scan)
            self._wall_idx, self._wall_cos = t.wall_idx.tolist(), t.wall_cos.tolist()
            self._wall_sin = t.wall_sin.tolist()
            self._key = scan.metadata_key
        side = p.side_sign
        buf = self._buf
        n_valid = core.wall_points(
            scan.ranges_m, scan.range_min_m, scan.range_max_m, self._wall_idx, self._wall_cos, self._wall_sin,
            p.fit_range_m, buf, 0,
        )  # fmt: skip
        xs = buf[0 : 2 * n_valid : 2]
        ys = buf[1 : 2 * n_valid : 2]
        line = self._fit.fit(xs, ys, side)
        measured = self._measure.measure(scan, line, self._v_prev)
        wall: VirtualWall | None = None
        turn_is_set = False
        if measured.ok:
            aim = self._target.target(scan, measured)
            theta = aim.angle_rad
            d1 = core.distance_error(aim.distance_m, aim.target_m, side)
            dth, dd1 = self._derivative.terms(theta, d1, scan.stamp_s)
            dv = self._steer.delta_v(theta, dth, d1, dd1, self._v_prev)
            self._lost_wall.found()
            if line.ok:
                points = np.array([xs, ys], dtype=np.float64).T.copy()
                points.flags.writeable = False
                wall = VirtualWall(line.slope, line.intercept_m, line.distance_m, line.angle_rad, points, line.residual_m)
                self._wall = wall
            v, d_front = self._speed.speed(scan, dv)
            mode = "follow" if v > 0.0 else "stop-turn"
        else:
            self._derivative.forget()
            held = self._wall
            plan = self._lost_wall.lost(scan, held is not None)
            if plan.mode == "hold" and held is not None:
                d1 = core.distance_error(held.distance_m, p.d_wall_m, side)
                dv = core.pd_delta_v(held.angle_rad, 0.0, d1, 0.0, p.kp_theta, 0.0, p.kp_d, 0.0)
                v, d_front = self._speed.speed(scan, dv)
                wall, mode = held, "hold"
            else:
                dv = 0.5 * plan.w_radps * p.axle_m
                v, d_front = self._speed.speed(scan, dv)
                v = min(v, plan.v_limit_mps)
                wall, mode, turn_is_set = None, plan.mode, plan.turn_is_set
        if not (v >= 0.0):
            v = 0.0
        if not math.isfinite(dv):
            dv = 0.0
        dv = self._speed.finish(v, dv, turn_is_set)
        if mode == "stop-turn":
            dv = core.stop_turn_dv(dv, side, p.stop_turn_w_radps, p.axle_m)
        w = 2.0 * dv / p.axle_m
        v_lim, w_lim = core.limit_turn_rate(v, w, p.w_max_radps)
        if w_lim != w:
            v, w = v_lim, w_lim
            dv = 0.5 * w * p.axle_m
        self._v_prev = v  # the speed commanded, after the turn-rate limit
        return Command(v, w, v - dv, v + dv, mode, wall, d_front)

    def __repr__(self) -> str:
        return f"DVWPlusController({self._params!r}, {self._strategies!r}, dt_s={self._dt_s!r})"
