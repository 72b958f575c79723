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

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..bench.engine import (
    EpisodeOutcome,
    EpisodeRecord,
    episode_outcome,
    resolve_spec,
    run_spec_with,
)
from ..bench.grid import EpisodeSpec
from ..errors import ConfigError

__all__ = [
    "ERROR_BOUND_M",
    "ERROR_WEIGHT",
    "FAIL_SCORE",
    "TUNABLE_CONTROLLERS",
    "TrialSpec",
    "episode_score",
    "run_trial_episode",
    "run_trial_spec",
    "split_trial_params",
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


def split_trial_params(controller: str, values: Mapping[str, Any]) -> tuple[tuple[tuple[str, Any], ...], str]:
    """A trial's values as ``TrialSpec`` fields: ``(params_items, strategies_json)``.

    A key ``point.field`` (e.g. ``steer.k_d_per_m2``) sets that field of the strategy
    ``controller``'s preset has at ``point`` (``TUNABLE_CONTROLLERS``); the others are
    ``DVWParams`` keys. ``strategies_json`` is ``""`` when no key names a strategy.

    Raises:
        ConfigError: naming the key, for a point the preset has no such field at, or a
            value its strategy refuses.
    """
    from ..control.strategies import PRESETS, Strategies

    params = sorted((k, v) for k, v in values.items() if "." not in k)
    fields_ = {k: v for k, v in values.items() if "." in k}
    if not fields_:
        return tuple(params), ""
    mapping = PRESETS[TUNABLE_CONTROLLERS[controller]].to_dict()
    for key, value in fields_.items():
        point, name = key.split(".", 1)
        if point not in mapping:
            raise ConfigError(f"unknown strategy point; valid: {', '.join(mapping)}", field=key)
        mapping[point][name] = value
    strategies = Strategies.from_dict(mapping, source="search space")
    return tuple(params), json.dumps(strategies.to_dict(), sort_keys=True)


def run_trial_episode(spec: TrialSpec) -> EpisodeOutcome:
    """Run one tuning episode for real (raises what the episode raises).

    ``dvw`` runs the paper's controller (on the compiled path) with the trial's
    parameters; ``dvw-plus``, or any ``strategies_json`` that is not the paper's bundle,
    composes those strategies (default the preset) with them. Both go through the one
    resolver and runner, so the side and every parameter reach the controller as they
    do in ``wallfollow run``.
    """
    from ..control.strategies import PAPER, Strategies
    from ..runs.episode import run

    controller, strategies = spec.controller, None
    if spec.strategies_json:
        # A bundle of the paper's strategies is the paper's controller.
        strategies = Strategies.from_dict(json.loads(spec.strategies_json), source="strategies_json")
        controller, strategies = ("dvw", None) if strategies == PAPER else ("dvw-plus", strategies)
    params = dict(spec.params_items)
    episode = resolve_spec(dataclasses.replace(spec, controller=controller), params=params, strategies=strategies)
    return episode_outcome(run(episode), trial_params=params)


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
