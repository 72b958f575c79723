"""``run_fast_many`` on a process pool: tasks of several episodes, traces back through
shared memory (or, where processes cannot fork, through the pipe), the same traces as
``run_fast`` in this process, field for field."""

from __future__ import annotations

import gc
import multiprocessing
import time

import numpy as np
import pytest

from wallfollow.control.dvw import DVWParams
from wallfollow.runs import compiled
from wallfollow.sim.lidar import LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.trace import TRACE_COLUMNS, Trace
from wallfollow.sim.world_loader import load_world

NOISY = LidarParams(rate_hz=10.0, noise_sigma_m=0.01, dropout_prob=0.01)


def _episodes() -> list[compiled.FastEpisode]:
    scene1, scene2 = load_world("scene1"), load_world("scene2")
    eps = []
    for i in range(7):
        world = scene1 if i % 3 else scene2
        eps.append(
            compiled.FastEpisode(
                world,
                RobotParams(),
                NOISY,
                DVWParams(side=world.side or "right"),
                duration_s=1.0 + 0.7 * i,  # traces of different lengths in one task
                seed=i,
                stop_at_lap=bool(i % 2),
            )
        )
    return eps


def _assert_identical(got: Trace, want: Trace) -> None:
    assert set(vars(got)) == set(vars(want))
    for name, value in vars(want).items():
        mine = getattr(got, name)
        if name in TRACE_COLUMNS:
            assert mine.dtype == value.dtype and mine.shape == value.shape, name
            assert not mine.flags.writeable, name
            np.testing.assert_array_equal(mine, value, err_msg=name)
        else:
            assert mine == value and type(mine) is type(value), name


@pytest.mark.parametrize("can_fork", [True, False])
def test_pooled_traces_are_the_serial_traces(monkeypatch, can_fork: bool) -> None:
    eps = _episodes()
    monkeypatch.setattr(compiled, "MIN_TASK_STEPS", 25)  # several episodes per task, many tasks
    monkeypatch.setattr(compiled, "_CAN_FORK", can_fork)
    pooled = compiled.run_fast_many(eps, jobs=2)
    serial = [ep.run() for ep in eps]
    gc.collect()  # the traces keep their shared buffers alive on their own
    assert len(pooled) == len(eps)
    for got, want in zip(pooled, serial, strict=True):
        _assert_identical(got, want)
    assert len({len(t) for t in pooled}) > 1


def test_the_workers_end_after_the_call_without_being_waited_for(monkeypatch) -> None:
    monkeypatch.setattr(compiled, "MIN_TASK_STEPS", 1)
    before = set(multiprocessing.active_children())
    compiled.run_fast_many(_episodes()[:3], jobs=2)
    deadline = time.monotonic() + 30.0
    while set(multiprocessing.active_children()) - before and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not set(multiprocessing.active_children()) - before


def test_tasks_are_runs_of_consecutive_episodes_each_a_share_of_what_is_left(monkeypatch) -> None:
    eps = _episodes() * 6  # 42 episodes of 10 to 52 steps
    steps = [compiled.num_steps(ep.duration_s, ep.dt_s) for ep in eps]
    monkeypatch.setattr(compiled, "MIN_TASK_STEPS", 40)
    for workers in (1, 2, 3):
        tasks = compiled._tasks(eps, workers)
        assert [i for task in tasks for i in task] == list(range(len(eps)))
        left = sum(steps)
        for task in tasks[:-1]:
            want = max(40, left // (compiled.TASKS_PER_WORKER * workers))
            # Each task ends with the episode that takes it to its share of what is left.
            assert sum(steps[i] for i in task) >= want > sum(steps[i] for i in task[:-1])
            left -= sum(steps[i] for i in task)
        sizes = [sum(steps[i] for i in task) for task in tasks]
        assert sizes[0] > 2 * sizes[-2]  # large first, small last
        assert len(tasks) > compiled.TASKS_PER_WORKER * workers
    assert compiled._tasks([eps[0]] * 3, 4) == [range(0, 3)]  # 30 steps: one task is enough
    monkeypatch.setattr(compiled, "MIN_TASK_STEPS", 1)
    assert compiled._tasks([eps[0]] * 3, 4) == [range(0, 1), range(1, 2), range(2, 3)]
    monkeypatch.setattr(compiled, "MIN_TASK_STEPS", 300)  # above every share (2000 / 8 at most)
    many = [compiled.FastEpisode(**{**vars(eps[0]), "duration_s": 1.0}) for _ in range(200)]
    assert [len(t) for t in compiled._tasks(many, 4)] == [30] * 6 + [20]  # 10-step episodes
