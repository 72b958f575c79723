"""Executors: failure handling, progress, and the ``--jobs`` / ``--scheduler`` choice.

The runners here are tiny module-level functions (no simulator), so these tests pin
what the executors do around a runner; ``test_bench.py`` runs real episodes through
the serial, process-pool and Dask executors and compares their results.
"""

from __future__ import annotations

import multiprocessing
import os

import pytest

from wallfollow.bench import engine
from wallfollow.bench.engine import EpisodeOutcome, EpisodeRecord, run_spec_with
from wallfollow.bench.executors import (
    DASK_TASKS_PER_THREAD,
    PLAIN_LOOP_COST,
    DaskEpisodeExecutor,
    ProcessPoolEpisodeExecutor,
    SerialExecutor,
    dask_batches,
    expected_cost,
    longest_first,
    make_executor,
    map_episodes,
    run_batch,
)
from wallfollow.bench.grid import EpisodeSpec, build_grid
from wallfollow.errors import ConfigError


def _episode(spec: EpisodeSpec) -> EpisodeOutcome:
    if spec.world == "bad-world":
        raise ConfigError("unknown world 'bad-world'", field="world")
    return EpisodeOutcome(metrics={"mean_speed_mps": 0.1 * spec.seed}, steps=10 + spec.seed, sim_path="plain")


def catching_runner(spec: EpisodeSpec) -> EpisodeRecord:
    return run_spec_with(_episode, spec)


def raising_runner(spec: EpisodeSpec) -> EpisodeRecord:
    """A broken runner: lets an exception escape into the executor."""
    if spec.seed == 1:
        raise RuntimeError(f"runner broke on {spec.world}")
    return run_spec_with(_episode, spec)


def dying_runner(spec: EpisodeSpec) -> EpisodeRecord:
    """Kills its worker process, as a segfault would."""
    if spec.seed == 1:
        os._exit(3)
    return run_spec_with(_episode, spec)


def _grid() -> tuple[EpisodeSpec, ...]:
    return build_grid(["good", "bad-world"], ["dvw"], ["paper-sim"], [0, 1, 2], duration_s=1.0)


def test_engine_turns_an_episode_error_into_a_failure_record() -> None:
    records = {r.spec.index: r for r in map_episodes(_grid(), SerialExecutor(), runner=catching_runner)}
    assert len(records) == 6
    ok = [r for r in records.values() if r.ok]
    assert len(ok) == 3 and all(r.spec.world == "good" for r in ok)
    assert [r.steps for r in sorted(ok, key=lambda r: r.spec.seed)] == [10, 11, 12]
    bad = records[3]
    assert not bad.ok and bad.metrics is None and bad.steps == 0
    assert bad.error == "world: unknown world 'bad-world'"  # our errors: the message alone
    assert "ConfigError" in (bad.traceback or "")


@pytest.mark.parametrize("executor", [SerialExecutor(), ProcessPoolEpisodeExecutor(2)], ids=["serial", "pool"])
def test_a_runner_that_raises_fails_only_its_spec(executor) -> None:
    seen: list[int] = []
    records = list(map_episodes(_grid(), executor, runner=raising_runner, progress=lambda r: seen.append(r.spec.index)))
    assert sorted(seen) == list(range(6)) == sorted(r.spec.index for r in records)
    failed = sorted((r for r in records if not r.ok), key=lambda r: r.spec.index)
    assert [r.spec.index for r in failed] == [1, 3, 4, 5]  # seed 1 of both worlds + the bad world
    assert failed[0].error == "RuntimeError: runner broke on good"


def test_a_dask_task_is_a_run_of_specs_and_a_raising_runner_fails_only_its_spec() -> None:
    specs = build_grid(["good"], ["dvw"], ["paper-sim"], list(range(50)), duration_s=1.0)
    batches = dask_batches(specs, 2)
    assert sorted(s.index for b in batches for s in b) == list(range(50))  # each once
    assert all(list(b) == sorted(b, key=lambda s: s.index) for b in batches)  # grid order
    assert len(batches) == 2 * DASK_TASKS_PER_THREAD and sorted(len(b) for b in batches) == [6] * 6 + [7] * 2
    assert dask_batches(specs[:3], 2) == [(s,) for s in specs[:3]]  # fewer specs than tasks
    assert dask_batches(specs[:3], 0) == [(s,) for s in specs[:3]]  # no workers yet
    # The long episodes (the Python loop's, next to each other in the grid) spread out.
    grid = build_grid(["a", "b", "c"], ["dvw", "dvw-plus", "fuzzy"], ["paper-sim"], [0, 1], duration_s=1.0)
    batches = dask_batches(grid, 2)
    assert [sum(s.controller == "dvw-plus" for s in b) for b in batches] == [1] * 6 + [0] * 2
    costs = [sum(expected_cost(s) for s in b) for b in batches]
    assert max(costs) - min(costs) <= PLAIN_LOOP_COST
    records = run_batch(raising_runner, _grid())
    assert [r.spec.index for r in records] == list(range(6))
    assert [r.spec.index for r in records if not r.ok] == [1, 3, 4, 5]
    assert records[1].error == "RuntimeError: runner broke on good"


def test_a_dying_worker_is_reported_not_hung() -> None:
    records = list(map_episodes(_grid(), ProcessPoolEpisodeExecutor(2), runner=dying_runner))
    assert sorted(r.spec.index for r in records) == list(range(6))
    broken = [r for r in records if not r.ok and "BrokenProcessPool" in (r.error or "")]
    assert broken, "the episode whose worker died must be reported"


def test_make_executor() -> None:
    assert isinstance(make_executor(jobs=1), SerialExecutor)
    pool = make_executor(jobs=2)
    assert isinstance(pool, ProcessPoolEpisodeExecutor) and pool.jobs == 2
    assert isinstance(make_executor(), (SerialExecutor, ProcessPoolEpisodeExecutor))
    for bad in (0, -2, 1.5, True):
        with pytest.raises(ConfigError) as info:
            make_executor(jobs=bad)  # type: ignore[arg-type]
        assert info.value.field == "jobs"
    for bad in ("localhost:8786", "http://host:8786", "tcp://host", "tcp://a b:1", "LOCAL"):
        with pytest.raises(ConfigError) as info:
            make_executor(scheduler=bad)
        assert info.value.field == "scheduler"


def test_unreachable_scheduler_is_a_config_error() -> None:
    pytest.importorskip("distributed")
    with pytest.raises(ConfigError) as info:
        DaskEpisodeExecutor.connect("tcp://127.0.0.1:9", timeout_s=1.0)
    assert info.value.field == "scheduler" and "could not reach" in str(info.value)


def pid_runner(spec: EpisodeSpec) -> EpisodeRecord:
    """Records the worker process that ran ``spec``."""
    return EpisodeRecord(spec=spec, metrics={"pid": os.getpid()}, steps=1)


def _pids(executor: ProcessPoolEpisodeExecutor, specs: tuple[EpisodeSpec, ...]) -> set[int]:
    return {r.metrics["pid"] for r in map_episodes(specs, executor, runner=pid_runner) if r.metrics}


def test_the_pool_serves_later_calls_until_new_code_is_warmed_up_or_close(monkeypatch) -> None:
    specs = build_grid(["good"], ["dvw"], ["paper-sim"], list(range(8)), duration_s=1.0)
    before = set(multiprocessing.active_children())
    with ProcessPoolEpisodeExecutor(2) as executor:
        first = _pids(executor, specs)
        workers = set(multiprocessing.active_children()) - before
        assert len(workers) == 2 and first <= {p.pid for p in workers}
        assert _pids(executor, specs) <= {p.pid for p in workers}  # the same workers
        monkeypatch.setattr(engine, "_WARMED", set(engine._WARMED))
        engine.warm_up(build_grid(["good"], ["fuzzy"], ["paper-sim"], [0], duration_s=1.0), _episode)
        third = _pids(executor, specs)  # forked again: the new code is in this process only
        assert third and third.isdisjoint(p.pid for p in workers)
        assert not any(p.is_alive() for p in workers)
        workers = {p for p in multiprocessing.active_children() if p.pid in third}
    assert workers and not any(p.is_alive() for p in workers)  # close ended them


def test_after_a_worker_died_the_next_call_gets_a_new_pool() -> None:
    with ProcessPoolEpisodeExecutor(2) as executor:
        assert any(not r.ok for r in map_episodes(_grid(), executor, runner=dying_runner))
        records = list(map_episodes(_grid(), executor, runner=catching_runner))
    assert sorted(r.spec.index for r in records if r.ok) == [0, 1, 2]


def test_warm_up_runs_each_controller_once_per_process(monkeypatch) -> None:
    monkeypatch.setattr(engine, "_WARMED", set())
    ran: list[str] = []

    def episode(spec: EpisodeSpec) -> None:
        ran.append(spec.controller)

    grid = build_grid(["good"], ["dvw", "fuzzy"], ["paper-sim"], [0, 1], duration_s=1.0)
    engine.warm_up(grid, episode)
    assert ran == ["dvw", "fuzzy"] and engine.warmed_up() == 2
    engine.warm_up(grid, episode)
    assert ran == ["dvw", "fuzzy"]  # loaded already
    engine.warm_up(grid, _episode)  # another episode function warms up on its own
    assert engine.warmed_up() == 4


def test_the_pool_takes_the_longest_episodes_first() -> None:
    grid = build_grid(["a", "b"], ["dvw", "dvw-plus", "fuzzy"], ["paper-sim"], [0, 1], duration_s=10.0)
    longer = build_grid(["a"], ["dvw"], ["paper-sim"], [0], duration_s=30.0)
    order = longest_first([*grid, *longer])
    assert [s.controller for s in order[:4]] == ["dvw-plus"] * 4  # the Python loop's
    assert [s.index for s in order[:4]] == [2, 3, 8, 9]  # ties in grid order
    assert order[4] is longer[0]
    assert expected_cost(grid[2]) == PLAIN_LOOP_COST * expected_cost(grid[0])
    assert sorted(order, key=lambda s: (s.duration_s, s.index)) == sorted(
        [*grid, *longer], key=lambda s: (s.duration_s, s.index)
    )
