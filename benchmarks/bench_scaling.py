"""How sweeps scale with worker processes: ``run_fast_many``, ``wallfollow bench``'s
process pool and a Dask LocalCluster, for 1..N workers (target: 2 workers >= 1.7x one on
``run_fast_many`` and on the bench pool; the Dask curve is shown, with no target).

Run: ``.venv/bin/python benchmarks/bench_scaling.py [--max-workers N] [--repeats 5]
[--episodes 400] [--duration 120] [--bench-duration-s 60] [--no-dask] [--quick]``

* **run_fast_many**: ``--episodes`` DVW episodes of ``--duration`` simulated seconds in
  scene1 (the paper's sensor every 0.1 s step, the paper-sim robot, ``stop_at_lap=False``
  so each is a known number of steps), ``jobs = 1..N``; ``jobs=1`` runs in this process.
  Pool start-up and the traces' way back are included.
* **bench pool**: ``map_episodes`` of a bench grid (scene1, u_turn, corridor x every
  controller x 2 seeds, paper-sim, ``--bench-duration-s``) on ``SerialExecutor`` (1) and
  ``ProcessPoolEpisodeExecutor(k)``; ``engine.warm_up`` runs once before any timing, as
  numba's one-time loading is not what scales. An executor keeps its pool between
  calls (a study's trials reuse it), so the first call, which starts the pool, is timed
  apart ("1st call s", as one ``wallfollow bench`` run pays it) and the medians are
  of the later calls.
* **bench dask**: the same grid on ``DaskEpisodeExecutor.local(k)`` (a LocalCluster of
  k single-threaded worker processes), started once per k and not timed, ``warm_up``
  run on every worker; the ratio is against the serial run. Skipped without
  ``dask[distributed]`` or with ``--no-dask``.

N is ``os.cpu_count()`` (at least 2). Each figure is the median over ``--repeats`` runs;
the ratios are against one worker measured in the same process, interleaved with the
other counts (1, 2, .., N, 1, 2, .., N, ...) so that a change in the machine's load
shifts all of them alike. "CPUs busy" (workers + parent, per wall second) shows how much
of the machine a run got: on a shared machine the 1-minute load average, printed before
and after, bounds what any parallel figure can show (2 cores and a load of 3 cannot
give 2x). The CPU milliseconds per episode, in this process (the parent) and in the
workers (pool workers once reaped; Dask workers asked for their own), are what a load
disturbs least: workers that spend more per episode than one process does are the
parallel overhead, whatever the wall clock says.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import resource
import statistics
import sys
import time
from collections.abc import Callable

from wallfollow.bench.engine import warm_up
from wallfollow.bench.executors import (
    DaskEpisodeExecutor,
    EpisodeExecutor,
    ProcessPoolEpisodeExecutor,
    SerialExecutor,
    map_episodes,
)
from wallfollow.bench.grid import build_grid, seed_list
from wallfollow.control.dvw import DVWParams
from wallfollow.control.registry import controller_names
from wallfollow.runs.compiled import FastEpisode, compiled_episode, run_fast_many
from wallfollow.sim.lidar import LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.world_loader import load_world

TARGET_2_WORKERS = 1.7
#: The sweeps the target judges (issue: ``run_fast_many`` and ``wallfollow bench``).
TARGETED = ("run_fast_many", "bench pool")
BENCH_WORLDS = ("scene1", "u_turn", "corridor")


def _cpu_s(who: int) -> float:
    """CPU seconds (user + system) of this process (``RUSAGE_SELF``) or of its reaped
    children (``RUSAGE_CHILDREN``: the pool workers, once the pool has ended)."""
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def _worker_cpu_s() -> float:
    """CPU seconds of the Dask worker process this runs in (``client.run``)."""
    return _cpu_s(resource.RUSAGE_SELF)


#: (wall seconds, steps, episodes, parent CPU seconds, worker CPU seconds) of one run.
Sample = tuple[float, int, int, float, float]


def _timed(run: Callable[[], tuple[int, int]], workers_cpu: Callable[[], float]) -> Sample:
    """One ``run()`` (returning its steps and episodes), timed; CPU time is counted
    apart for this process and for the workers (``workers_cpu``: their CPU seconds so
    far), because a shared machine disturbs it less than the wall clock."""
    p0, w0, t0 = _cpu_s(resource.RUSAGE_SELF), workers_cpu(), time.perf_counter()
    steps, episodes = run()
    wall = time.perf_counter() - t0
    return wall, steps, episodes, _cpu_s(resource.RUSAGE_SELF) - p0, workers_cpu() - w0


def _children_cpu_s() -> float:
    """CPU seconds of this process's children: the reaped ones (``RUSAGE_CHILDREN``) and
    the live ones, from ``/proc`` (a kept pool's workers stay alive between calls)."""
    live = 0.0
    for child in multiprocessing.active_children():
        try:
            with open(f"/proc/{child.pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:  # not Linux, or reaped in between (then counted as reaped)
            continue
        live += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime, stime
    return _cpu_s(resource.RUSAGE_CHILDREN) + live


def _curve(
    runs: dict[int, Callable[[], tuple[int, int]]],
    repeats: int,
    workers_cpu: Callable[[], float] = _children_cpu_s,
) -> dict[int, Sample]:
    """Per worker count, the medians of each field over ``repeats`` runs, the counts
    interleaved within each repeat."""
    samples: dict[int, list[Sample]] = {k: [] for k in runs}
    for _ in range(repeats):
        for k, run in runs.items():
            samples[k].append(_timed(run, workers_cpu))
    return {
        k: (
            statistics.median(s[0] for s in v), v[0][1], v[0][2],
            statistics.median(s[3] for s in v), statistics.median(s[4] for s in v),
        )
        for k, v in samples.items()
    }  # fmt: skip


def _print_curve(
    title: str, curve: dict[int, Sample], base: float, first: dict[int, float] | None = None
) -> float | None:
    """The curve's table; CPU ms per episode in this process and in the workers (for
    1 worker: the serial run, all in this process); ``first``: the wall seconds of each
    count's first call, when it is timed apart, and its ratio to one worker."""
    print(title)
    extra = f" {'1st call s':>10} {'1st x 1':>7}" if first else ""
    print(
        f"  {'workers':>7} {'wall s':>8} {'steps/s':>11} {'x 1 worker':>10} {'CPUs busy':>9} "
        f"{'parent ms/ep':>12} {'workers ms/ep':>13}{extra}"
    )
    for k, (wall, steps, episodes, parent, workers) in curve.items():
        extra = f" {first[k]:10.3f} {base / first[k]:7.2f}" if first else ""
        print(
            f"  {k:>7} {wall:8.3f} {steps / wall:11,.0f} {base / wall:10.2f} "
            f"{(parent + workers) / wall:9.2f} {1e3 * parent / episodes:12.3f} "
            f"{1e3 * workers / episodes:13.3f}{extra}"
        )
    return base / curve[2][0] if 2 in curve else None


def _bench_run(executor: EpisodeExecutor, specs: tuple) -> tuple[int, int]:  # type: ignore[type-arg]
    records = list(map_episodes(specs, executor))
    failed = [r for r in records if not r.ok]
    if failed:
        sys.exit(f"bench_scaling: {len(failed)} episodes failed, e.g. {failed[0].spec.label}: {failed[0].error}")
    return sum(r.steps for r in records), len(records)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-workers", type=int, default=max(2, os.cpu_count() or 1))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--episodes", type=int, default=400, help="run_fast_many episodes (default 400)")
    ap.add_argument("--duration", type=float, default=120.0, help="seconds per run_fast_many episode")
    ap.add_argument("--bench-duration-s", type=float, default=60.0, help="limit per bench episode")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster")
    ap.add_argument("--quick", action="store_true", help="a smoke run: few episodes, 1 repeat")
    args = ap.parse_args(argv)
    if args.quick:
        args.repeats, args.episodes, args.duration, args.bench_duration_s = 1, 20, 10.0, 5.0
    if args.max_workers < 2 or args.repeats < 1 or args.episodes < 1:
        ap.error("--max-workers must be >= 2, --repeats and --episodes >= 1")
    counts = list(range(1, args.max_workers + 1))
    print(f"bench_scaling: {os.cpu_count()} CPUs, 1-min load average {os.getloadavg()[0]:.1f} before; "
          f"medians of {args.repeats} runs")  # fmt: skip

    world = load_world("scene1")
    lidar = LidarParams(rate_hz=10.0)  # the paper's sensor, every 0.1 s step
    specs = [
        FastEpisode(world, RobotParams(), lidar, DVWParams(side=world.side or "right"),
                    duration_s=args.duration, seed=i, stop_at_lap=False)
        for i in range(args.episodes)
    ]  # fmt: skip
    compiled_episode()
    run_fast_many(specs[:2], jobs=1)
    fast = _curve(
        {k: (lambda k=k: (sum(len(t) for t in run_fast_many(specs, jobs=k)), len(specs))) for k in counts},
        args.repeats,
    )
    ratios = {"run_fast_many": _print_curve(
        f"run_fast_many: {args.episodes} DVW episodes x {round(args.duration / 0.1)} steps, scene1",
        fast, fast[1][0],
    )}  # fmt: skip

    grid = build_grid(BENCH_WORLDS, controller_names(), ["paper-sim"], seed_list(2),
                      duration_s=args.bench_duration_s)  # fmt: skip
    warm_up(grid)
    executors: dict[int, EpisodeExecutor] = {1: SerialExecutor()}
    executors.update({k: ProcessPoolEpisodeExecutor(k) for k in counts[1:]})
    first = {k: _timed(lambda e=e: _bench_run(e, grid), _children_cpu_s)[0] for k, e in executors.items()}
    bench = _curve({k: (lambda e=e: _bench_run(e, grid)) for k, e in executors.items()}, args.repeats)
    for ex in executors.values():
        ex.close()
    serial_s = bench[1][0]
    ratios["bench pool"] = _print_curve(
        f"bench, process pool: {len(grid)} episodes ({', '.join(BENCH_WORLDS)} x every controller "
        f"x 2 seeds, <= {args.bench_duration_s:g} s); 1 = serial; 1st call: the pool starts",
        bench, serial_s, first,
    )  # fmt: skip

    if not args.no_dask:
        try:
            import distributed  # noqa: F401
        except ImportError:
            print("bench, Dask LocalCluster: skipped (pip install 'wallfollow[dask]')")
        else:
            dask: dict[int, Sample] = {}
            for k in counts:
                with DaskEpisodeExecutor.local(k) as ex:
                    # Every worker loads every controller's compiled episode before timing.
                    ex.client.run(warm_up, grid)

                    def workers_cpu(ex: DaskEpisodeExecutor = ex) -> float:
                        return sum(ex.client.run(_worker_cpu_s).values())

                    dask.update(_curve({k: lambda ex=ex: _bench_run(ex, grid)}, args.repeats, workers_cpu))
            # This process runs the client and the scheduler, the workers run the episodes.
            ratios["bench dask"] = _print_curve(
                "bench, Dask LocalCluster (k worker processes, 1 thread each; the scheduler in "
                "this process); x = vs serial", dask, serial_s,
            )  # fmt: skip
    print(f"1-min load average after: {os.getloadavg()[0]:.1f}")
    judged = [ratios.get(name) for name in TARGETED]
    ok = all(r is not None and r >= TARGET_2_WORKERS for r in judged)
    shown = ", ".join(
        f"{name} {r:.2f}x{'' if name in TARGETED else ' (shown, no target)'}"
        for name, r in ratios.items()
        if r is not None
    )
    print(f"target: 2 workers >= {TARGET_2_WORKERS}x one on {' and '.join(TARGETED)}: "
          f"{'met' if ok else 'NOT met'} ({shown})")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
