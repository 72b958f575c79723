"""A fast 2D simulator: worlds of walls, a ray-casting lidar, a differential-drive robot.

The public API the CLI, the benchmark and the adapters build on::

    from wallfollow.sim import load_world, Lidar, LidarParams, RobotParams, Simulation
    world = load_world("scene1")                 # a built-in name, a YAML world, or a map_server YAML
    lidar = Lidar(LidarParams.paper_sensor())    # 360 beams, 1 degree, 5 m
    trace = Simulation(world, RobotParams(), lidar, controller, rng=np.random.default_rng(0)).run(120.0)

``Stepper`` is the control step on its own (actuation, motion with collisions, contacts,
laps, scan timing), for front ends that run their own loop. The simulator knows no
controller: the compiled DVW episode, which composes the simulator's kernels with the
controller's, is ``wallfollow.runs.compiled``.
"""

from __future__ import annotations

from .lidar import Lidar, LidarParams
from .pose import Pose, as_pose
from .robot import RobotParams
from .simulation import Simulation
from .stepper import Stepper, StepResult
from .trace import Trace
from .world import World
from .world_loader import list_worlds, load_world

__all__ = [
    "Lidar",
    "LidarParams",
    "Pose",
    "RobotParams",
    "Simulation",
    "StepResult",
    "Stepper",
    "Trace",
    "World",
    "as_pose",
    "list_worlds",
    "load_world",
]
