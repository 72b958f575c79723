"""The compiled episode path: one numba function runs a whole DVW or baseline episode.

``run_fast`` simulates what ``Simulation(world, robot, Lidar(lidar), DVWController(dvw),
...).run(duration_s)`` simulates, with the same timing, actuation, collision, lap, stuck and
randomness rules (see ``wallfollow.sim.stepper`` and ``wallfollow.sim.simulation``), and
returns the same ``Trace`` (``sim_path = "fast"``). ``run_fast_many`` runs many episodes
on a process pool. ``run_compiled`` runs an ``Episode`` of any ``COMPILED_CONTROLLERS``
controller: the paper's ``dvw`` and the four baselines.

It sits above both the simulator and the controller because it composes their pure
functions. Same source, two paths: nothing in the episode is re-implemented here. The
step is the stepper's kernels (``sim.stepper.KERNELS``: ``move_step`` and what it calls)
after ``robot.actuate``, exactly what ``Stepper.step`` calls; they, the robot and lap
functions and the geometry loops are registered with ``numba.extending.register_jitable``,
which leaves them plain Python for the stepper and makes numba compile them when the
episode function calls them. The geometry queries they make (clearance, side distance)
are the compiled kernels of ``sim.spatial_index`` over the world's grid, which the
stepper calls too. The DVW step is ``dvw_core.compile_core(numba.njit)``, the lidar its
own compiled ``scan_ranges`` over the world's lidar grid (``sim.lidar_grid``). The episode's loop is scan -> controller step ->
actuate -> ``move_step`` -> record, the loop of ``Simulation.run``;
``tests/runs/test_compiled.py`` checks that both give the same trace.

The controller step is a slot with one signature, ``(ranges, rmin, rmax, stamp, fresh,
tables, pvec, state, out, cmd)``, which fills ``cmd`` (the command, its mode code, the
trace's diagnostics): the DVW core's step on every control step, or a baseline's kernel
(``compile_core(numba.njit)`` of the module whose controller runs it as plain Python) on
each new scan, with the tables, parameter vector and reset state the controller itself
builds. ``_build`` binds one controller's slot into a copy of the episode function, so
each controller kind is one compiled episode.

Caching: each episode function is compiled once per machine and cached on disk
(``numba`` ``cache=True``). numba only notices edits to the file that defines a cached
function, so the function closes over its controller kind and a fingerprint of every
source file it is built from (``source_files(kind)``; numba hashes closure values into
the cache key): editing the stepper, the robot, the lidar, the DVW core or a baseline
recompiles the episodes built from it instead of loading a stale binary.

Randomness: a ``np.random.Generator`` passed into numba draws the same numbers as in
Python (numba implements numpy's algorithms on the same bit generator state; the
tests check it), so a seeded fast episode matches a seeded plain one with noise too.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import math
import mmap
import multiprocessing
import os
import types
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba.extending import register_jitable

from .._checks import positive_number
from ..control import dvw_core
from ..control.baselines import common as baseline_common
from ..control.baselines import fsm, fuzzy, switching, two_beam_pd
from ..control.dvw import DVWParams, beam_tables
from ..errors import ConfigError
from ..scan import LaserScan
from ..side import side_sign
from ..sim import geometry, lap, lidar, progress, robot, spatial_index, stepper, trace
from ..sim.lidar import LidarParams, beam_directions, scan_ranges
from ..sim.lidar_grid import build_lidar_grid
from ..sim.pose import Pose
from ..sim.progress import STUCK_MIN_PATH_M, STUCK_WINDOW_S, progress_stuck, window_steps
from ..sim.robot import RobotParams, actuate
from ..sim.simulation import validate_start, world_arrays
from ..sim.spatial_index import build_grid
from ..sim.stepper import measure, move_step, num_steps
from ..sim.trace import (
    END_COLLISION,
    END_DURATION,
    END_LAP,
    END_REASONS,
    END_STUCK,
    FLOAT_COLUMNS,
    INT_COLUMNS,
    TRACE_COLUMNS,
    Trace,
    trace_from_columns,
)
from ..sim.world import World
from .spec import COMPILED_CONTROLLERS, Episode

__all__ = [
    "COMPILED_CONTROLLERS",
    "JITABLE",
    "SOURCE_FILES",
    "MIN_TASK_STEPS",
    "TASKS_PER_WORKER",
    "FastEpisode",
    "compiled_episode",
    "run_compiled",
    "run_fast",
    "run_fast_many",
    "source_files",
]

#: The plain-Python functions the episode function compiles (``register_jitable``).
JITABLE = (
    geometry.point_segment_distance_scalar,
    geometry.min_distance_to_walls_loop,
    *robot.KERNELS,
    lap.gate_crossing,
    *stepper.KERNELS,
    progress.progress_stuck,
)

for _fn in JITABLE:
    if not isinstance(_fn, numba.core.dispatcher.Dispatcher):  # already compiled: nothing to do
        register_jitable(_fn)

_dvw_step = dvw_core.compile_core(numba.njit).dvw_step

#: Every source file the episode function is built from whatever its controller: the
#: files of ``JITABLE``, the lidar kernel, the spatial index, the trace's column order
#: (compiled in as constants) and this file. ``source_files(kind)`` adds the controller's.
SOURCE_FILES: tuple[str, ...] = tuple(
    sorted(
        {inspect.getfile(getattr(fn, "py_func", fn)) for fn in JITABLE}
        | {inspect.getfile(m) for m in (lidar, spatial_index, trace)}
        | {__file__}
    )
)

#: The baseline modules the compiled episode runs and their step kernels, by controller name.
_BASELINES: dict[str, tuple[types.ModuleType, str]] = {
    "two-beam-pd": (two_beam_pd, "two_beam_pd_step"),
    "fuzzy": (fuzzy, "fuzzy_step"),
    "switching": (switching, "switching_step"),
    "fsm": (fsm, "fsm_step"),
}
if set(COMPILED_CONTROLLERS) != {"dvw", *_BASELINES}:
    raise AssertionError("runs.spec.COMPILED_CONTROLLERS must name the controllers compiled here")

# The command slot (``cmd``) every controller step fills for the episode: the command,
# its mode code and the trace's diagnostics (the DVW wall; NaN / 0 for the baselines).
K_V, K_W, K_MODE, K_D_FRONT, K_A, K_B, K_D, K_THETA, K_N = range(9)
CMD_SIZE = 9


def source_files(kind: str) -> tuple[str, ...]:
    """``SOURCE_FILES`` and the controller ``kind``'s own (the DVW core; a baseline's
    module, the baselines' common kernels and the DVW core's turn-rate limit)."""
    if kind == "dvw":
        own = {inspect.getfile(dvw_core)}
    else:
        own = {inspect.getfile(m) for m in (_BASELINES[kind][0], baseline_common, dvw_core)}
    return tuple(sorted(set(SOURCE_FILES) | own))


def _dvw_slot(
    ranges: Any, rmin: float, rmax: float, stamp: float, fresh: bool, tables: Any, pvec: Any, state: Any,
    out: Any, cmd: Any,
) -> None:
    """The DVW step in the episode's controller slot: every control step, on the latest
    scan (the paper's controller works per call, fresh scan or not)."""
    _dvw_step(ranges, rmin, rmax, tables[0], tables[1], tables[2], tables[3], tables[4], pvec, state, out)
    cmd[K_V] = out[O_V]
    cmd[K_W] = out[O_W]
    cmd[K_MODE] = out[O_MODE]
    cmd[K_D_FRONT] = out[O_D_FRONT]
    cmd[K_A] = out[O_A]
    cmd[K_B] = out[O_B]
    cmd[K_D] = out[O_D]
    cmd[K_THETA] = out[O_THETA]
    cmd[K_N] = out[O_N]


def _baseline_slot(kind: str) -> Any:
    """A baseline's step in the episode's controller slot, compiled: on a new scan only
    (``fresh``; ``CachedController``'s same-scan cache), on the wall-side view."""
    module, step_name = _BASELINES[kind]
    core = module.compile_core(numba.njit)
    step = getattr(core, step_name)
    view_of = core.wall_side_view
    p_cap = baseline_common.P_CAP
    b_v, b_w, b_mode, b_front = (baseline_common.O_V, baseline_common.O_W, baseline_common.O_MODE,
                                 baseline_common.O_D_FRONT)  # fmt: skip

    def slot(
        ranges: Any, rmin: float, rmax: float, stamp: float, fresh: bool, tables: Any, pvec: Any, state: Any,
        out: Any, cmd: Any,
    ) -> None:
        if not fresh:
            return
        view = np.empty(ranges.shape[0])
        view_of(ranges, rmin, rmax, pvec[p_cap], view)
        step(view, stamp, tables, pvec, state, out)
        cmd[K_V] = out[b_v]
        cmd[K_W] = out[b_w]
        cmd[K_MODE] = out[b_mode]
        cmd[K_D_FRONT] = out[b_front]
        cmd[K_A] = math.nan
        cmd[K_B] = math.nan
        cmd[K_D] = math.nan
        cmd[K_THETA] = math.nan
        cmd[K_N] = 0.0

    return numba.njit(slot)


def _slot(kind: str) -> Any:
    """The compiled controller slot of ``kind``."""
    return numba.njit(_dvw_slot) if kind == "dvw" else _baseline_slot(kind)


#: The controller step ``episode`` calls; ``_build`` binds each controller's compiled slot
#: in a copy of this module's namespace.
controller_step: Any = _dvw_slot


# Column indices of the row matrix (compile-time constants in the episode function).
_COL = {name: i for i, name in enumerate(TRACE_COLUMNS)}
C_T = _COL["t_s"]
C_X = _COL["x_m"]
C_Y = _COL["y_m"]
C_YAW = _COL["yaw_rad"]
C_VCMD = _COL["v_cmd_mps"]
C_WCMD = _COL["w_cmd_radps"]
C_V = _COL["v_mps"]
C_W = _COL["w_radps"]
C_S = _COL["s_m"]
C_DFRONT = _COL["d_front_m"]
C_WD = _COL["wall_d_m"]
C_WTH = _COL["wall_theta_rad"]
C_WA = _COL["wall_a"]
C_WB = _COL["wall_b_m"]
C_WN = _COL["wall_n"]
C_VERR = _COL["virtual_error_m"]
C_TRUE = _COL["true_wall_dist_m"]
C_TERR = _COL["true_wall_error_m"]
C_CLEAR = _COL["clearance_m"]
C_MODE = _COL["mode"]
C_STAMP = _COL["scan_stamp_s"]

O_V = dvw_core.O_V
O_W = dvw_core.O_W
O_MODE = dvw_core.O_MODE
O_A = dvw_core.O_A
O_B = dvw_core.O_B
O_D = dvw_core.O_D
O_THETA = dvw_core.O_THETA
O_N = dvw_core.O_N
O_D_FRONT = dvw_core.O_D_FRONT

# Packed lidar settings (``_lidar_vector``).
L_MOUNT_X, L_MOUNT_Y, L_MOUNT_YAW, L_ANGLE_MIN, L_INC = 0, 1, 2, 3, 4
L_RMIN, L_RMAX, L_NOISE, L_DROPOUT, L_NO_RETURN, L_TOO_CLOSE = 5, 6, 7, 8, 9, 10
# Packed robot settings (``_robot_vector``).
R_AXLE, R_RADIUS, R_WHEEL_MAX, R_MAX_CHANGE, R_SLIP = 0, 1, 2, 3, 4


def _fingerprint(kind: str = "dvw") -> int:
    """63-bit hash of the contents of ``source_files(kind)``."""
    h = hashlib.sha256()
    for path in source_files(kind):
        h.update(Path(path).read_bytes())
    return int.from_bytes(h.digest()[:8], "little") >> 1


def _build(fingerprint: int, kind: str = "dvw") -> Any:
    """The episode function of controller ``kind``, compiled (or loaded from numba's
    cache, keyed by ``(fingerprint, kind)``)."""

    def episode(
        seg: Any,
        circ: Any,
        grid: Any,
        lgrid: Any,
        gx: float,
        gy: float,
        gyaw: float,
        rob: Any,
        n_delay: int,
        dt: float,
        period: float,
        n: int,
        sgn: float,
        d_wall: float,
        stop_at_lap: bool,
        stop_on_collision: bool,
        stuck_steps: int,
        stuck_min_path_m: float,
        lid: Any,
        beam_cos: Any,
        beam_sin: Any,
        tables: Any,
        pvec: Any,
        state: Any,
        out: Any,
        rng: Any,
        rows: Any,
        coll: Any,
    ) -> tuple[int, int, float, int, float, float, float]:
        # The closure value is part of numba's cache key (see the module docstring).
        tag = (fingerprint, kind)  # noqa: F841
        axle = rob[R_AXLE]
        radius = rob[R_RADIUS]
        wheel_max = rob[R_WHEEL_MAX]
        max_change = rob[R_MAX_CHANGE]
        slip = rob[R_SLIP]
        rmin = lid[L_RMIN]
        rmax = lid[L_RMAX]
        nb = beam_cos.shape[0]
        true_m = np.empty(nb)
        ranges = np.empty(nb)
        cmd = np.zeros(CMD_SIZE)
        fresh = True  # the scan is new to the controller
        fifo = np.zeros((n_delay, 2))
        history = np.zeros(stuck_steps + 1)  # sim.progress.new_progress
        head = 0
        wheels = np.zeros(2)
        x = gx
        y = gy
        yaw = gyaw
        s = 0.0
        true_d, clear = measure(x, y, yaw, sgn, seg, circ, grid, radius)
        end = END_DURATION
        lap_time = math.nan
        n_coll = 0
        in_contact = False

        # The lidar casts what its grid files within its range (the same ranges); a
        # world of one cell is cast whole.
        scan_ranges(
            seg, circ, x, y, yaw, lid[L_MOUNT_X], lid[L_MOUNT_Y], lid[L_MOUNT_YAW],
            lid[L_ANGLE_MIN], lid[L_INC], beam_cos, beam_sin, rmin, rmax, lid[L_NOISE],
            lid[L_DROPOUT], lid[L_NO_RETURN], lid[L_TOO_CLOSE], rng, true_m, ranges, lgrid,
        )  # fmt: skip
        stamp = 0.0
        last_j = 0
        n_rows = 0
        for k in range(n):
            t = k * dt
            controller_step(ranges, rmin, rmax, stamp, fresh, tables, pvec, state, out, cmd)
            fresh = False
            v_cmd = cmd[K_V]
            w_cmd = cmd[K_W]
            v, w, head = actuate(v_cmd, w_cmd, fifo, head, wheels, axle, wheel_max, max_change, slip, rng)
            row = rows[k]
            row[C_T] = t
            row[C_X] = x
            row[C_Y] = y
            row[C_YAW] = yaw
            row[C_VCMD] = v_cmd
            row[C_WCMD] = w_cmd
            row[C_V] = v
            row[C_W] = w
            row[C_S] = s
            row[C_DFRONT] = cmd[K_D_FRONT]
            row[C_WD] = cmd[K_D]
            row[C_WTH] = cmd[K_THETA]
            row[C_WA] = cmd[K_A]
            row[C_WB] = cmd[K_B]
            row[C_WN] = cmd[K_N]
            row[C_VERR] = cmd[K_D] - d_wall
            row[C_TRUE] = true_d
            row[C_TERR] = true_d - d_wall
            row[C_CLEAR] = clear
            row[C_MODE] = cmd[K_MODE]
            row[C_STAMP] = stamp
            n_rows = k + 1

            (
                x, y, yaw, s, true_d, clear, blocked, new_hit, in_contact, contact_t,
                lap_time, lap_now, j, sx, sy, syaw, scan_stamp,
            ) = move_step(
                k, x, y, yaw, s, clear, v, w, wheels, in_contact, lap_time, last_j, dt, period,
                seg, circ, grid, radius, sgn, gx, gy, gyaw,
            )  # fmt: skip
            if new_hit:
                coll[n_coll, 0] = contact_t
                coll[n_coll, 1] = x
                coll[n_coll, 2] = y
                n_coll += 1
            if blocked and stop_on_collision:
                end = END_COLLISION
                break
            if lap_now and stop_at_lap:
                end = END_LAP
                break
            if progress_stuck(history, k + 1, s, stuck_min_path_m):
                end = END_STUCK
                break
            if j > last_j and k + 1 < n:
                scan_ranges(
                    seg, circ, sx, sy, syaw, lid[L_MOUNT_X], lid[L_MOUNT_Y], lid[L_MOUNT_YAW],
                    lid[L_ANGLE_MIN], lid[L_INC], beam_cos, beam_sin, rmin, rmax, lid[L_NOISE],
                    lid[L_DROPOUT], lid[L_NO_RETURN], lid[L_TOO_CLOSE], rng, true_m, ranges, lgrid,
                )  # fmt: skip
                stamp = scan_stamp
                fresh = True
            last_j = j
        return n_rows, end, lap_time, n_coll, x, y, yaw

    namespace = dict(globals())
    namespace["controller_step"] = _slot(kind)
    clone = types.FunctionType(episode.__code__, namespace, episode.__name__, None, episode.__closure__)
    clone.__qualname__ = episode.__qualname__
    clone.__module__ = episode.__module__
    return numba.njit(cache=True)(clone)


_EPISODES: dict[str, Any] = {}
_FINGERPRINTS: dict[str, int] = {}


def compiled_episode(kind: str = "dvw") -> Any:
    """The compiled episode function of controller ``kind`` (a ``COMPILED_CONTROLLERS``
    name), compiled or loaded from the cache on first use."""
    if kind not in _EPISODES:
        if kind not in COMPILED_CONTROLLERS:
            raise ConfigError(f"expected one of {', '.join(COMPILED_CONTROLLERS)}, got {kind!r}", field="controller")
        _FINGERPRINTS[kind] = _fingerprint(kind)
        _EPISODES[kind] = _build(_FINGERPRINTS[kind], kind)
    return _EPISODES[kind]


# ---------------------------------------------------------------------- Python glue
def _robot_vector(rp: RobotParams, dt_s: float) -> np.ndarray:
    vec = np.empty(5)
    vec[R_AXLE] = rp.axle_m
    vec[R_RADIUS] = rp.body_radius_m
    vec[R_WHEEL_MAX] = rp.wheel_speed_max_mps
    vec[R_MAX_CHANGE] = rp.wheel_accel_max_mps2 * dt_s
    vec[R_SLIP] = rp.slip_sigma
    return vec


def _lidar_vector(lp: LidarParams) -> np.ndarray:
    vec = np.empty(11)
    vec[L_MOUNT_X] = lp.mount_x_m
    vec[L_MOUNT_Y] = lp.mount_y_m
    vec[L_MOUNT_YAW] = lp.mount_yaw_rad
    vec[L_ANGLE_MIN] = lp.angle_min_rad
    vec[L_INC] = lp.angle_increment_rad
    vec[L_RMIN] = lp.range_min_m
    vec[L_RMAX] = lp.range_max_m
    vec[L_NOISE] = lp.noise_sigma_m
    vec[L_DROPOUT] = lp.dropout_prob
    vec[L_NO_RETURN] = lp.no_return_value
    vec[L_TOO_CLOSE] = lp.too_close_value
    return vec


def _tables(dvw: DVWParams, lp: LidarParams) -> tuple[np.ndarray, ...]:
    """The DVW step's beam tables for scans of ``lp``, each controller its own copy of
    the kept ``_scan_tables``."""
    return tuple(
        a.copy()
        for a in _scan_tables(
            dvw, lp.angle_min_rad, lp.angle_increment_rad, lp.num_beams, lp.range_min_m, lp.range_max_m
        )
    )


@functools.lru_cache(maxsize=64)
def _scan_tables(
    dvw: DVWParams, angle_min_rad: float, angle_increment_rad: float, num_beams: int, range_min_m: float,
    range_max_m: float,
) -> tuple[np.ndarray, ...]:
    """``beam_tables`` for the scan's metadata, which is all the lookup depends on; kept,
    because the lookup in Python takes about half a millisecond, as long as a few hundred
    compiled steps, and a sweep runs the same parameters many times."""
    probe = LaserScan(
        angle_min_rad=angle_min_rad,
        angle_increment_rad=angle_increment_rad,
        ranges_m=np.zeros(num_beams),
        range_min_m=range_min_m,
        range_max_m=range_max_m,
    )
    return tuple(np.ascontiguousarray(a) for a in beam_tables(dvw, probe))


@dataclass(frozen=True, eq=False)
class _Controller:
    """What the episode function's controller slot reads: the kind (which compiled
    episode), the step's beam tables, packed parameters, reset state and ``out``
    vector, and the mode names of its codes."""

    kind: str
    side: str
    tables: tuple[Any, ...]
    pvec: np.ndarray
    state: np.ndarray
    out: np.ndarray
    mode_names: tuple[str, ...]


def _contiguous(tables: Any) -> Any:
    if isinstance(tables, tuple):
        return tuple(_contiguous(t) for t in tables)
    return np.ascontiguousarray(tables)


def _dvw_controller(dvw: DVWParams, lp: LidarParams) -> _Controller:
    tables = _tables(dvw, lp)
    return _Controller(
        "dvw", dvw.side, tables, np.asarray(dvw.to_vector(), dtype=np.float64), np.zeros(dvw_core.STATE_SIZE),
        np.zeros(dvw_core.out_size(tables[0].shape[0])), tuple(dvw_core.MODE_NAMES),
    )  # fmt: skip


def _baseline_controller(kind: str, ctrl: Any, lp: LidarParams) -> _Controller:
    """The slot's inputs from a baseline controller: the very tables, vector and reset
    state its Python ``compute_command`` passes to the same kernel."""
    tables = ctrl.kernel_tables(lp.angle_min_rad, lp.angle_increment_rad, lp.num_beams)
    return _Controller(
        kind, ctrl.params.side, _contiguous(tables), np.asarray(ctrl.params.to_vector(), dtype=np.float64),
        np.asarray(ctrl.initial_state(), dtype=np.float64), np.zeros(ctrl.out_size), tuple(ctrl.mode_names),
    )  # fmt: skip


def run_fast(
    world: Any,
    robot_params: RobotParams,
    lidar_params: LidarParams,
    dvw_params: DVWParams,
    *,
    duration_s: float,
    seed: int | np.random.Generator,
    dt_s: float = 0.1,
    scan_period_s: float | None = None,
    start: Any = None,
    side: str | None = None,
    d_wall_m: float | None = None,
    stop_at_lap: bool = True,
    stop_on_collision: bool = True,
) -> Trace:
    """Run one DVW episode as one compiled function; the same ``Trace`` as the plain loop.

    Args:
        world: a ``World``.
        robot_params, lidar_params, dvw_params: the robot, the lidar and the controller.
        duration_s: episode length limit, seconds.
        seed: an int seed (``np.random.default_rng(seed)``) or a generator, which then
            advances exactly as the plain loop would advance it.
        dt_s: control period, seconds.
        scan_period_s: time between scans, default ``lidar_params.scan_period_s``.
        start: start pose, default ``world.start``.
        side: the followed side; default ``dvw_params.side``, and it must agree with it.
        d_wall_m: the wall distance for the errors, default ``dvw_params.d_wall_m``.
        stop_at_lap, stop_on_collision: as for ``Simulation``.

    Raises:
        ConfigError: as ``Simulation`` and ``Simulation.run`` do, plus ``field="side"``
            when ``side`` disagrees with ``dvw_params.side``.
    """
    if not isinstance(robot_params, RobotParams):
        raise TypeError(f"robot_params must be RobotParams, got {type(robot_params).__name__}")
    if not isinstance(lidar_params, LidarParams):
        raise TypeError(f"lidar_params must be LidarParams, got {type(lidar_params).__name__}")
    if not isinstance(dvw_params, DVWParams):
        raise TypeError(f"dvw_params must be DVWParams, got {type(dvw_params).__name__}")
    if side is not None and side != dvw_params.side:
        raise ConfigError(
            f"{side!r} disagrees with the controller's side {dvw_params.side!r}", field="side"
        )
    dt = positive_number(dt_s, "dt_s")
    period = positive_number(lidar_params.scan_period_s if scan_period_s is None else scan_period_s, "scan_period_s")
    d_wall = positive_number(dvw_params.d_wall_m if d_wall_m is None else d_wall_m, "d_wall_m")
    duration = positive_number(duration_s, "duration_s")
    n = num_steps(duration, dt)
    if n < 1:
        raise ConfigError(f"must be at least one control step ({dt} s), got {duration_s!r}", field="duration_s")
    if isinstance(seed, np.random.Generator):
        rng = seed
    elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0:
        rng = np.random.default_rng(int(seed))
    else:
        raise ConfigError(f"must be an integer >= 0 or a numpy Generator, got {seed!r}", field="seed")
    seg, circ = world_arrays(world)
    pose = validate_start(world, start, robot_params.body_radius_m, seg, circ)
    return _run_checked(
        seg, circ, *_grids(world, seg, circ), pose, robot_params, lidar_params, _dvw_controller(dvw_params, lidar_params), dt, period, n,
        d_wall, bool(stop_at_lap), bool(stop_on_collision), rng,
    )  # fmt: skip


def run_compiled(episode: Episode, controller: Any) -> Trace:
    """Run an ``Episode`` (``runs.spec.resolve_episode``: every value already checked;
    ``Episode.compiles``: the paper's ``dvw`` or a baseline, without faults) as one
    compiled function; the same ``Trace`` as the plain loop.

    ``controller`` is the episode's controller as ``runs.episode.make_episode_controller``
    builds it: a baseline's episode runs its kernel with its tables, parameters and reset
    state; DVW's runs the core on ``episode.dvw_params``. The runner
    (``runs.episode.run``) calls this; ``run_fast`` is the same DVW episode from separate
    arguments, checked there.
    """
    prof = episode.profile
    seg, circ = world_arrays(episode.world)
    if episode.controller == "dvw":
        ctrl = _dvw_controller(episode.dvw_params, prof.lidar)
    else:
        ctrl = _baseline_controller(str(episode.controller), controller, prof.lidar)
    return _run_checked(
        seg, circ, *_grids(episode.world, seg, circ), episode.start, prof.robot, prof.lidar, ctrl, prof.dt_s, prof.scan_period_s,
        num_steps(episode.duration_s, prof.dt_s), episode.d_wall_m, episode.stop_at_lap,
        episode.stop_on_collision, episode.rng(),
    )  # fmt: skip


def _grids(world: Any, seg: Any, circ: Any) -> tuple[Any, Any]:
    """The grid and the lidar grid of ``world``'s arrays ``seg`` and ``circ``: a
    ``World``'s own (built once per world and kept), else ones built for this episode."""
    if isinstance(world, World):
        return world.grid, world.lidar_grid
    return build_grid(seg, circ), build_lidar_grid(seg, circ)


def _run_checked(
    seg: Any,
    circ: Any,
    grid: Any,
    lgrid: Any,
    pose: Pose,
    robot_params: RobotParams,
    lidar_params: LidarParams,
    ctrl: _Controller,
    dt: float,
    period: float,
    n: int,
    d_wall: float,
    stop_at_lap: bool,
    stop_on_collision: bool,
    rng: np.random.Generator,
) -> Trace:
    """The compiled episode on checked values (the world as its arrays, their grid and
    their lidar grid, a free start)."""
    run_side = ctrl.side
    # numba types read-only arrays separately: a World's arrays are read-only, the same
    # World unpickled in a worker is not, and either would compile a second signature.
    seg = np.array(seg, dtype=np.float64, order="C")
    circ = np.array(circ, dtype=np.float64, order="C")

    rows = np.empty((n, len(TRACE_COLUMNS)))
    coll = np.empty((n, 3))
    beam_cos, beam_sin = beam_directions(
        lidar_params.angle_min_rad, lidar_params.angle_increment_rad, lidar_params.num_beams
    )
    n_rows, end, lap_time, n_coll, fx, fy, fyaw = compiled_episode(ctrl.kind)(
        seg,
        circ,
        grid,
        lgrid,
        pose.x,
        pose.y,
        pose.yaw,
        _robot_vector(robot_params, dt),
        robot_params.delay_steps(dt),
        dt,
        period,
        n,
        side_sign(run_side),
        d_wall,
        stop_at_lap,
        stop_on_collision,
        window_steps(STUCK_WINDOW_S, dt),
        STUCK_MIN_PATH_M,
        _lidar_vector(lidar_params),
        beam_cos,
        beam_sin,
        ctrl.tables,
        ctrl.pvec,
        ctrl.state.copy(),
        ctrl.out.copy(),
        rng,
        rows,
        coll,
    )
    rows = rows[:n_rows]
    return trace_from_columns(
        {name: rows[:, i] for i, name in enumerate(TRACE_COLUMNS)},
        mode_names=ctrl.mode_names,
        collisions=tuple(tuple(c) for c in coll[:n_coll].tolist()),
        end_reason=END_REASONS[end],
        lap_time_s=None if math.isnan(lap_time) else lap_time,
        final_pose=Pose(fx, fy, fyaw),
        dt_s=dt,
        side=run_side,
        start=pose,
        d_wall_m=d_wall,
        sim_path="fast",
    )


# ---------------------------------------------------------------------- many episodes
@dataclass(frozen=True)
class FastEpisode:
    """One episode for ``run_fast_many``: the arguments of ``run_fast`` as plain,
    picklable data (``seed`` must be an int here, so each worker builds its own
    generator)."""

    world: Any
    robot: RobotParams
    lidar: LidarParams
    dvw: DVWParams
    duration_s: float
    seed: int
    dt_s: float = 0.1
    scan_period_s: float | None = None
    start: Any = None
    d_wall_m: float | None = None
    stop_at_lap: bool = True
    stop_on_collision: bool = True

    def run(self) -> Trace:
        """``run_fast`` with these arguments."""
        return run_fast(
            self.world,
            self.robot,
            self.lidar,
            self.dvw,
            duration_s=self.duration_s,
            seed=self.seed,
            dt_s=self.dt_s,
            scan_period_s=self.scan_period_s,
            start=self.start,
            d_wall_m=self.d_wall_m,
            stop_at_lap=self.stop_at_lap,
            stop_on_collision=self.stop_on_collision,
        )


#: Each pool task takes this share, 1 / (TASKS_PER_WORKER * workers), of the steps not
#: yet given out (guided self-scheduling): the first tasks are large, so there are few,
#: and the last are small, so that the workers finish within a small task of each other
#: even when episodes end early (a lap) or a worker is slowed down.
TASKS_PER_WORKER = 2
#: ... and runs episodes of at least this many steps in all: a task costs the parent and
#: the worker a fraction of a millisecond, 2,000 steps are ~20 ms of work on scene1.
MIN_TASK_STEPS = 2_000

# Traces come back through memory the workers share with the parent: a pipe moves only
# ~100-300 MB/s between processes (multiprocessing reads it in 64 kB pieces and copies
# each result three times), and a trace is ~170 bytes per step, so at 600k steps/s per
# worker the pipe, not the simulation, would set the pace. Before the workers fork, the
# parent maps one buffer per task and files it with the episodes under the call
# (``_SHARED``); a task is then only its call, its index and its episodes' range, and
# the workers run the parent's own episodes (their worlds with the grids built already)
# instead of unpickled copies. A worker writes each trace's columns into its task's
# buffer and sends back only the rest; the parent's traces are read-only views of the
# buffers. Where processes cannot fork, the episodes travel pickled and the columns
# come back through the pipe as two arrays per trace (``_packed``), still ~10x cheaper
# to pickle than 21 separate ones.
_SHARED: dict[int, tuple[list[FastEpisode], list[mmap.mmap]]] = {}
_CAN_FORK = "fork" in multiprocessing.get_all_start_methods()
#: The pools of earlier calls whose workers may still be exiting.
_ENDING: list[ProcessPoolExecutor] = []
_NUM_FLOAT = len(FLOAT_COLUMNS)
_NUM_INT = len(INT_COLUMNS)

_Packed = tuple[np.ndarray, np.ndarray, dict[str, Any]]


def _capacity(ep: FastEpisode) -> int:
    """Bytes of shared buffer for the columns of ``ep``'s longest possible trace."""
    return num_steps(ep.duration_s, ep.dt_s) * len(TRACE_COLUMNS) * 8


def _column_blocks(buf: Any, offset: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The float ``(19, n)`` and int ``(2, n)`` column blocks of a trace at ``offset``."""
    floats = np.frombuffer(buf, np.float64, _NUM_FLOAT * n, offset).reshape(_NUM_FLOAT, n)
    ints_at = offset + 8 * _NUM_FLOAT * n
    ints = np.frombuffer(buf, np.int64, _NUM_INT * n, ints_at).reshape(_NUM_INT, n)
    return floats, ints


def _meta(tr: Trace) -> dict[str, Any]:
    return {k: v for k, v in vars(tr).items() if k not in TRACE_COLUMNS}


def _trace_of(floats: np.ndarray, ints: np.ndarray, meta: dict[str, Any]) -> Trace:
    """A worker's ``Trace`` again from its fields, its columns read-only rows of the
    two blocks. Like unpickling, this restores a ``Trace`` that was built (and checked)
    in the worker, without checking it again."""
    floats.flags.writeable = False
    ints.flags.writeable = False
    tr = object.__new__(Trace)
    state = vars(tr)
    state.update(meta)
    state.update(zip(FLOAT_COLUMNS, floats, strict=True))
    state.update(zip(INT_COLUMNS, ints, strict=True))
    return tr


def _run_task_shared(call: int, index: int, start: int, stop: int) -> list[tuple[int, dict[str, Any]]]:
    """Run episodes ``start:stop`` of call ``call``; write their columns into its buffer
    ``index``."""
    episodes, buffers = _SHARED[call]
    buf = buffers[index]
    offset = 0
    done = []
    for spec in episodes[start:stop]:
        tr = spec.run()
        n = len(tr)
        floats, ints = _column_blocks(buf, offset, n)
        for row, name in zip(floats, FLOAT_COLUMNS, strict=True):
            row[:] = getattr(tr, name)
        for row, name in zip(ints, INT_COLUMNS, strict=True):
            row[:] = getattr(tr, name)
        done.append((n, _meta(tr)))
        offset += _capacity(spec)
    return done


def _run_task_piped(specs: tuple[FastEpisode, ...]) -> list[_Packed]:
    out = []
    for spec in specs:
        tr = spec.run()
        floats = np.stack([getattr(tr, c) for c in FLOAT_COLUMNS])
        out.append((floats, np.stack([getattr(tr, c) for c in INT_COLUMNS]), _meta(tr)))
    return out


def _tasks(episodes: list[FastEpisode], workers: int) -> list[range]:
    """Consecutive runs of episodes, as index ranges: each ends with the episode whose
    steps take it to its share of the steps still to give out (``TASKS_PER_WORKER``), or
    to ``MIN_TASK_STEPS`` when that is more; the steps are each episode's limit
    (``duration_s``)."""
    steps = [num_steps(ep.duration_s, ep.dt_s) for ep in episodes]
    left = sum(steps)
    tasks: list[range] = []
    start = 0
    total = 0
    want = max(MIN_TASK_STEPS, left // (TASKS_PER_WORKER * workers))
    for i, n in enumerate(steps):
        total += n
        if total >= want:
            tasks.append(range(start, i + 1))
            start, left, total = i + 1, left - total, 0
            want = max(MIN_TASK_STEPS, left // (TASKS_PER_WORKER * workers))
    if start < len(episodes):
        tasks.append(range(start, len(episodes)))
    return tasks


def _load(ep: FastEpisode) -> None:
    """Run one control step of ``ep``: the compiled code its episodes run is then in this
    process (numba compiles a function, or loads it from its cache, on its first call)."""
    replace(ep, duration_s=ep.dt_s).run()


def run_fast_many(episodes: Sequence[FastEpisode], jobs: int | None = None) -> list[Trace]:
    """Run ``episodes`` with ``run_fast``, ``jobs`` processes at a time, in order.

    ``jobs=1`` runs them in this process; ``None`` uses ``os.cpu_count()``. One control
    step of the first episode runs here first, so that numba compiles the episode (or
    loads it from its cache) once, in this process, and forked workers inherit it
    instead of each loading it again. Each task is a run of consecutive episodes, the
    later ones shorter (``TASKS_PER_WORKER``, ``MIN_TASK_STEPS``), and the traces' columns
    come back through shared memory: the returned traces' columns are read-only views
    of it. Each episode seeds its own generator from
    ``FastEpisode.seed``, so the result does not depend on ``jobs``.
    """
    episodes = list(episodes)
    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError(f"must be an integer >= 1, got {jobs!r}", field="jobs")
    for i, ep in enumerate(episodes):
        if not isinstance(ep, FastEpisode):
            raise TypeError(f"episodes[{i}] must be a FastEpisode, got {type(ep).__name__}")
    if not episodes:
        return []
    if jobs == 1 or len(episodes) == 1:
        return [ep.run() for ep in episodes]
    tasks = _tasks(episodes, min(jobs, len(episodes)))
    if len(tasks) == 1:  # too few steps to share out: a worker would only add its start
        return [ep.run() for ep in episodes]
    while _ENDING:
        _ENDING.pop().shutdown(wait=True)
    _load(episodes[0])
    workers = min(jobs, len(tasks))
    if not _CAN_FORK:
        with ProcessPoolExecutor(max_workers=workers, initializer=_load, initargs=(episodes[0],)) as pool:
            runs = [tuple(episodes[t.start : t.stop]) for t in tasks]
            return [_trace_of(*p) for done in pool.map(_run_task_piped, runs) for p in done]
    call = id(tasks)  # unique while this call runs: it holds ``tasks``
    sizes = [sum(_capacity(ep) for ep in episodes[t.start : t.stop]) for t in tasks]
    buffers = [mmap.mmap(-1, max(1, size)) for size in sizes]
    _SHARED[call] = (episodes, buffers)  # before the pool forks its workers, which inherit it
    try:
        context = multiprocessing.get_context("fork")
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
        try:
            results = pool.map(
                _run_task_shared, [call] * len(tasks), range(len(tasks)),
                [t.start for t in tasks], [t.stop for t in tasks],
            )  # fmt: skip
            traces = []
            for buf, task, done in zip(buffers, tasks, results, strict=True):
                offset = 0
                for ep, (n, meta) in zip(episodes[task.start : task.stop], done, strict=True):
                    traces.append(_trace_of(*_column_blocks(buf, offset, n), meta))
                    offset += _capacity(ep)
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        # The workers end after this returns: nothing of theirs is needed any more, and
        # waiting for them to exit (each unmaps a copy of this process's address space)
        # took 10-50 ms, as long as a few episodes. The next call waits for them before
        # it forks, so that no thread of this pool is running when it does.
        pool.shutdown(wait=False)
        _ENDING.append(pool)
        return traces
    finally:
        del _SHARED[call]
