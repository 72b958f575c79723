"""Run one benchmark episode in a worker and return a plain, picklable record.

``run_spec`` is what every executor ships to its workers. It never raises for a bad
episode: a world that does not load, a controller that raises, a simulator error all
become a failure record carrying the spec (world, controller, profile, seed) and the
error text, so one broken episode cannot take the rest of the benchmark down.
"""

from __future__ import annotations

import dataclasses
import functools
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import WallfollowError
from .grid import EpisodeSpec

__all__ = [
    "BENCH_RANGE_NOISE_SIGMA_M",
    "EpisodeFunction",
    "EpisodeOutcome",
    "EpisodeRecord",
    "bench_noise_sigma_m",
    "bench_profile",
    "bench_world",
    "episode_outcome",
    "resolve_spec",
    "error_line",
    "run_episode_spec",
    "run_spec",
    "run_spec_with",
    "warm_up",
    "warmed_up",
]

#: Gaussian range noise (metres, 1 sigma) the bench gives a profile whose lidar has
#: none, so that seeds give different episodes. 1 cm is the accuracy class of a
#: short-range indoor scanner like the paper's simulated one (5 m, 1 degree): e.g. the
#: Hokuyo URG-04LX datasheet states +-10 mm up to 1 m and 1 % of the distance beyond.
BENCH_RANGE_NOISE_SIGMA_M = 0.01


@dataclass(frozen=True)
class EpisodeOutcome:
    """What an episode function returns to the engine.

    Attributes:
        metrics: the episode's metrics dict (``wallfollow.runs.metrics`` keys).
        steps: number of simulated control steps, counted from the trace.
        sim_path: ``"fast"`` for the compiled episode path, ``"plain"`` for the
            Python ``Simulation`` loop.
    """

    metrics: Mapping[str, Any]
    steps: int
    sim_path: str


EpisodeFunction = Callable[[EpisodeSpec], EpisodeOutcome]


@dataclass(frozen=True)
class EpisodeRecord:
    """The result of one spec, successful or not.

    Attributes:
        spec: the episode that ran.
        metrics: its metrics dict, or ``None`` when it failed.
        error: ``None``, or one line ``"<ExceptionType>: <message>"`` when it failed.
        traceback: the full traceback text of a failure (``None`` otherwise); the
            report writes it to ``failures.txt``.
        steps: simulated control steps (0 for a failure).
        sim_path: ``"fast"``, ``"plain"``, or ``""`` for a failure.
        elapsed_s: wall-clock seconds the worker spent on it (timing only; it is not
            written to ``results.csv``, which must not depend on the machine).
    """

    spec: EpisodeSpec
    metrics: Mapping[str, Any] | None
    error: str | None = None
    traceback: str | None = field(default=None, repr=False)
    steps: int = 0
    sim_path: str = ""
    elapsed_s: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the episode ran to its end (collisions still count as ran)."""
        return self.error is None

    @classmethod
    def failure(cls, spec: EpisodeSpec, exc: BaseException, elapsed_s: float = 0.0) -> EpisodeRecord:
        """A failure record for ``spec`` from the exception that ended it."""
        return cls(
            spec=spec,
            metrics=None,
            error=error_line(exc),
            traceback="".join(traceback.format_exception(type(exc), exc, exc.__traceback__)),
            elapsed_s=elapsed_s,
        )


def error_line(exc: BaseException) -> str:
    """One line naming the error: our own errors as their message, others with type."""
    text = " ".join(str(exc).split()) or repr(exc)
    if isinstance(exc, WallfollowError):
        return text
    return f"{type(exc).__name__}: {text}"


def run_spec_with(episode_fn: EpisodeFunction, spec: EpisodeSpec) -> EpisodeRecord:
    """Run ``spec`` through ``episode_fn`` and wrap the outcome or the failure."""
    t0 = time.perf_counter()
    try:
        outcome = episode_fn(spec)
    except Exception as exc:  # noqa: BLE001 - a failed episode must not kill the benchmark
        return EpisodeRecord.failure(spec, exc, time.perf_counter() - t0)
    return EpisodeRecord(
        spec=spec,
        metrics=dict(outcome.metrics),
        steps=int(outcome.steps),
        sim_path=outcome.sim_path,
        elapsed_s=time.perf_counter() - t0,
    )


def bench_noise_sigma_m(spec: EpisodeSpec) -> float:
    """The lidar range noise (metres, 1 sigma) of ``spec``'s episode.

    ``spec.range_noise_sigma_m`` when set; otherwise the lidar's own noise (the spec's
    lidar, else the profile's), or
    ``BENCH_RANGE_NOISE_SIGMA_M`` for a noiseless profile (e.g. ``paper-sim``), so that
    seeds give different episodes.
    """
    if spec.range_noise_sigma_m is not None:
        return float(spec.range_noise_sigma_m)
    own = float(bench_profile(spec).lidar.noise_sigma_m)
    return own if own > 0.0 else BENCH_RANGE_NOISE_SIGMA_M


def bench_profile(spec: EpisodeSpec) -> Any:
    """``spec``'s profile, with the spec's lidar (``--lidar``) in place of its own."""
    from ..runs.profiles import get_profile, with_lidar

    profile = get_profile(spec.profile)
    if not spec.lidar_items:
        return profile
    from ..sim.lidar import LidarParams

    return with_lidar(profile, LidarParams(**dict(spec.lidar_items)), spec.lidar)


@functools.lru_cache(maxsize=32)
def bench_world(name_or_path: str) -> Any:
    """The world, loaded once per worker process.

    Parsing a world's YAML took about half of a compiled DVW episode's time in the bench
    (9 of 18 ms on scene 1). A ``World`` is immutable, so the episodes of one worker can
    share it; a file edited while the benchmark runs is not seen again.
    """
    from ..sim.world_loader import load_world

    return load_world(name_or_path)


def resolve_spec(spec: EpisodeSpec, **extra: Any) -> Any:
    """The ``Episode`` of ``spec`` (``resolve_episode`` with the bench's world cache, the
    spec's start, lidar and range noise); ``extra`` goes to the resolver (params,
    strategies, faults)."""
    from ..runs.spec import resolve_episode

    return resolve_episode(
        bench_world(spec.world),
        spec.controller,
        bench_profile(spec),
        seed=spec.seed,
        duration_s=spec.duration_s,
        start=spec.start,
        range_noise_sigma_m=bench_noise_sigma_m(spec),
        range_noise_set_by="bench",
        **extra,
    )


def episode_outcome(result: Any, **extra_metrics: Any) -> EpisodeOutcome:
    """An ``EpisodeOutcome`` of a finished ``EpisodeResult``: its metrics plus the range
    noise it ran with and ``extra_metrics``."""
    metrics = dict(result.metrics)
    metrics["range_noise_sigma_m"] = float(result.profile.lidar.noise_sigma_m)
    metrics.update(extra_metrics)
    trace = result.trace
    return EpisodeOutcome(metrics=metrics, steps=int(len(trace.t_s)), sim_path=str(trace.sim_path))


def run_episode_spec(spec: EpisodeSpec) -> EpisodeOutcome:
    """Run one episode for real; raises whatever the episode raises.

    The runner takes the compiled episode path for DVW and the baselines
    (``runs.spec.COMPILED_CONTROLLERS``) and the Python ``Simulation`` loop for
    ``dvw-plus``; both paths give the same trace, so the choice changes the speed, never
    the numbers. The trace says which path ran (``sim_path``).
    """
    from ..runs.episode import run

    return episode_outcome(run(resolve_spec(spec)))


#: The (episode function, controller) pairs ``warm_up`` has run in this process.
_WARMED: set[tuple[Callable[[Any], Any], str]] = set()


def warm_up(specs: Sequence[Any], episode_fn: Callable[[Any], Any] | None = None) -> None:
    """Run one control step of each distinct controller in ``specs`` here, now, unless
    this process has run it before (for the same ``episode_fn``).

    ``specs`` are ``EpisodeSpec``s, or any frozen dataclasses with ``controller``,
    ``profile``, ``range_noise_sigma_m`` and ``duration_s`` fields when ``episode_fn``
    (default ``run_episode_spec``) runs them.

    This compiles the numba code the episodes use (the compiled episode of each
    controller kind, the ray caster) once in this process and writes numba's on-disk cache, before the workers
    start: forked pool workers inherit the compiled code, spawned ones (Dask) load it
    from the cache, instead of every worker compiling the same functions at once. A
    second call for the same controllers costs nothing: the code stays loaded, and a
    warm-up episode costs the parent as much as a short real one (tens of ms for the
    Python loop), on every sweep of a study or a repeated benchmark.
    Errors are ignored here; the real episode reports them.
    """
    fn = episode_fn or run_episode_spec
    for spec in specs:
        if (fn, spec.controller) in _WARMED:
            continue
        _WARMED.add((fn, spec.controller))
        try:
            from ..runs.profiles import get_profile

            step_s = get_profile(spec.profile).dt_s
            fn(dataclasses.replace(spec, duration_s=step_s))
        except Exception:  # noqa: BLE001 - the episode itself will report it
            pass


def warmed_up() -> int:
    """How many (episode function, controller) pairs ``warm_up`` has run in this process:
    a pool forked at a lower count lacks the code of the later ones."""
    return len(_WARMED)


def run_spec(spec: EpisodeSpec) -> EpisodeRecord:
    """Run one benchmark episode (the function every executor sends to its workers)."""
    return run_spec_with(run_episode_spec, spec)
