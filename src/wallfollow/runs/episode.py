"""The one episode runner: ``run(episode) -> EpisodeResult``.

``run`` takes an ``Episode`` (``wallfollow.runs.spec.resolve_episode`` builds and checks
it) and simulates it on one of two paths that give the same trace bit for bit
(``tests/runs/test_compiled.py``):

* the compiled episode (``wallfollow.runs.compiled``) for the paper's ``dvw`` and the
  baselines (``runs.spec.COMPILED_CONTROLLERS``) when nothing needs the Python loop;
* the Python loop, ``wallfollow.sim.Simulation``, with the controller the registry
  builds, for everything else: another controller, faults, a per-step callback, the
  scans and commands kept for ``--record``, or a trace streamed to a sink (the soak).

Everything it takes and returns is plain, picklable data, and the module imports only
numpy at import time (the simulator and the controllers are imported inside ``run``),
so a process-pool worker can import it cheaply.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..errors import ConfigError
from .metrics import compute_metrics, json_safe
from .profiles import Profile
from .spec import COMPILED_CONTROLLERS, Episode

__all__ = ["ENGINES", "EpisodeResult", "ObservedController", "episode_metrics", "run"]

ENGINES = ("auto", "loop", "fast")

StepCallback = Callable[[int], None]


@dataclass(frozen=True, eq=False)
class EpisodeResult:
    """One finished episode.

    Attributes:
        trace: the simulation's per-step record (``wallfollow.sim.trace.Trace``).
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
        episode: the episode that ran.
    """

    trace: Any
    metrics: dict[str, Any]
    world: Any
    profile: Profile
    controller: str
    scans: tuple[Any, ...] = field(default=(), repr=False)
    commands: tuple[Any, ...] = field(default=(), repr=False)
    episode: Episode | None = field(default=None, repr=False)


class ObservedController:
    """Wraps a controller: calls ``on_step(k)`` before each step ``k`` and, with
    ``keep_io``, keeps the distinct scans it is given (the same object again when the
    lidar is slower than the control loop counts once) and every command it returns.
    Transparent otherwise: same commands, same state, same mode names."""

    def __init__(self, inner: Any, *, on_step: StepCallback | None = None, keep_io: bool = False) -> None:
        self.inner = inner
        self.on_step = on_step
        self.keep_io = keep_io
        self.scans: list[Any] = []
        self.commands: list[Any] = []
        self.steps = 0

    @property
    def mode_names(self) -> tuple[str, ...] | None:
        """The wrapped controller's declared mode names (``None`` if it declares none)."""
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


def episode_metrics(episode: Episode, trace: Any, *, controller: str, params: Any = None) -> dict[str, Any]:
    """``EpisodeResult.metrics`` of ``trace``: ``compute_metrics`` plus what was run, with
    ``controller`` as its name and ``params`` its parameters; strict-JSON values."""
    prof = episode.profile
    metrics = compute_metrics(trace)
    metrics.update(
        {
            "world": episode.world.name,
            "world_source": getattr(episode.world, "source", None),
            "controller": controller,
            "profile": prof.name,
            "seed": episode.seed,
            "side": episode.side,
            "start": [float(v) for v in episode.start],
            "d_wall_m": episode.d_wall_m,
            "duration_limit_s": episode.duration_s,
            "params": _params_dict(params),
            "faults": [repr(f) for f in episode.faults],
            "profile_settings": prof.to_dict(),
        }
    )
    return json_safe(metrics)


def make_episode_controller(episode: Episode) -> Any:
    """The controller of ``episode``, built by the registry from its checked values."""
    from ..control.registry import make_controller

    prof = episode.profile
    return make_controller(
        episode.controller,
        side=episode.side,
        v_max_mps=prof.v_max_mps,
        axle_m=float(prof.robot.axle_m),
        dvw_params=episode.dvw_params,
        strategies=episode.strategies,
        dt_s=prof.dt_s,
        w_max_radps=prof.w_max_radps,
    )


def uses_compiled_path(episode: Episode, *, on_step: Any = None, keep_io: bool = False, sink: Any = None) -> bool:
    """True when ``run`` with these arguments takes the compiled path (``engine="auto"``)."""
    return episode.compiles and on_step is None and not keep_io and sink is None


def run(
    episode: Episode,
    *,
    on_step: StepCallback | None = None,
    keep_io: bool = False,
    sink: Any = None,
    engine: str = "auto",
) -> EpisodeResult:
    """Simulate ``episode`` and compute its metrics.

    Args:
        episode: from ``resolve_episode``; it must name a controller.
        on_step: called with the step index before every control step (progress).
        keep_io: keep the scans the controller saw and its commands in
            ``EpisodeResult.scans`` / ``.commands`` (for ``--record``).
        sink: stream the trace to it (``Simulation.run``'s ``sink``, e.g. a
            ``TraceSink``); the returned trace then holds the last chunk only.
        engine: ``"loop"`` (the Python ``Simulation``), ``"fast"`` (the compiled
            episode; ``COMPILED_CONTROLLERS`` only, without faults, ``on_step``,
            ``keep_io`` or a sink)
            or ``"auto"`` (fast whenever it can be used).

    Raises:
        ConfigError: ``field="engine"`` for an unknown engine or ``"fast"`` where it
            cannot run, ``field="controller"`` for an episode without a controller.
    """
    if engine not in ENGINES:
        raise ConfigError(f"expected one of {', '.join(ENGINES)}, got {engine!r}", field="engine")
    if episode.controller is None:
        raise ConfigError("the episode names no controller to run", field="controller")
    can_fast = uses_compiled_path(episode, on_step=on_step, keep_io=keep_io, sink=sink)
    if engine == "fast" and not can_fast:
        raise ConfigError(
            f"the fast path runs {', '.join(COMPILED_CONTROLLERS)} only, without on_step, keep_io, a sink or faults",
            field="engine",
        )
    prof = episode.profile
    scans: tuple[Any, ...] = ()
    commands: tuple[Any, ...] = ()
    params = episode.dvw_params
    if can_fast and engine != "loop":
        from .compiled import run_compiled

        inner = make_episode_controller(episode)
        trace = run_compiled(episode, inner)
        params = getattr(inner, "params", None)
    else:
        from ..sim.lidar import Lidar
        from ..sim.simulation import Simulation

        inner = make_episode_controller(episode)
        params = getattr(inner, "params", None)
        controller = ObservedController(inner, on_step=on_step, keep_io=keep_io)
        sim = Simulation(
            episode.world,
            prof.robot,
            Lidar(prof.lidar),
            controller,
            dt_s=prof.dt_s,
            scan_period_s=prof.scan_period_s,
            rng=episode.rng(),
            start=episode.start,
            side=episode.side,
            d_wall_m=episode.d_wall_m,
            stop_at_lap=episode.stop_at_lap,
            stop_on_collision=episode.stop_on_collision,
            faults=episode.faults,
        )
        trace = sim.run(episode.duration_s, sink=sink)
        scans = tuple(controller.scans)
        commands = tuple(controller.commands)

    return EpisodeResult(
        trace=trace,
        metrics=episode_metrics(episode, trace, controller=episode.controller, params=params),
        world=episode.world,
        profile=prof,
        controller=episode.controller,
        scans=scans,
        commands=commands,
        episode=episode,
    )
