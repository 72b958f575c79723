"""Cost of a simulated step in a large occupancy map against scene1 (target: <= 3x), on
the plain loop and on the compiled episode, side by side in one process.

Run: ``.venv/bin/python benchmarks/bench_world_size.py [--map MAP.yaml [--start X,Y,YAW]]
[--duration 60] [--repeats 5] [--clock wall|cpu]``

The setting is ``bench_sweep.py``'s: the paper's sensor (360 beams, 1 degree, 5 m, no
noise) scanned every 0.1 s control step, the ideal robot of the paper's simulation, DVW
with the paper's parameters, ``stop_at_lap=False`` and ``stop_on_collision=False`` (every
episode runs its full duration, so each is a known number of steps); both paths run the
same episode, which gives the same trace on both.

The worlds:

* ``scene1``: the paper's 20 m x 12 m room, 8 segments;
* the map: by default a synthetic SLAM-like occupancy map built here (``slam_like_map``:
  a 30 m x 20 m floor of rooms, doorways and furniture at 5 cm cells, walls with ragged
  edges, as a SLAM map of a real building has), which ``maps.boundary_segments``
  turns into 3802 wall segments (its 7600 cell edges merged along grid lines, median
  length 0.05 m); ``--map`` takes any ROS map_server YAML
  instead (with ``--start X,Y,YAW`` when the file has no start pose).

Figures: each of the four cases (scene1 and the map, plain and fast) is timed in samples
of about 0.2 s (its episode run back to back as often as that takes), in ``--repeats``
interleaved rounds; the steps/s are the medians of the samples, and the per-step cost
ratio map / scene1 per path is the median of the rounds' ratios (each compares samples
taken moments apart, which factors out the machine's speed and most of its load).
Compilation happens before any timing (and is cached on disk afterwards).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.runs.compiled import compiled_episode, run_fast
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.solid_cells import SolidCells
from wallfollow.sim.world import World
from wallfollow.sim.world_loader import load_world

TARGET_RATIO = 3.0
DT_S = 0.1
PAPER_LIDAR = LidarParams(rate_hz=1.0 / DT_S)  # 360 beams, 1 degree, 5 m; every step
PAPER_ROBOT = RobotParams()
CELL_M = 0.05


# ---------------------------------------------------------------------- the synthetic map
def slam_like_map(seed: int = 0) -> World:
    """A 30 m x 20 m floor plan at 5 cm cells with SLAM-like ragged walls.

    Outer walls and room walls 3 cells thick with doorways, a few furniture blocks; then
    every cell on a wall's surface is flipped with probability 0.1 (free cells next to a
    wall become solid, solid surface cells become free), which makes the staircase edges
    a SLAM map has. The start (2 m, 1.2 m,
    heading +x) follows the bottom wall on the right and is kept clear.
    """
    rng = np.random.default_rng(seed)
    w, h = 600, 400  # cells
    solid = np.zeros((h, w), dtype=bool)  # row 0 = bottom (map order)

    def block(x0_m: float, y0_m: float, x1_m: float, y1_m: float) -> None:
        solid[
            round(y0_m / CELL_M) : round(y1_m / CELL_M), round(x0_m / CELL_M) : round(x1_m / CELL_M)
        ] = True

    t = 0.15
    block(0.0, 0.0, 30.0, t)
    block(0.0, 20.0 - t, 30.0, 20.0)
    block(0.0, 0.0, t, 20.0)
    block(30.0 - t, 0.0, 30.0, 20.0)
    # Room walls: a corridor along y = 8..11 m, rooms above and below, doorways 2 m wide.
    for x0, x1 in ((t, 5.0), (7.0, 13.0), (15.0, 23.0), (25.0, 30.0)):
        block(x0, 8.0, x1, 8.0 + t)
        block(x0, 11.0, x1, 11.0 + t)
    for x in (10.0, 20.0):
        block(x, t, x + t, 3.0)
        block(x, 5.0, x + t, 8.0)
        block(x, 11.0, x + t, 14.0)
        block(x, 16.0, x + t, 20.0)
    for x0, y0, x1, y1 in (
        (4.0, 4.0, 6.0, 5.0),
        (13.0, 13.0, 16.0, 14.0),
        (25.0, 3.0, 26.0, 6.0),
        (3.0, 15.0, 4.0, 16.0),
    ):
        block(x0, y0, x1, y1)
    # Ragged surfaces: flip cells on either side of every obstacle/free edge.
    pad = np.pad(solid, 1, constant_values=True)
    neighbour_solid = pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]
    neighbour_free = ~(pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:])
    surface = (solid & neighbour_free) | (~solid & neighbour_solid)
    flip = surface & (rng.random(solid.shape) < 0.1)
    ragged = solid ^ flip
    ragged[:2, :] = True  # the outer walls stay closed
    ragged[-2:, :] = True
    ragged[:, :2] = True
    ragged[:, -2:] = True
    sx, sy = 2.0, 1.2
    i0, j0 = round(sx / CELL_M), round(sy / CELL_M)
    ragged[j0 - 10 : j0 + 11, i0 - 10 : i0 + 11] = False
    cells = SolidCells(ragged, CELL_M)
    return World(
        segments=cells.boundary_segments(),
        name="slam-like",
        start=(sx, sy, 0.0),
        side="right",
        description="synthetic SLAM-like occupancy map, 30 m x 20 m, 5 cm cells",
        source="bench_world_size.slam_like_map",
        solid_cells=cells,
    )


def _parse_start(text: str) -> tuple[float, float, float]:
    parts = [float(v) for v in text.split(",")]
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected X,Y,YAW, got {text!r}")
    return parts[0], parts[1], parts[2]


# ---------------------------------------------------------------------- timing
SAMPLE_S = 0.2  # a timed sample runs episodes back to back for about this long


def _batch(run: Callable[[], int], clock: Callable[[], float]) -> Callable[[], int]:
    """``run`` repeated back to back often enough that one call takes about ``SAMPLE_S``
    (a scene1 episode on the fast path takes a few milliseconds, which one scheduler
    tick would blur); returns the steps of all of them."""
    t0 = clock()
    run()
    reps = max(1, math.ceil(SAMPLE_S / max(clock() - t0, 1e-6)))

    def batch() -> int:
        return sum(run() for _ in range(reps))

    return batch


def _rate(run: Callable[[], int], clock: Callable[[], float]) -> float:
    """Steps / seconds of one call of ``run`` (which returns its steps), by ``clock``."""
    t0 = clock()
    steps = run()
    return steps / (clock() - t0)


def _plain(world: World, duration_s: float) -> int:
    sim = Simulation(
        world,
        PAPER_ROBOT,
        Lidar(PAPER_LIDAR),
        DVWController(DVWParams(side=world.side or "right")),
        dt_s=DT_S,
        scan_period_s=PAPER_LIDAR.scan_period_s,
        rng=np.random.default_rng(0),
        stop_at_lap=False,
        stop_on_collision=False,
    )
    return len(sim.run(duration_s))


def _fast(world: World, duration_s: float) -> int:
    trace = run_fast(
        world,
        PAPER_ROBOT,
        PAPER_LIDAR,
        DVWParams(side=world.side or "right"),
        duration_s=duration_s,
        seed=0,
        dt_s=DT_S,
        stop_at_lap=False,
        stop_on_collision=False,
    )
    return len(trace)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", help="a ROS map_server YAML to use instead of the synthetic map")
    ap.add_argument(
        "--start", type=_parse_start, help="start pose X,Y,YAW for --map (metres, radians)"
    )
    ap.add_argument(
        "--duration", type=float, default=60.0, help="simulated seconds per episode (default 60)"
    )
    ap.add_argument(
        "--repeats", type=int, default=5, help="interleaved rounds, medians reported (default 5)"
    )
    ap.add_argument(
        "--clock",
        choices=("wall", "cpu"),
        default="wall",
        help="time by wall clock (default) or by this process's CPU time, which a machine "
        "shared with other jobs disturbs less",
    )
    args = ap.parse_args(argv)
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    if args.repeats < 1 or not args.duration > 0:
        ap.error("--repeats must be >= 1 and --duration > 0")

    scene1 = load_world("scene1")
    big = load_world(args.map, start=args.start) if args.map else slam_like_map()
    t0 = time.perf_counter()
    compiled_episode()
    _fast(scene1, 1.0)
    _fast(big, 1.0)
    _plain(big, 1.0)
    warm_s = time.perf_counter() - t0

    # Interleaved rounds: each times the four cases once, moments apart, so that a ratio
    # compares samples taken under the same load; the ratio is the median of the rounds'.
    cases = {
        (world.name, path): _batch(lambda w=world, f=f: f(w, args.duration), clock)
        for path, f in (("plain", _plain), ("fast", _fast))
        for world in (scene1, big)
    }
    samples: dict[tuple[str, str], list[float]] = {key: [] for key in cases}
    for _ in range(args.repeats):
        for key, run in cases.items():
            samples[key].append(_rate(run, clock))
    rates = {
        world.name: tuple(
            statistics.median(samples[world.name, path]) for path in ("plain", "fast")
        )
        for world in (scene1, big)
    }
    ratios = [
        statistics.median(
            a / b for a, b in zip(samples[scene1.name, path], samples[big.name, path], strict=True)
        )
        for path in ("plain", "fast")
    ]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    seg = big.segments
    lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    print("bench_world_size: DVW steps/s, paper sensor every 0.1 s step, paper-sim robot")
    print(
        f"  machine: {os.cpu_count()} CPUs, 1-min load average {load:.1f}; compile/cache load {warm_s:.1f} s"
    )
    print(
        f"  map: {big.name} ({big.source}), {big.num_segments} segments, "
        f"median length {np.median(lengths):.3f} m"
    )
    print(
        f"  {args.duration:g} s episodes (the same trace on both paths), back to back for "
        f"about {SAMPLE_S:g} s a sample; medians of {args.repeats} interleaved rounds, "
        f"{args.clock} time; a ratio is the median of the rounds' ratios"
    )
    print(f"  {'world':<12} {'segments':>8} {'plain steps/s':>14} {'fast steps/s':>14}")
    for world in (scene1, big):
        plain, fast = rates[world.name]
        print(f"  {world.name:<12} {world.num_segments:>8} {plain:>14,.0f} {fast:>14,.0f}")
    ratio_plain, ratio_fast = ratios
    print(f"  {'cost ratio':<12} {'map/scene1':>8} {ratio_plain:>13.1f}x {ratio_fast:>13.1f}x")
    ok = ratio_plain <= TARGET_RATIO and ratio_fast <= TARGET_RATIO
    print(f"  target <= {TARGET_RATIO:g}x on both paths: {'meets' if ok else 'MISSES'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
