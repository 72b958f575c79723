"""A fast 2D simulator: worlds of walls, a ray-casting lidar, a differential-drive robot.

The public API the CLI, the benchmark and the adapters build on::

    from wallfollow.sim import load_world, Lidar, LidarParams, RobotParams, Simulation
    world = load_world("scene1")                 # a built-in name, a YAML world, or a map_server YAML
    lidar = Lidar(LidarParams.paper_sensor())    # 360 beams, 1 degree, 5 m
    trace = Simulation(world, RobotParams(), lidar, controller, rng=np.random.default_rng(0)).run(120.0)

``run_fast`` runs a whole DVW episode in one compiled function (same trajectory as the
plain loop), ``run_fast_many`` many of them in parallel processes.
"""

from __future__ import annotations

from .fast import FastEpisode, run_fast, run_fast_many
from .lidar import Lidar, LidarParams
from .pose import Pose, as_pose
from .robot import RobotParams
from .simulation import Simulation, Trace
from .world import World
from .world_loader import list_worlds, load_world

__all__ = [
    "FastEpisode",
    "Lidar",
    "LidarParams",
    "Pose",
    "RobotParams",
    "Simulation",
    "Trace",
    "World",
    "as_pose",
    "list_worlds",
    "load_world",
    "run_fast",
    "run_fast_many",
]
