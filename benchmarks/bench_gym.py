"""Time WallFollow-v0 steps against the simulator's own loop on the same episode.

Run: ``.venv/bin/python benchmarks/bench_gym.py [--steps N] [--repeats R]``

Both sides drive scene 1 with the DVW controller for N control steps (paper-sim, no
lap end: the episode is cut at N steps): ``Simulation.run`` (the reference, timed in
the same process) and a ``WallFollowEnv`` loop of ``reset`` + N x (``compute_command``
on ``last_scan`` + ``step``), with and without the virtual-wall observation. Each figure
is the median over R repeats; the ratio env / Simulation factors out the machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

from wallfollow import DVWController
from wallfollow.envs import WallFollowEnv
from wallfollow.runs.profiles import get_profile
from wallfollow.sim.lidar import Lidar
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world


def _median_s(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm up: numba kernels, caches
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=500, help="control steps per run (default: 500)")
    p.add_argument("--repeats", type=int, default=7, help="repeats, the median is reported (default: 7)")
    args = p.parse_args(argv)
    prof = get_profile("paper-sim")
    world = load_world("scene1")
    duration = args.steps * prof.dt_s

    def simulation() -> None:
        ctrl = DVWController(prof.dvw_params("right"))
        Simulation(world, prof.robot, Lidar(prof.lidar), ctrl, dt_s=prof.dt_s, scan_period_s=prof.scan_period_s,
                   rng=np.random.default_rng(0), stop_at_lap=False).run(duration)

    def env_loop(observe_wall: bool) -> Callable[[], None]:
        env = WallFollowEnv(world, prof, observe_wall=observe_wall, time_limit_s=duration + 1.0)

        def run() -> None:
            ctrl = DVWController(prof.dvw_params("right"))
            env.reset(seed=0)
            for _ in range(args.steps):
                cmd = ctrl.compute_command(env.last_scan)
                env.step((cmd.v_mps, cmd.w_radps))

        return run

    ref = _median_s(simulation, args.repeats)
    rows = [("Simulation.run (reference)", ref)]
    rows.append(("WallFollowEnv, scan observation", _median_s(env_loop(False), args.repeats)))
    rows.append(("WallFollowEnv, scan + wall observation", _median_s(env_loop(True), args.repeats)))
    print(f"scene1, paper-sim, DVW, {args.steps} steps, median of {args.repeats}")
    for name, sec in rows:
        print(f"  {name:<40} {1e6 * sec / args.steps:8.1f} us/step  {args.steps / sec:8.0f} steps/s  "
              f"x{sec / ref:.2f} of Simulation")
    return 0


if __name__ == "__main__":
    sys.exit(main())
