"""What one episode is: a frozen ``Episode``, built and checked once by ``resolve_episode``.

Every front end (``wallfollow run``, the benchmark, the stress sweeps, tuning, the
soak, the Gymnasium environment) describes its episode with ``resolve_episode`` and
hands the result to the one runner, ``wallfollow.runs.episode.run``. The resolver is
the edge: it loads the world, checks every value the user gave and names the field of
anything wrong. An ``Episode`` holds only checked values (a ``World``, a free ``Pose``,
``"right"``/``"left"``, a ``Profile`` with the episode's range noise in its lidar,
``DVWParams``, ``Strategies``, ``Fault`` objects, plain numbers), so the runner and
everything below it take them as they are.

Resolution rules (also in ``docs/reproduction.md``):

* **side**: the ``side`` argument, else the ``side`` key of a ``params`` mapping, else
  the world's default side, else ``"right"``. A ``DVWParams`` object must agree with an
  explicit ``side``.
* **start**: the ``start`` argument, else the world's start pose; it must be free (not
  in a wall, not closer to one than the robot's body radius).
* **controller parameters**: ``dvw`` and ``dvw-plus`` read ``DVWParams``: the paper's
  defaults, then the profile's (``v_max_mps``, the robot's axle, the side, any
  overrides), then the caller's ``params`` mapping (e.g. a ``--params`` YAML); a
  ``DVWParams`` object is used as it is. ``dvw-plus`` also reads ``strategies`` (default
  its preset), given as an argument or as the ``strategies`` key of the ``params``
  mapping (one file then holds a whole tuned ``dvw-plus``, as ``wallfollow tune``
  writes it). The baselines take neither (giving some is an error rather than being
  silently ignored).
* **range noise**: ``range_noise_sigma_m`` replaces the profile lidar's Gaussian range
  noise (``None`` keeps the profile's).
* **randomness**: one ``np.random.default_rng(seed)`` drives the lidar noise, the
  dropouts, the wheel slip and the faults; same episode, same trace, bit for bit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._checks import positive_number, real_number
from ..errors import ConfigError
from ..side import check_side
from .profiles import Profile, get_profile

__all__ = [
    "COMPILED_CONTROLLERS",
    "DEFAULT_DURATION_S",
    "DEFAULT_D_WALL_M",
    "DVW_PARAMS_CONTROLLERS",
    "MAX_EPISODE_STEPS",
    "Episode",
    "read_params_file",
    "resolve_episode",
]

#: Default episode length limit, seconds: a lap of scene 1 at the robot profile's
#: ~0.3 m/s mean speed takes about 250 s; a completed lap ends the episode earlier.
DEFAULT_DURATION_S = 400.0

#: The wall distance the true-wall error is measured against for a controller whose
#: parameters do not say (the paper's d_w).
DEFAULT_D_WALL_M = 0.8

#: The most control steps one episode may run: 10^6 steps (27.8 hours at the profiles'
#: 0.1 s), so a duration typo cannot ask for terabytes of trace.
MAX_EPISODE_STEPS = 1_000_000

#: The controllers built from ``DVWParams`` (and so the ones ``params`` applies to).
DVW_PARAMS_CONTROLLERS = ("dvw", "dvw-plus")
#: The controllers that compose ``Strategies`` (and so the ones ``strategies`` applies to).
STRATEGY_CONTROLLERS = ("dvw-plus",)
#: The controllers the compiled episode path runs (``wallfollow.runs.compiled``).
COMPILED_CONTROLLERS = ("dvw", "two-beam-pd", "fuzzy", "switching", "fsm")


@dataclass(frozen=True, eq=False)
class Episode:
    """One episode, every value checked (build it with ``resolve_episode``).

    Attributes:
        world: the ``World`` to simulate.
        start: the free start pose.
        side: the followed side, ``"right"`` or ``"left"``.
        profile: the run profile, with this episode's lidar range noise.
        controller: a registered controller name, or ``None`` when the caller drives
            the robot itself (the Gymnasium environment).
        dvw_params: the ``DVWParams`` of ``dvw`` / ``dvw-plus``, else ``None``.
        strategies: the ``Strategies`` of ``dvw-plus``, else ``None``.
        faults: ``wallfollow.sim.faults.Fault`` objects, in hook order.
        seed: seeds the episode's one generator.
        duration_s: the time limit, seconds (at least one control step).
        stop_at_lap: the first completed lap ends the episode.
        stop_on_collision: the first contact ends the episode.
    """

    world: Any
    start: Any
    side: str
    profile: Profile
    controller: str | None
    dvw_params: Any
    strategies: Any
    faults: tuple[Any, ...]
    seed: int
    duration_s: float
    stop_at_lap: bool
    stop_on_collision: bool

    @property
    def d_wall_m(self) -> float:
        """The wall distance the errors are measured against, metres: the controller's
        ``d_wall_m`` where it reads ``DVWParams``, else the paper's ``d_w``."""
        return float(self.dvw_params.d_wall_m) if self.dvw_params is not None else DEFAULT_D_WALL_M

    @property
    def compiles(self) -> bool:
        """True when the compiled episode path can run this episode: the paper's
        ``dvw`` or a baseline (``COMPILED_CONTROLLERS``), without faults (the compiled
        path has no fault hooks)."""
        return self.controller in COMPILED_CONTROLLERS and not self.faults

    def rng(self) -> np.random.Generator:
        """A fresh generator for this episode (``np.random.default_rng(seed)``)."""
        return np.random.default_rng(self.seed)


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


def _seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"must be an integer >= 0, got {seed!r}", field="seed")
    return int(seed)


def _duration(duration_s: Any, dt_s: float) -> float:
    value = positive_number(duration_s, "duration_s")
    from ..sim.stepper import num_steps

    if num_steps(value, dt_s) < 1:
        raise ConfigError(f"must be at least one control step ({dt_s} s), got {duration_s!r}", field="duration_s")
    if value / dt_s > MAX_EPISODE_STEPS:
        raise ConfigError(
            f"must be at most {MAX_EPISODE_STEPS} control steps ({MAX_EPISODE_STEPS * dt_s:g} s), got {value:g}",
            field="duration_s",
        )
    return value


def _check_wall_reach(dvw_params: Any, profile: Profile, params_source: str | None) -> None:
    """The wall distance must lie inside what the controller can fit a wall from: below
    ``fit_range_m`` and the lidar's ``range_max_m`` (else no wall beam ever counts at the
    distance the controller steers to, and it drives on without a wall)."""
    if dvw_params is None:
        return
    reach = min(float(dvw_params.fit_range_m), float(profile.lidar.range_max_m))
    if not dvw_params.d_wall_m < reach:
        raise ConfigError(
            f"must be below min(fit_range_m, the lidar's range_max_m) = {reach:g} m, got {dvw_params.d_wall_m:g}",
            source=params_source,
            field="d_wall_m",
        )


def _with_noise(profile: Profile, sigma: Any, set_by: str) -> Profile:
    if sigma is None:
        return profile
    value = real_number(sigma, "range_noise_sigma_m")
    if value < 0.0:
        raise ConfigError(f"must be a finite number >= 0, got {sigma!r}", field="range_noise_sigma_m")
    if value == float(profile.lidar.noise_sigma_m):
        return profile
    lidar = dataclasses.replace(profile.lidar, noise_sigma_m=value)
    note = f" ({set_by})" if set_by else ""
    return dataclasses.replace(profile, lidar=lidar, description=f"{profile.description}; range noise sigma {value:g} m{note}")


def _side(side: Any, params: Any, world: Any) -> str:
    from ..control.dvw import DVWParams
    from ..sim.simulation import resolve_side

    if side is not None:
        check_side(side)
    if isinstance(params, Mapping) and side is None and params.get("side") is not None:
        side = check_side(params["side"], field="params.side")
    if isinstance(params, DVWParams):
        if side is not None and side != params.side:
            raise ConfigError(f"side {side!r} disagrees with the params' side {params.side!r}", field="side")
        side = params.side
    return resolve_side(side, world)


def _check_controller(name: Any, params: Any, strategies: Any) -> str | None:
    """The controller name, once it is known to take what is given."""
    from ..control.registry import CONTROLLERS

    if name is None:
        if params is not None or strategies is not None:
            raise ConfigError("params and strategies need a controller", field="controller")
        return None
    if not isinstance(name, str) or name not in CONTROLLERS:
        raise ConfigError(f"unknown controller {name!r}; valid names: {', '.join(CONTROLLERS)}", field="controller")
    if params is not None and name not in DVW_PARAMS_CONTROLLERS:
        raise ConfigError(
            f"controller {name!r} takes no params (only {' and '.join(DVW_PARAMS_CONTROLLERS)} read DVWParams)",
            field="params",
        )
    if strategies is not None and name not in STRATEGY_CONTROLLERS:
        raise ConfigError(
            f"controller {name!r} composes no strategies (only {' and '.join(STRATEGY_CONTROLLERS)} does)",
            field="strategies",
        )
    return name


def _dvw_params(name: str | None, profile: Profile, side: str, params: Any, params_source: str | None) -> Any:
    from ..control.dvw import DVWParams

    if name not in DVW_PARAMS_CONTROLLERS:
        return None
    if isinstance(params, DVWParams):
        return params
    if params is None or isinstance(params, Mapping):
        user = {k: v for k, v in (params or {}).items() if k != "side"}
        return profile.dvw_params(side, user, source=params_source)
    raise ConfigError(f"expected DVWParams or a mapping, got {type(params).__name__}", field="params")


def _strategies(name: str | None, strategies: Any, params_source: str | None = None) -> Any:
    """The episode's ``Strategies``; ``params_source`` names the params file they came
    from, whose errors then name the field as it is spelt there (``strategies.POINT...``)."""
    if name not in STRATEGY_CONTROLLERS:
        return None
    from ..control.strategies import DVW_PLUS, Strategies

    if strategies is None:
        return DVW_PLUS
    if isinstance(strategies, Strategies):
        return strategies
    if isinstance(strategies, Mapping):
        if params_source is None:
            return Strategies.from_dict(strategies, source="strategies")
        # A params file names the points it changes; the others stay dvw-plus's.
        layered = {**DVW_PLUS.to_dict(), **strategies}
        try:
            return Strategies.from_dict(layered, source=params_source)
        except ConfigError as err:
            field = "strategies" if err.field is None else f"strategies.{err.field}"
            raise ConfigError(err.message, source=params_source, field=field) from None
    raise ConfigError(f"expected Strategies or a mapping, got {type(strategies).__name__}", field="strategies")


def _split_strategies(
    name: str | None, params: Any, strategies: Any, params_source: str | None
) -> tuple[Any, Any, str | None]:
    """``(params, strategies, the params file they came from)`` with a ``strategies``
    key of a ``params`` mapping moved out into the strategies."""
    if not isinstance(params, Mapping) or "strategies" not in params:
        return params, strategies, None
    if name not in STRATEGY_CONTROLLERS:
        raise ConfigError(
            f"controller {name!r} composes no strategies (only {' and '.join(STRATEGY_CONTROLLERS)} does)",
            source=params_source, field="strategies",
        )  # fmt: skip
    if strategies is not None:
        raise ConfigError("strategies are given twice: in the params and as an argument", source=params_source, field="strategies")
    chosen = params["strategies"]
    if not isinstance(chosen, Mapping):
        raise ConfigError(
            f"expected a mapping of strategy points, got {type(chosen).__name__}", source=params_source, field="strategies"
        )
    rest = {k: v for k, v in params.items() if k != "strategies"}
    return rest, chosen, params_source or "params"


def resolve_episode(
    world: Any,
    controller: str | None,
    profile: str | Profile,
    *,
    seed: int = 0,
    duration_s: float = DEFAULT_DURATION_S,
    side: str | None = None,
    start: Any = None,
    params: Any = None,
    params_source: str | None = None,
    strategies: Any = None,
    range_noise_sigma_m: float | None = None,
    range_noise_set_by: str = "",
    faults: Any = (),
    unknown_is_free: bool = False,
    stop_at_lap: bool = True,
    stop_on_collision: bool = True,
) -> Episode:
    """Check everything about one episode and describe it (see the module docstring).

    Args:
        world: a ``World``, a built-in world name or a path to a world / map_server YAML.
        controller: a ``wallfollow.control.registry.CONTROLLERS`` name, or ``None``
            when the caller drives the robot.
        profile: a ``Profile`` or a built-in profile name.
        seed: seeds the episode's one ``np.random.Generator`` (int >= 0).
        duration_s: the time limit, seconds (at least one control step, at most
            ``MAX_EPISODE_STEPS``); a collision or a completed lap ends the episode earlier.
        side: ``"right"`` / ``"left"``.
        start: ``(x_m, y_m, yaw_rad)``, default the world's start pose.
        params: ``dvw`` / ``dvw-plus``: a ``DVWParams``, a mapping of ``DVWParams``
            keys applied on top of the profile (``params_source`` names its file in
            errors), or the path of a YAML file holding such a mapping; its
            ``d_wall_m`` must lie below ``fit_range_m`` and the lidar's range. For
            ``dvw-plus`` the mapping may hold ``strategies`` (the mapping form below);
            each point given there replaces that point of the ``dvw-plus`` preset.
        strategies: ``dvw-plus``: a ``Strategies`` or its mapping form
            (``Strategies.from_dict``).
        range_noise_sigma_m: the lidar's Gaussian range noise, metres (>= 0), in place
            of the profile's; ``None`` keeps it.
        range_noise_set_by: who chose that noise (``"bench"``), named in brackets in
            the profile's description so a result says where its noise came from.
        faults: ``wallfollow.sim.faults.Fault`` objects.
        unknown_is_free: map_server maps given by path: unknown cells are free.
        stop_at_lap, stop_on_collision: what ends the episode early.

    Raises:
        ConfigError: naming the field for a bad world, controller, profile, side, start
            pose, seed, duration, noise, params, strategies or fault.
    """
    from ..sim.faults import check_faults
    from ..sim.pose import as_pose
    from ..sim.simulation import validate_start, world_arrays
    from ..sim.world import World
    from ..sim.world_loader import load_world

    prof = _with_noise(get_profile(profile), range_noise_sigma_m, range_noise_set_by)
    run_seed = _seed(seed)
    duration = _duration(duration_s, prof.dt_s)
    name = _check_controller(controller, params, strategies)
    if start is not None:
        try:
            start = as_pose(start)
        except ValueError as exc:
            raise ConfigError(str(exc), field="start") from None
    if isinstance(params, (str, Path)):
        params, params_source = read_params_file(params), str(params)
    params, strategies, strategies_file = _split_strategies(name, params, strategies, params_source)
    if not isinstance(world, World):
        world = load_world(str(world) if isinstance(world, Path) else world, unknown_is_free=unknown_is_free, start=start)
    run_side = _side(side, params, world)
    dvw_params = _dvw_params(name, prof, run_side, params, params_source)
    _check_wall_reach(dvw_params, prof, params_source)
    chosen = _strategies(name, strategies, strategies_file)
    if start is None and world.start is None:
        raise ConfigError(f"world {world.name!r} has no start pose; give one", field="start")
    segments, circles = world_arrays(world)
    pose = validate_start(world, start, prof.robot.body_radius_m, segments, circles)
    return Episode(
        world=world,
        start=pose,
        side=run_side,
        profile=prof,
        controller=name,
        dvw_params=dvw_params,
        strategies=chosen,
        faults=check_faults(faults),
        seed=run_seed,
        duration_s=duration,
        stop_at_lap=bool(stop_at_lap),
        stop_on_collision=bool(stop_on_collision),
    )
