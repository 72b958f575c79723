"""Regenerate the golden trajectories ``tests/golden/trajectory_<name>.csv`` + ``.json``.

Run ``.venv/bin/python tests/golden/make_trajectories.py --force`` from the repository
root after a deliberate change to the robot, the simulation loop, the lidar, the DVW
controller or the worlds, and review the diff before committing it (without ``--force``
it refuses to overwrite existing files).

Each scenario is one DVW episode of the plain simulation loop up to its first lap. The
CSV is ``Trace.write_csv`` (every per-step column); the JSON holds ``Trace.meta()`` and a
digest of the world's geometry, so ``tests/sim/test_simulation.py`` can tell a changed
world from changed dynamics. The scenarios draw no random numbers (numpy does not
promise the same ``Generator`` stream across versions; determinism under noise is
tested directly in ``test_simulation.py`` and ``tests/runs/test_compiled.py``):

* ``scene1_paper_sim``: the paper's simulation: 360-beam 1-degree 5 m lidar every
  0.1 s step, ideal robot, v_max 1 m/s;
* ``scene2_robot_limits``: the robot conditions without noise: 5.5 Hz lidar (scans
  reused by the 10 Hz loop, taken mid-step), 12 m range, 0.2 s actuation delay, wheels
  limited to 0.8 m/s and 1 m/s^2, v_max 0.6 m/s, around scene 2's obstacles.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.trace import Trace
from wallfollow.sim.world import World
from wallfollow.sim.world_loader import load_world

HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Scenario:
    world: str
    robot: RobotParams
    lidar: LidarParams
    dvw: dict[str, Any] = field(default_factory=dict)
    duration_s: float = 400.0
    dt_s: float = 0.1
    seed: int = 0


SCENARIOS: dict[str, Scenario] = {
    "scene1_paper_sim": Scenario(
        world="scene1",
        robot=RobotParams(),
        lidar=LidarParams(rate_hz=10.0),
        dvw={"v_max_mps": 1.0},
        duration_s=300.0,
    ),
    "scene2_robot_limits": Scenario(
        world="scene2",
        robot=RobotParams(wheel_speed_max_mps=0.8, wheel_accel_max_mps2=1.0, delay_s=0.2),
        lidar=LidarParams(rate_hz=5.5, range_min_m=0.15, range_max_m=12.0),
        dvw={"v_max_mps": 0.6},
        duration_s=400.0,
    ),
}


def world_digest(world: World) -> str:
    """sha256 of the world's segments, circles, start and side."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(world.segments, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(world.circles, dtype=np.float64).tobytes())
    h.update(repr((tuple(world.start) if world.start else None, world.side)).encode())
    return h.hexdigest()


def setup(name: str) -> tuple[World, Scenario, DVWParams]:
    sc = SCENARIOS[name]
    world = load_world(sc.world)
    dvw = DVWParams(side=world.side or "right", **sc.dvw)
    return world, sc, dvw


def simulate(name: str) -> Trace:
    """The scenario's episode with the plain simulation loop."""
    world, sc, dvw = setup(name)
    return Simulation(
        world,
        sc.robot,
        Lidar(sc.lidar),
        DVWController(dvw),
        dt_s=sc.dt_s,
        scan_period_s=sc.lidar.scan_period_s,
        rng=np.random.default_rng(sc.seed),
        side=dvw.side,
        d_wall_m=dvw.d_wall_m,
    ).run(sc.duration_s)


def paths(name: str) -> tuple[Path, Path]:
    return HERE / f"trajectory_{name}.csv", HERE / f"trajectory_{name}.json"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Regenerate the golden trajectories.")
    ap.add_argument("--force", action="store_true", help="overwrite existing golden files")
    ap.add_argument("names", nargs="*", help=f"scenarios (default all: {', '.join(SCENARIOS)})")
    args = ap.parse_args(argv)
    names = args.names or list(SCENARIOS)
    for name in names:
        if name not in SCENARIOS:
            ap.error(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
        csv_path, json_path = paths(name)
        if not args.force and (csv_path.exists() or json_path.exists()):
            print(f"{csv_path.name} exists; pass --force to overwrite", file=sys.stderr)
            return 1
    for name in names:
        csv_path, json_path = paths(name)
        trace = simulate(name)
        world, _, _ = setup(name)
        trace.write_csv(csv_path, overwrite=True)
        meta = {"world_digest": world_digest(world), **trace.meta()}
        json_path.write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
        print(f"{csv_path.name}: {len(trace)} steps, end {trace.end_reason}, lap {trace.lap_time_s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
