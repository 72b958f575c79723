"""One tuning episode as plain data, its runner, and the objective over a trial.

A trial evaluates one set of DVW parameters on every (world, seed) of the tuning set.
Its episodes are ``TrialSpec`` records, an ``EpisodeSpec`` (``wallfollow.bench``) that
also carries the parameters and the strategies, so they run on the bench's executors
(process pool or Dask) through ``run_trial_spec``, a module-level runner the
executors can pickle by reference.

Objective (maximised; also in ``docs/beyond.md``), per episode::

    ok    = no collision and a completed lap and mean true wall error <= ERROR_BOUND_M
    score = mean_speed / v_max - ERROR_WEIGHT * mean_abs_true_wall_error / d_wall   if ok
    score = FAIL_SCORE                                                              otherwise

and the trial's value is the mean score over its episodes. Speed and error are
normalised by the profile's ``v_max`` and by ``d_wall``, so one weight serves both
profiles; with ``ERROR_WEIGHT`` = 1, 0.1 m of mean error (at d_w = 0.8 m) costs as much
as 12.5 % of the top speed. A failed episode scores below any feasible one, so the
optimiser treats the three conditions as constraints.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..bench.engine import EpisodeOutcome, EpisodeRecord, bench_profile, run_spec_with
from ..bench.grid import EpisodeSpec

__all__ = [
    "ERROR_BOUND_M",
    "ERROR_WEIGHT",
    "FAIL_SCORE",
    "TUNABLE_CONTROLLERS",
    "TrialSpec",
    "episode_score",
    "run_composed_episode",
    "run_trial_episode",
    "run_trial_spec",
    "trial_value",
]

ERROR_WEIGHT = 1.0
ERROR_BOUND_M = 0.3
FAIL_SCORE = -1.0
#: Controllers ``wallfollow tune`` can tune, and the strategies preset each runs.
TUNABLE_CONTROLLERS: Mapping[str, str] = {"dvw": "paper", "dvw-plus": "dvw-plus"}


@dataclass(frozen=True)
class TrialSpec(EpisodeSpec):
    """An ``EpisodeSpec`` with the trial's parameters and strategies.

    Attributes:
        params_items: ``DVWParams`` keys and values applied on top of the profile, as
            sorted ``(key, value)`` pairs (hashable, picklable).
        strategies_json: ``Strategies.to_dict()`` as JSON, or ``""`` for the preset of
            ``controller`` (``TUNABLE_CONTROLLERS``); the ablation uses it to swap
            single strategies.
    """

    params_items: tuple[tuple[str, Any], ...] = ()
    strategies_json: str = ""


def _metrics_extra(metrics: dict[str, Any], spec: TrialSpec, noise: float) -> dict[str, Any]:
    metrics["range_noise_sigma_m"] = noise
    metrics["trial_params"] = dict(spec.params_items)
    return metrics


def run_composed_episode(
    world: Any, profile: Any, params: Mapping[str, Any], strategies: Any, *, seed: int, duration_s: float
) -> Any:
    """Run a strategy-composed DVW controller on the plain ``Simulation`` loop.

    ``wallfollow.runs.episode.run_episode`` hands parameters only to ``dvw`` (and
    runs it on the compiled path, which compiles the paper's step); this is the same
    episode for ``DVWController(params, strategies)``. Returns ``(trace, metrics)``.
    """
    import numpy as np

    from ..control.dvw import DVWController
    from ..runs.metrics import compute_metrics, json_safe
    from ..sim.lidar import Lidar
    from ..sim.simulation import Simulation
    from ..sim.world import World
    from ..sim.world_loader import load_world

    if not isinstance(world, World):
        world = load_world(world)
    side = getattr(world, "side", None) or "right"
    dvw_params = profile.dvw_params(side, {k: v for k, v in params.items() if k != "side"})
    controller = DVWController(dvw_params, strategies, dt_s=profile.dt_s)
    sim = Simulation(
        world,
        profile.robot,
        Lidar(profile.lidar),
        controller,
        dt_s=profile.dt_s,
        scan_period_s=profile.scan_period_s,
        rng=np.random.default_rng(int(seed)),
        start=world.start,
        side=side,
        d_wall_m=dvw_params.d_wall_m,
    )
    trace = sim.run(float(duration_s))
    metrics = compute_metrics(trace)
    metrics.update({"world": world.name, "profile": profile.name, "seed": int(seed), "side": side,
                    "d_wall_m": dvw_params.d_wall_m, "params": dvw_params.to_dict()})  # fmt: skip
    return trace, json_safe(metrics)


def run_trial_episode(spec: TrialSpec) -> EpisodeOutcome:
    """Run one tuning episode for real (raises what the episode raises).

    ``dvw`` with the paper's strategies goes through ``run_episode`` (the compiled
    fast path); anything else runs ``run_composed_episode`` on the plain loop.
    """
    from ..control.strategies import PRESETS, Strategies

    profile = bench_profile(spec)
    params = dict(spec.params_items)
    if spec.strategies_json:
        strategies = Strategies.from_dict(json.loads(spec.strategies_json), source="strategies_json")
    else:
        strategies = PRESETS[TUNABLE_CONTROLLERS[spec.controller]]
    noise = float(profile.lidar.noise_sigma_m)
    if strategies.is_paper:
        from ..runs.episode import run_episode

        result = run_episode(
            spec.world, "dvw", profile, seed=spec.seed, duration_s=spec.duration_s, params=params, engine="auto"
        )
        metrics = _metrics_extra(dict(result.metrics), spec, noise)
        return EpisodeOutcome(metrics=metrics, steps=len(result.trace.t_s), sim_path=str(result.trace.sim_path))
    trace, metrics = run_composed_episode(
        spec.world, profile, params, strategies, seed=spec.seed, duration_s=spec.duration_s
    )
    return EpisodeOutcome(metrics=_metrics_extra(metrics, spec, noise), steps=len(trace.t_s), sim_path=str(trace.sim_path))


def run_trial_spec(spec: TrialSpec) -> EpisodeRecord:
    """The executors' runner: ``run_trial_episode`` wrapped into an ``EpisodeRecord``."""
    return run_spec_with(run_trial_episode, spec)  # type: ignore[arg-type]


def episode_score(metrics: Mapping[str, Any] | None, v_max_mps: float, d_wall_m: float) -> tuple[float, bool]:
    """``(score, ok)`` of one episode's metrics (see the module docstring)."""
    if metrics is None:
        return FAIL_SCORE, False
    speed = metrics.get("mean_speed_mps")
    err = metrics.get("mean_abs_wall_error_m")
    ok = (
        int(metrics.get("collisions") or 0) == 0
        and bool(metrics.get("lap_completed"))
        and speed is not None
        and err is not None
        and math.isfinite(err)
        and err <= ERROR_BOUND_M
    )
    if not ok:
        return FAIL_SCORE, False
    return float(speed) / v_max_mps - ERROR_WEIGHT * float(err) / d_wall_m, True


def trial_value(records: Sequence[EpisodeRecord], v_max_mps: float, d_wall_m: float) -> tuple[float, dict[str, float]]:
    """The trial's objective (mean episode score) and a summary of its episodes:
    ``feasible`` (fraction ok), ``mean_speed_mps``, ``mean_abs_wall_error_m``,
    ``collisions`` (sum) and ``laps`` (fraction)."""
    scores: list[float] = []
    oks = 0
    speed: list[float] = []
    err: list[float] = []
    coll = 0
    laps = 0
    for rec in records:
        s, ok = episode_score(rec.metrics, v_max_mps, d_wall_m)
        scores.append(s)
        oks += ok
        m = rec.metrics or {}
        if m.get("mean_speed_mps") is not None:
            speed.append(float(m["mean_speed_mps"]))
        if m.get("mean_abs_wall_error_m") is not None:
            err.append(float(m["mean_abs_wall_error_m"]))
        coll += int(m.get("collisions") or 0)
        laps += bool(m.get("lap_completed"))
    n = max(len(records), 1)

    def mean(xs: list[float]) -> float:
        return sum(xs) / len(xs) if xs else math.nan

    return mean(scores) if scores else FAIL_SCORE, {
        "feasible": oks / n,
        "mean_speed_mps": mean(speed),
        "mean_abs_wall_error_m": mean(err),
        "collisions": float(coll),
        "laps": laps / n,
    }
