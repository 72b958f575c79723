"""Simulated steps per second of DVW episodes: the plain loop, the compiled episode, and
the compiled episode on a process pool (target: >= 200,000 steps/s on 2 cores).

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--jobs 2] [--episodes 200] [--repeats 5]``

The setting is the issue's: the paper's sensor (360 beams, 1 degree, 5 m, no noise)
scanned every control step, dt 0.1 s, the ideal robot of the paper's simulation, DVW
with the paper's parameters, in ``scene1``. Every episode runs its full duration
(``stop_at_lap=False``: the robot keeps lapping), so each one is a known number of steps.

* **plain**: ``Simulation(...).run`` (the Python loop calling the Python robot, lap and
  DVW functions and the compiled lidar kernel), one process;
* **fast**: ``run_fast`` (the whole episode in one compiled function), one process;
* **sweep**: ``run_fast_many`` over ``--episodes`` episodes with ``--jobs`` processes,
  timed from the call to the last trace back in the parent (pool start-up and shipping
  the traces back included).

Each figure is the median over ``--repeats`` runs; the ratios are against the plain loop
measured in the same process, which factors out most of the machine's speed. A short
table gives the compiled rate in other worlds and with the paper-robot profile (5.5 Hz
noisy lidar under a 10 Hz loop, delay, wheel limits, slip). Compilation happens before
any timing (and is cached on disk afterwards).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.runs.compiled import FastEpisode, compiled_episode, run_fast, run_fast_many
from wallfollow.runs.profiles import get_profile
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world

TARGET_STEPS_PER_S = 200_000
DT_S = 0.1
PAPER_LIDAR = LidarParams(rate_hz=1.0 / DT_S)  # 360 beams, 1 degree, 5 m; every step
PAPER_ROBOT = RobotParams()  # the paper's simulation: no limits, no delay


def _median_rate(run: Callable[[], int], repeats: int) -> float:
    """Median over ``repeats`` of steps / wall seconds of ``run()`` (returns its steps)."""
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        steps = run()
        rates.append(steps / (time.perf_counter() - t0))
    return statistics.median(rates)


def _sweep_rates(specs: list[FastEpisode], jobs: int, repeats: int) -> tuple[float, float, float]:
    """Medians of: wall-clock steps/s of ``run_fast_many``, steps per CPU-second (the
    workers, counted once the pool has reaped them, plus this process), and CPUs in use
    on average (CPU seconds / wall seconds)."""
    wall, cpu, busy = [], [], []
    for _ in range(repeats):
        children0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        own0 = time.process_time()
        t0 = time.perf_counter()
        steps = sum(len(t) for t in run_fast_many(specs, jobs=jobs))
        elapsed = time.perf_counter() - t0
        children1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        used = (
            children1.ru_utime - children0.ru_utime + children1.ru_stime - children0.ru_stime
            + time.process_time() - own0
        )
        wall.append(steps / elapsed)
        cpu.append(steps / used)
        busy.append(used / elapsed)
    return statistics.median(wall), statistics.median(cpu), statistics.median(busy)


def _plain(world, duration_s: float, seed: int) -> int:
    dvw = DVWParams(side=world.side or "right")
    sim = Simulation(
        world,
        PAPER_ROBOT,
        Lidar(PAPER_LIDAR),
        DVWController(dvw),
        dt_s=DT_S,
        scan_period_s=PAPER_LIDAR.scan_period_s,
        rng=np.random.default_rng(seed),
        stop_at_lap=False,
    )
    return len(sim.run(duration_s))


def _fast(world, duration_s: float, seed: int, robot=PAPER_ROBOT, lidar=PAPER_LIDAR, v_max=1.0) -> int:
    dvw = DVWParams(side=world.side or "right", v_max_mps=v_max)
    trace = run_fast(world, robot, lidar, dvw, duration_s=duration_s, seed=seed, dt_s=DT_S, stop_at_lap=False)
    return len(trace)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2, help="worker processes of the sweep (default 2)")
    ap.add_argument("--episodes", type=int, default=200, help="episodes per sweep (default 200)")
    ap.add_argument("--duration", type=float, default=120.0, help="simulated seconds per episode (default 120)")
    ap.add_argument("--repeats", type=int, default=5, help="repeats per figure, median reported (default 5)")
    args = ap.parse_args(argv)
    if args.jobs < 1 or args.episodes < 1 or args.repeats < 1 or not args.duration > 0:
        ap.error("--jobs, --episodes, --repeats must be >= 1 and --duration > 0")

    world = load_world("scene1")
    t0 = time.perf_counter()
    compiled_episode()
    _fast(world, 1.0, 0)
    warm_s = time.perf_counter() - t0

    steps = round(args.duration / DT_S)
    plain = _median_rate(lambda: _plain(world, args.duration, 0), args.repeats)
    fast = _median_rate(lambda: _fast(world, args.duration, 0), args.repeats)
    specs = [
        FastEpisode(
            world,
            PAPER_ROBOT,
            PAPER_LIDAR,
            DVWParams(side=world.side or "right"),
            duration_s=args.duration,
            seed=i,
            stop_at_lap=False,
        )
        for i in range(args.episodes)
    ]
    sweep, per_core, busy = _sweep_rates(specs, args.jobs, args.repeats)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")  # includes this run
    print("bench_sweep: DVW episodes in scene1, paper sensor every 0.1 s step, paper-sim robot")
    print(f"  machine: {os.cpu_count()} CPUs, 1-min load average {load:.1f}; compile/cache load {warm_s:.1f} s")
    print(f"  {steps} steps per episode, median of {args.repeats} runs")
    print(f"  {'path':<34} {'steps/s':>12} {'x plain':>9}")
    print(f"  {'plain loop (1 process)':<34} {plain:>12,.0f} {1.0:>9.1f}")
    print(f"  {'fast episode (1 process)':<34} {fast:>12,.0f} {fast / plain:>9.1f}")
    label = f"fast sweep ({args.episodes} episodes, {args.jobs} jobs)"
    print(f"  {label:<34} {sweep:>12,.0f} {sweep / plain:>9.1f}")
    print(f"  {'  per CPU-second of the sweep':<34} {per_core:>12,.0f}   (steps / CPU time of workers + parent)")
    print(f"  the sweep kept {busy:.2f} CPUs busy on average for its {args.jobs} jobs")
    verdict = "meets" if sweep >= TARGET_STEPS_PER_S else "MISSES"
    print(f"  target >= {TARGET_STEPS_PER_S:,} steps/s on {args.jobs} jobs (wall clock): {verdict}")
    if busy < 0.9 * min(args.jobs, os.cpu_count() or 1):
        print(f"  note: other processes took part of the cores; {args.jobs} jobs with a core each "
              f"would give about {args.jobs * per_core:,.0f} steps/s (an estimate from the CPU time)")

    robot_profile = get_profile("paper-robot")
    print("  fast episode (1 process) elsewhere, steps/s:")
    for name in ("scene1", "scene2", "office", "corridor"):
        w = load_world(name)
        sim_rate = _median_rate(lambda w=w: _fast(w, args.duration, 0), args.repeats)
        rob_rate = _median_rate(
            lambda w=w: _fast(w, args.duration, 0, robot_profile.robot, robot_profile.lidar, robot_profile.v_max_mps),
            args.repeats,
        )
        print(f"    {name:<10} {w.num_segments:>4} segments, {w.circles.shape[0]:>2} circles: "
              f"paper-sim {sim_rate:>10,.0f}   paper-robot {rob_rate:>10,.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
