"""Run one episode from names: a world, a controller, a profile and a seed.

``run_episode`` is what ``wallfollow run`` and the benchmark's workers call. It builds
the world, the lidar, the robot and the controller, runs the simulation and returns the
trace with its metrics. Everything it takes and returns is plain, picklable data, and
the module imports only numpy at import time (the simulator and the controllers are
imported inside the function), so a process-pool worker can import it cheaply.

Resolution rules (also in ``docs/reproduction.md``):

* **side**: the ``side`` argument, else the side in a ``params`` mapping, else the
  world's default side, else ``"right"``. A ``DVWParams`` object must agree with an
  explicit ``side``.
* **start**: the ``start`` argument, else the world's start pose.
* **DVW parameters**: the paper's defaults, then the profile's (``v_max_mps``, the
  robot's axle, the side, any overrides), then the caller's ``params`` mapping (e.g. a
  ``--params`` YAML); a ``DVWParams`` object is used as it is. This holds for ``dvw``
  and ``dvw-plus``; the baselines take no ``params`` (passing some is an error rather
  than being silently ignored).
* **randomness**: one ``np.random.default_rng(seed)`` drives the lidar noise, the
  dropouts and the wheel slip; same inputs and seed, same trace, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from .metrics import compute_metrics, json_safe
from .profiles import Profile, get_profile

__all__ = ["DEFAULT_DURATION_S", "DVW_PARAMS_CONTROLLERS", "ENGINES", "EpisodeResult", "ObservedController", "read_params_file", "run_episode"]

#: Default episode length limit, seconds: a lap of scene 1 at the robot profile's
#: ~0.3 m/s mean speed takes about 250 s; a completed lap ends the episode earlier.
DEFAULT_DURATION_S = 400.0

#: The wall distance the true-wall error is measured against for a controller whose
#: parameters do not say (the paper's d_w).
DEFAULT_D_WALL_M = 0.8
ENGINES = ("auto", "loop", "fast")
#: The controllers built from ``DVWParams`` (and so the ones ``params`` applies to). The
#: compiled fast path runs the paper's ``dvw`` only.
DVW_PARAMS_CONTROLLERS = ("dvw", "dvw-plus")

StepCallback = Callable[[int], None]


@dataclass(frozen=True, eq=False)
class EpisodeResult:
    """One finished episode.

    Attributes:
        trace: the simulation's per-step record (``wallfollow.sim.simulation.Trace``).
        metrics: ``compute_metrics(trace)`` plus what was run: ``world``,
            ``world_source``, ``controller``, ``profile``, ``seed``, ``side``,
            ``start`` (``[x_m, y_m, yaw_rad]``), ``duration_limit_s``, ``params`` (the
            controller's parameters as a dict, or ``None``) and ``profile_settings``;
            strict-JSON values (``None`` for undefined numbers).
        world: the world that was simulated.
        profile: the profile used.
        controller: the controller's registry name.
        scans: the distinct scans the controller received, in order, and
        commands: the command of every step (both only when ``keep_io=True``; empty
            otherwise), for ``--record``.
    """

    trace: Any
    metrics: dict[str, Any]
    world: Any
    profile: Profile
    controller: str
    scans: tuple[Any, ...] = field(default=(), repr=False)
    commands: tuple[Any, ...] = field(default=(), repr=False)


class ObservedController:
    """Wraps a controller: calls ``on_step(k)`` before each step ``k`` and, with
    ``keep_io``, keeps the distinct scans it is given (the same object again when the
    lidar is slower than the control loop counts once) and every command it returns.
    Transparent otherwise: same commands, same state."""

    def __init__(self, inner: Any, *, on_step: StepCallback | None = None, keep_io: bool = False) -> None:
        self.inner = inner
        self.on_step = on_step
        self.keep_io = keep_io
        self.scans: list[Any] = []
        self.commands: list[Any] = []
        self.steps = 0

    @property
    def mode_names(self) -> Any:
        """The wrapped controller's ``mode_names`` (None when it declares none)."""
        return getattr(self.inner, "mode_names", None)

    def reset(self) -> None:
        self.inner.reset()
        self.scans.clear()
        self.commands.clear()
        self.steps = 0

    def compute_command(self, scan: Any) -> Any:
        if self.on_step is not None:
            self.on_step(self.steps)
        self.steps += 1
        command = self.inner.compute_command(scan)
        if self.keep_io:
            if not self.scans or self.scans[-1] is not scan:
                self.scans.append(scan)
            self.commands.append(command)
        return command


def _resolve_side(side: str | None, params: Any, world: Any) -> str:
    from ..control.dvw import DVWParams

    if isinstance(params, Mapping) and side is None and params.get("side") is not None:
        side = params["side"]
    if isinstance(params, DVWParams):
        if side is not None and side != params.side:
            raise ConfigError(f"side {side!r} disagrees with the params' side {params.side!r}", field="side")
        side = params.side
    if side is None:
        side = getattr(world, "side", None) or "right"
    if side not in ("right", "left"):
        raise ConfigError(f"must be 'right' or 'left', got {side!r}", field="side")
    return str(side)


def _params_dict(params: Any) -> dict[str, Any] | None:
    """A controller's parameters as plain data, for ``metrics.json``."""
    if params is None:
        return None
    if hasattr(params, "to_dict"):
        return dict(params.to_dict())
    import dataclasses

    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        return dataclasses.asdict(params)
    return None


def read_params_file(path: str | Path) -> dict[str, Any]:
    """The mapping in a ``--params`` YAML file (keys are checked by ``DVWParams``).

    Raises:
        ConfigError: ``source`` = the file, when it is missing, not YAML, empty or not a
            mapping.
    """
    from ..sim.yaml_fields import read_yaml

    data = read_yaml(path)
    if not isinstance(data, Mapping):
        raise ConfigError(f"expected a mapping of DVWParams keys, got {type(data).__name__}", source=str(path))
    return dict(data)


def run_episode(
    world: Any,
    controller_name: str,
    profile: str | Profile,
    *,
    seed: int,
    duration_s: float = DEFAULT_DURATION_S,
    side: str | None = None,
    start: Any = None,
    params: Any = None,
    params_source: str | None = None,
    unknown_is_free: bool = False,
    on_step: StepCallback | None = None,
    keep_io: bool = False,
    engine: str = "auto",
    faults: Any = (),
) -> EpisodeResult:
    """Simulate one episode and compute its metrics.

    Args:
        world: a ``World``, a built-in world name or a path to a world / map_server YAML.
        controller_name: a ``wallfollow.control.registry.CONTROLLERS`` name.
        profile: a ``Profile`` or a built-in profile name (``paper-sim``,
            ``paper-robot``).
        seed: seeds the one ``np.random.Generator`` of the run (int >= 0).
        duration_s: the episode's time limit, seconds (> 0); a collision or a
            completed lap ends it earlier.
        side: ``"right"`` / ``"left"``; see the module docstring for the default.
        start: ``(x_m, y_m, yaw_rad)``, default the world's start pose.
        params: ``dvw`` and ``dvw-plus`` only: a ``DVWParams``, or a mapping of ``DVWParams`` keys
            applied on top of the profile (``params_source`` names its file in errors),
            or the path of a YAML file holding such a mapping.
        unknown_is_free: for map_server maps given by path: unknown cells are free.
        on_step: called with the step index before every control step (progress).
        keep_io: keep the scans the controller saw and its commands in
            ``EpisodeResult.scans`` / ``.commands`` (for ``--record``).
        engine: ``"loop"`` (the Python ``Simulation``), ``"fast"`` (the compiled
            episode, ``dvw`` only, no ``on_step``/``keep_io``) or ``"auto"`` (fast
            when it can be used). Both give the same trace (``tests/sim/test_fast.py``).
        faults: ``wallfollow.sim.faults.Fault`` objects for the ``Simulation``; the
            fast path has no fault hooks, so ``"auto"`` runs the loop when there are
            any (and ``"fast"`` is refused).

    Raises:
        ConfigError: naming the field for a bad world, controller, profile, side,
            start pose (in or touching a wall), seed, duration or params.
    """
    from ..control.dvw import DVWParams
    from ..control.registry import make_controller
    from ..sim.lidar import Lidar
    from ..sim.pose import as_pose
    from ..sim.simulation import Simulation
    from ..sim.world import World
    from ..sim.world_loader import load_world

    prof = get_profile(profile)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"must be an integer >= 0, got {seed!r}", field="seed")
    if isinstance(duration_s, bool) or not isinstance(duration_s, (int, float)) or not (
        math.isfinite(duration_s) and duration_s > 0
    ):
        raise ConfigError(f"must be a finite number > 0, got {duration_s!r}", field="duration_s")
    if start is not None:
        try:
            start = as_pose(start)
        except ValueError as exc:
            raise ConfigError(str(exc), field="start") from None
    if not isinstance(world, World):
        world = load_world(str(world) if isinstance(world, Path) else world, unknown_is_free=unknown_is_free, start=start)
    if start is None:
        start = world.start
    if start is None:
        raise ConfigError(f"world {world.name!r} has no start pose; give one (--start X,Y,YAW)", field="start")

    if isinstance(params, (str, Path)):
        params, params_source = read_params_file(params), str(params)
    run_side = _resolve_side(side, params, world)
    dvw_params = None
    if controller_name in DVW_PARAMS_CONTROLLERS:
        if isinstance(params, DVWParams):
            dvw_params = params
        elif params is None or isinstance(params, Mapping):
            user = {k: v for k, v in (params or {}).items() if k != "side"}
            dvw_params = prof.dvw_params(run_side, user, source=params_source)
        else:
            raise ConfigError(f"expected DVWParams or a mapping, got {type(params).__name__}", field="params")
    elif params is not None:
        raise ConfigError(
            f"controller {controller_name!r} takes no params (only {' and '.join(DVW_PARAMS_CONTROLLERS)} read DVWParams)",
            source=params_source,
            field="params",
        )
    if engine not in ENGINES:
        raise ConfigError(f"expected one of {', '.join(ENGINES)}, got {engine!r}", field="engine")
    from ..sim.faults import check_faults

    faults = check_faults(faults)
    can_fast = controller_name == "dvw" and on_step is None and not keep_io and not faults
    if engine == "fast" and not can_fast:
        raise ConfigError("the fast path runs dvw only, without on_step, keep_io or faults", field="engine")
    rng = np.random.default_rng(int(seed))
    scans: tuple[Any, ...] = ()
    commands: tuple[Any, ...] = ()
    if can_fast and engine != "loop":
        from .compiled import run_fast

        ctrl_params: Any = dvw_params
        d_wall_m = float(dvw_params.d_wall_m)
        trace = run_fast(
            world,
            prof.robot,
            prof.lidar,
            dvw_params,
            duration_s=float(duration_s),
            seed=rng,
            dt_s=prof.dt_s,
            scan_period_s=prof.scan_period_s,
            start=start,
            side=run_side,
            d_wall_m=d_wall_m,
        )
    else:
        inner = make_controller(
            controller_name,
            side=run_side,
            v_max_mps=prof.v_max_mps,
            axle_m=float(prof.robot.axle_m),
            dvw_params=dvw_params,
            dt_s=prof.dt_s,
        )
        controller = ObservedController(inner, on_step=on_step, keep_io=keep_io)
        ctrl_params = getattr(inner, "params", None)
        d_wall_m = float(getattr(ctrl_params, "d_wall_m", DEFAULT_D_WALL_M))
        sim = Simulation(
            world,
            prof.robot,
            Lidar(prof.lidar),
            controller,
            dt_s=prof.dt_s,
            scan_period_s=prof.scan_period_s,
            rng=rng,
            start=start,
            side=run_side,
            d_wall_m=d_wall_m,
            faults=faults,
        )
        trace = sim.run(float(duration_s))
        scans = tuple(controller.scans)
        commands = tuple(controller.commands)

    metrics = compute_metrics(trace)
    metrics.update(
        {
            "world": world.name,
            "world_source": getattr(world, "source", None),
            "controller": controller_name,
            "profile": prof.name,
            "seed": int(seed),
            "side": run_side,
            "start": [float(v) for v in start],
            "d_wall_m": d_wall_m,
            "duration_limit_s": float(duration_s),
            "params": _params_dict(ctrl_params),
            "faults": [repr(f) for f in faults],
            "profile_settings": prof.to_dict(),
        }
    )
    return EpisodeResult(
        trace=trace,
        metrics=json_safe(metrics),
        world=world,
        profile=prof,
        controller=controller_name,
        scans=scans,
        commands=commands,
    )
