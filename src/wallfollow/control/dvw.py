"""The paper's controller: ``DVWController`` (eqs. 1-12 and the documented safety additions).

``DVWController.compute_command(scan)`` looks the paper's beams up by angle
(:func:`wallfollow.control.dvw_params.beam_tables`), caches the beam indices and the
cos/sin of the chosen beams' actual angles per ``scan.metadata_key``, and runs
:func:`wallfollow.control.dvw_core.dvw_step`, the same function the simulator's fast path
compiles with numba. See ``docs/controller.md`` for the mapping of each equation to code,
the sign convention, the invalid-range rules and the modes. ``DVWParams``,
``BeamTables`` and ``beam_tables`` live in ``control/dvw_params.py`` and are re-exported
here, where users import them from.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from ..scan import LaserScan
from . import dvw_core as core
from .dvw_params import BeamTables, DVWParams, beam_tables
from .protocol import Command, VirtualWall

__all__ = ["BeamTables", "DVWController", "DVWParams", "beam_tables"]


class _Lookup(NamedTuple):
    """``BeamTables`` for the Python path: the ranges needed are gathered into a short
    list of floats, and the indices point into that list (CPython arithmetic on floats
    from a list is several times faster than on numpy scalars)."""

    gather: npt.NDArray[np.intp]
    wall_idx: list[int]
    wall_cos: list[float]
    wall_sin: list[float]
    front_idx: list[int]
    front_cos: list[float]


class _Lookups(NamedTuple):
    """The two lookups of one scan shape and the exact test that picks one.

    ``full`` holds every beam of ``BeamTables``; ``short`` only the wall beams and
    eq. (3)'s, without the body stop's. The body stop (``dvw_core.body_blocked``) loops
    in Python over every beam ahead of the axle, yet it can only fire on a reading
    ``<= r_safe_m + v * body_stop_lead_s <= reach_m`` (``v <= v_max_mps``, and -inf
    reads as 0), and the swept path (``dvw_core.swept_path_blocked``) only on a reading
    within its longest path plus its half width: when the smallest raw range of the
    ``body`` beams (NaN ignored) exceeds ``reach_m``, neither can fire, and ``short``
    gives the same command without the loops.
    """

    full: _Lookup
    short: _Lookup
    body: npt.NDArray[np.intp]
    reach_m: float


def _python_lookup(tables: BeamTables) -> _Lookup:
    used = sorted({int(i) for i in (*tables.wall_idx, *tables.front_idx) if i >= 0})
    local = {i: k for k, i in enumerate(used)}

    def remap(idx: npt.NDArray[np.int64]) -> list[int]:
        return [local[int(i)] if i >= 0 else -1 for i in idx]

    return _Lookup(
        np.array(used, dtype=np.intp),
        remap(tables.wall_idx),
        tables.wall_cos.tolist(),
        tables.wall_sin.tolist(),
        remap(tables.front_idx),
        tables.front_cos.tolist(),
    )


def _python_lookups(tables: BeamTables, params: DVWParams) -> _Lookups:
    n = params.n_front_beams
    body = tables.front_idx[n:]
    cos = tables.front_cos
    m = len(tables.front_idx)
    short = tables._replace(front_idx=tables.front_idx[:n], front_cos=np.concatenate((cos[:n], cos[m : m + n])))
    reach_m = params.r_safe_m + params.v_max_mps * params.body_stop_lead_s
    if math.isfinite(params.wheel_accel_max_mps2):
        # The swept path runs at most its steps at v_max and looks that far plus the corridor's half width.
        steps = core.swept_path_steps(params.drive_delay_steps, params.v_max_mps, params.wheel_step_change_mps)
        path_m = steps * params.v_max_mps * params.control_period_s
        reach_m = max(reach_m, path_m + core.BODY_HALF_WIDTH_SHARE * params.r_safe_m)
    return _Lookups(_python_lookup(tables), _python_lookup(short), np.array(body[body >= 0], dtype=np.intp), reach_m)


# ---------------------------------------------------------------------- controller
class DVWController:
    """The dynamic-virtual-wall controller (implements ``wallfollow.Controller``).

    Each ``compute_command`` call is one control step of the paper: P_w and P_o from
    the scan (eqs. 1-2), d_o (eq. 3), the least-squares virtual wall (eqs. 4-7), the
    speed law (eq. 8) and the PD law (eqs. 9-12), with the signed distance error
    ``d1 = s (d - d_wall)``, ``s = -1`` right, ``+1`` left (see ``dvw_core``). Beyond
    the paper it has only the safety additions of ``docs/controller.md``: one front beam
    at ``r_safe`` stops the robot, which then turns in place away from the wall at
    least at ``stop_turn_w_radps``; without a usable fit it holds the last wall for
    ``hold_steps`` calls, then searches on a slow arc; every command keeps within the
    turn-rate limit ``w_max_radps`` on its own arc. The strategy-composed variant is
    ``control.dvw_plus.DVWPlusController``.

    ``Command.mode`` is ``"follow"``, ``"stop-turn"``, ``"hold"`` (``Command.wall`` is
    then the held wall), ``"search"`` or ``"no-wall"`` (``Command.wall`` is None).
    """

    #: Every mode ``compute_command`` reports, in ``dvw_core``'s code order.
    mode_names: tuple[str, ...] = core.MODE_NAMES

    def __init__(self, params: DVWParams | None = None) -> None:
        if params is None:
            params = DVWParams()
        if not isinstance(params, DVWParams):
            raise TypeError(f"expected DVWParams, got {type(params).__name__}")
        self._params = params
        self._pvec = params.to_vector().tolist()
        self._n_wall = len(params.wall_beam_angles_rad)
        self._out = [0.0] * core.out_size(self._n_wall)
        self._key: tuple[float, float, int] | None = None
        self._lookups: _Lookups | None = None
        self.reset()

    @property
    def params(self) -> DVWParams:
        """The parameters (immutable)."""
        return self._params

    def reset(self) -> None:
        """Forget the derivative memory and the held wall (a new episode)."""
        self._state = core.new_state()
        self._held: VirtualWall | None = None

    def beam_tables(self, scan: LaserScan) -> BeamTables:
        """The beam lookup this controller uses for scans shaped like ``scan``."""
        return beam_tables(self._params, scan)

    def compute_command(self, scan: LaserScan) -> Command:
        """One control step on ``scan`` (a ``wallfollow.LaserScan``); always finite."""
        key = scan.metadata_key
        lookups = self._lookups
        if key != self._key or lookups is None:
            lookups = self._lookups = _python_lookups(beam_tables(self._params, scan), self._params)
            self._key = key
        ranges = scan.ranges_m
        lookup = lookups.short
        if lookups.body.size and not np.fmin.reduce(ranges[lookups.body]) > lookups.reach_m:
            lookup = lookups.full
        out = self._out
        core.dvw_step(
            ranges[lookup.gather].tolist(),
            scan.range_min_m,
            scan.range_max_m,
            lookup.wall_idx,
            lookup.wall_cos,
            lookup.wall_sin,
            lookup.front_idx,
            lookup.front_cos,
            self._pvec,
            self._state,
            out,
        )
        mode = int(out[core.O_MODE])
        wall: VirtualWall | None
        if mode <= core.MODE_STOP_TURN:
            n = int(out[core.O_N])
            points = np.array(out[core.O_POINTS : core.O_POINTS + 2 * n]).reshape(n, 2)
            points.flags.writeable = False
            wall = VirtualWall(
                out[core.O_A], out[core.O_B], out[core.O_D], out[core.O_THETA], points, out[core.O_RESIDUAL]
            )
            self._held = wall
        elif mode == core.MODE_HOLD:
            wall = self._held
        else:
            wall = None
        v = out[core.O_V]
        dv = out[core.O_DV]
        return Command(v, out[core.O_W], v - dv, v + dv, core.MODE_NAMES[mode], wall, out[core.O_D_FRONT])

    def __repr__(self) -> str:
        return f"DVWController({self._params!r})"
