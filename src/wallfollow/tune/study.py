"""``run_tune``: Optuna TPE over DVW parameters, trials evaluated on the bench executors.

The study lives in ``OUT/study.db`` (Optuna's SQLite storage), so a tuning run that is
interrupted (Ctrl-C, a killed job) resumes where it stopped when started again with the
same ``--out``: finished trials are kept, an interrupted one is marked failed and not
counted, and ``--trials N`` is the total number of finished trials wanted. A study in
``OUT`` tuned with other settings (controller, profile, worlds, seeds, duration) is
refused rather than mixed.

Each trial's parameters are a ``DVWParams`` mapping (``SEARCH_SPACES``) on top of the
profile's, and for ``dvw-plus`` the numbers of its preset's strategies; ``d_wall_m``, ``r_safe_m`` and ``v_max_mps`` stay fixed, since the wall
error is measured against ``d_wall_m`` and the others are the robot's safety radius
and top speed, not controller choices. Outputs in ``OUT``: ``best_params.yaml``
(``wallfollow run --params`` takes it; for ``dvw-plus`` it holds the tuned strategies
under ``strategies``), ``trials.csv``, ``objective.png`` and ``tune.json``.
"""

from __future__ import annotations

import csv
import json
import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from .trial import TUNABLE_CONTROLLERS, TrialSpec, run_trial_spec, split_trial_params, trial_value

__all__ = ["SEARCH_SPACES", "STUDY_FILE", "STUDY_NAME", "Param", "TuneResult", "run_tune", "suggest"]

STUDY_NAME = "wallfollow-tune"
#: The study's SQLite storage file inside ``out``.
STUDY_FILE = "study.db"


@dataclass(frozen=True)
class Param:
    """One tuned ``DVWParams`` key: ``[low, high]``, log-uniform or uniform, int or float."""

    low: float
    high: float
    log: bool = False
    integer: bool = False


#: What each controller's trials vary: ``DVWParams`` keys, and for ``dvw-plus``
#: ``point.field`` keys of its preset's strategies (``control.strategies.DVW_PLUS``,
#: see ``trial.split_trial_params``), the numbers that preset actually reads. Its
#: steer law (``FixedGainPD``) takes no eq. (12) gains, so none are searched for it; of
#: ``DVWParams`` it reads ``fit_range_m`` (the measured beams' range limit) and
#: ``front_clip_m`` (the free corridor's clip in ``ClearanceSpeed``).
SEARCH_SPACES: Mapping[str, Mapping[str, Param]] = {
    "dvw": {
        "kp_theta": Param(0.05, 2.0, log=True),
        "kd_theta": Param(0.0, 1.0),
        "kp_d": Param(0.05, 1.5, log=True),
        "kd_d": Param(0.0, 2.0),
        "fit_range_m": Param(1.5, 5.0),
        "d_effect_m": Param(2.0, 8.0),
        "hold_steps": Param(0, 10, integer=True),
        "search_v_mps": Param(0.1, 0.6),
        "search_w_radps": Param(0.2, 1.5),
    },
    "dvw-plus": {
        "fit_range_m": Param(1.5, 5.0),
        "front_clip_m": Param(2.0, 5.0),
        "measure.lookahead_m": Param(0.0, 0.6),
        "measure.lookahead_s": Param(0.0, 1.2),
        "measure.window_m": Param(0.1, 0.5),
        "steer.k_d_per_m2": Param(0.5, 8.0, log=True),
        "steer.k_theta_per_s": Param(0.3, 3.0, log=True),
        "speed.ttc_s": Param(0.5, 2.5),
        "speed.lat_accel_mps2": Param(0.5, 3.0),
        "speed.half_width_m": Param(0.25, 0.45),
    },
}


def suggest(trial: Any, space: Mapping[str, Param]) -> dict[str, Any]:
    """Ask an Optuna ``trial`` for one value per key of ``space``."""
    out: dict[str, Any] = {}
    for name, p in space.items():
        if p.integer:
            out[name] = trial.suggest_int(name, int(p.low), int(p.high))
        else:
            out[name] = trial.suggest_float(name, p.low, p.high, log=p.log)
    return out


@dataclass(frozen=True)
class TuneResult:
    """What ``run_tune`` did: trials finished in total, trials run now, the best
    trial's value and parameters (``None`` before any trial finished), the files."""

    n_complete: int
    n_run_now: int
    best_value: float | None
    best_params: dict[str, Any] | None
    files: tuple[Path, ...]


def _import_optuna() -> Any:
    try:
        import optuna
    except ImportError:
        raise ConfigError("needs Optuna: pip install 'wallfollow[optuna]'", field="tune") from None
    return optuna


def run_tune(
    *,
    worlds: Sequence[str],
    profile: str,
    controller: str,
    trials: int,
    out: str | Path,
    seeds: Sequence[int] = (0,),
    duration_s: float = 400.0,
    executor: Any = None,
    sampler_seed: int = 0,
    on_trial: Callable[[int, float, dict[str, float]], None] | None = None,
    lidar: str | None = None,
) -> TuneResult:
    """Tune ``controller`` on ``worlds`` x ``seeds`` under ``profile`` until the study
    in ``out`` holds ``trials`` finished trials, then write the outputs.

    Args:
        executor: a ``wallfollow.bench`` executor (``make_executor``); default serial.
        sampler_seed: seeds the TPE sampler (a resumed study re-seeds it, so a resumed
            run is reproducible but not identical to an uninterrupted one).
        on_trial: called after each trial with ``(number, value, summary)``.
        lidar: a lidar preset name or lidar YAML file in place of the profile's lidar.

    Raises:
        ConfigError: for an untunable controller, a bad trial count, a world that does
            not load or has no start pose (``WORLD@X,Y,YAWdeg`` gives one), or a study
            in ``out`` made with other settings.
    """
    optuna = _import_optuna()
    from ..bench.executors import SerialExecutor, map_episodes
    from ..bench.grid import build_grid
    from ..bench.options import check_worlds
    from ..runs.profiles import get_profile

    if controller not in TUNABLE_CONTROLLERS:
        raise ConfigError(f"can tune {', '.join(TUNABLE_CONTROLLERS)}, got {controller!r}", field="controller")
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ConfigError(f"must be an integer >= 1, got {trials!r}", field="trials")
    prof = get_profile(profile)
    grid = build_grid(worlds, [controller], [profile], list(seeds), duration_s=duration_s, lidar=lidar)
    check_worlds(grid, remote=False)  # a bad world or start fails here, before any trial
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    settings = {
        "controller": controller,
        "profile": prof.name,
        "worlds": list(worlds),
        "seeds": [int(s) for s in seeds],
        "duration_s": float(duration_s),
        "space": {k: [p.low, p.high, p.log, p.integer] for k, p in SEARCH_SPACES[controller].items()},
    }
    if lidar is not None:
        # The values, not only the name: a study goes on with the lidar it started with.
        settings["lidar"] = {"name": lidar, "params": dict(grid[0].lidar_items)}
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{(out_dir / STUDY_FILE).resolve()}"
    from sqlalchemy.exc import SQLAlchemyError  # optuna's RDB storage is sqlalchemy

    try:
        study = optuna.create_study(study_name=STUDY_NAME, storage=storage, direction="maximize", load_if_exists=True)
    except SQLAlchemyError as exc:  # a truncated or foreign study.db
        reason = " ".join(str(getattr(exc, "orig", None) or exc).split())[:120]
        raise ConfigError(f"not a readable study database: {reason}", source=str(out_dir / STUDY_FILE)) from None
    # A resumed run must not replay the first run's random start-up trials: offset the
    # sampler's seed by the trials already stored.
    with warnings.catch_warnings():  # multivariate TPE is marked experimental
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        study.sampler = optuna.samplers.TPESampler(
            seed=sampler_seed + len(study.get_trials(deepcopy=False)), n_startup_trials=10, multivariate=True
        )
    stored = study.user_attrs.get("settings")
    if stored is None:
        study.set_user_attr("settings", settings)
    elif stored != settings:
        raise ConfigError(
            f"{out_dir / STUDY_FILE} holds a study with other settings ({json.dumps(stored)}); "
            "use another --out or delete it",
            field="out",
        )
    d_wall = float(prof.dvw_params("right").d_wall_m)
    space = SEARCH_SPACES[controller]
    ex = executor if executor is not None else SerialExecutor()
    _warm_up(grid, ex)

    def objective(trial: Any) -> float:
        items, strategies_json = split_trial_params(controller, suggest(trial, space))
        specs = [
            TrialSpec(**{**_spec_fields(s), "params_items": items, "strategies_json": strategies_json}) for s in grid
        ]
        records = list(map_episodes(specs, ex, runner=run_trial_spec))
        failed = [r for r in records if not r.ok]
        if failed:
            # A crashed episode is a bug or a bad world, not a bad parameter set.
            raise RuntimeError(f"{failed[0].spec.label}: {failed[0].error}")
        value, summary = trial_value(records, prof.v_max_mps, d_wall)
        for key, v in summary.items():
            trial.set_user_attr(key, v)
        if on_trial is not None:
            on_trial(trial.number, value, summary)
        return value

    done = _complete(study, optuna)
    n_now = 0
    t0 = time.perf_counter()
    while done < trials:
        study.optimize(objective, n_trials=trials - done, catch=())
        n_now += trials - done
        done = _complete(study, optuna)
    files = write_outputs(study, out_dir, settings, optuna, elapsed_s=time.perf_counter() - t0)
    best = _best(study, optuna)
    return TuneResult(
        n_complete=done,
        n_run_now=n_now,
        best_value=None if best is None else float(best.value),
        best_params=None if best is None else dict(best.params),
        files=files,
    )


def _spec_fields(spec: Any) -> dict[str, Any]:
    from dataclasses import fields

    return {f.name: getattr(spec, f.name) for f in fields(spec)}


def _warm_up(grid: Sequence[Any], executor: Any) -> None:
    """Compile the numba code once here before pool workers fork (they inherit it)."""
    if not getattr(executor, "warm_up_here", False) or not grid:
        return
    spec = grid[0]
    from dataclasses import replace

    run_trial_spec(TrialSpec(**{**_spec_fields(replace(spec, duration_s=0.1))}))


def _complete(study: Any, optuna: Any) -> int:
    return len(study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))


def _best(study: Any, optuna: Any) -> Any:
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    return max(complete, key=lambda t: t.value) if complete else None


def write_outputs(study: Any, out_dir: Path, settings: Mapping[str, Any], optuna: Any, *, elapsed_s: float) -> tuple[Path, ...]:
    """Write ``best_params.yaml``, ``trials.csv``, ``objective.png`` and ``tune.json``."""
    import yaml

    trials = study.get_trials(deepcopy=False)
    names = list(SEARCH_SPACES[settings["controller"]])
    summary_keys = ("feasible", "mean_speed_mps", "mean_abs_wall_error_m", "collisions", "laps")
    csv_path = out_dir / "trials.csv"
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["number", "state", "value", *summary_keys, *names])
        for t in trials:
            w.writerow([
                t.number, t.state.name, "" if t.value is None else repr(float(t.value)),
                *(t.user_attrs.get(k, "") for k in summary_keys), *(t.params.get(n, "") for n in names),
            ])  # fmt: skip
    files = [csv_path]
    best = _best(study, optuna)
    if best is not None:
        yaml_path = out_dir / "best_params.yaml"
        header = (
            f"# wallfollow tune: best of {len(trials)} trials (trial {best.number}, objective {best.value:.4f})\n"
            f"# controller {settings['controller']}, profile {settings['profile']}, worlds "
            f"{' '.join(settings['worlds'])}, seeds {settings['seeds']}\n"
            f"# use: wallfollow run --controller {settings['controller']} --profile {settings['profile']} "
            + (f"--lidar {settings['lidar']['name']} " if "lidar" in settings else "")
            + f"--params {yaml_path.name}\n"
        )
        items, strategies_json = split_trial_params(settings["controller"], best.params)
        best_params: dict[str, Any] = dict(items)
        if strategies_json:
            # One file holds the whole tuned dvw-plus: ``--params`` reads its ``strategies``.
            best_params["strategies"] = json.loads(strategies_json)
        yaml_path.write_text(header + yaml.safe_dump(best_params, sort_keys=True), encoding="utf-8")
        files.append(yaml_path)
    values = [(t.number, float(t.value)) for t in trials if t.value is not None]
    if values:
        from .plots import plot_objective

        files.append(plot_objective(values, out_dir / "objective.png", title=f"{settings['controller']} on {settings['profile']}"))
    info = {
        "settings": dict(settings),
        "n_trials": len(trials),
        "n_complete": _complete(study, optuna),
        "best_trial": None if best is None else best.number,
        "best_value": None if best is None else float(best.value),
        "best_params": None if best is None else dict(best.params),
        "best_summary": None if best is None else {k: best.user_attrs.get(k) for k in summary_keys},
        "elapsed_s_this_run": elapsed_s,
        "optuna_version": optuna.__version__,
        "sampler": "TPESampler(multivariate=True, n_startup_trials=10)",
    }
    json_path = out_dir / "tune.json"
    json_path.write_text(json.dumps(info, indent=2, allow_nan=False, default=_json_default), encoding="utf-8")
    files.append(json_path)
    return tuple(files)


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"not JSON serialisable: {value!r}")
