"""wallfollow.sim's public names: what the simulator issue and the docs promise."""

import importlib
import inspect
import types

import wallfollow.sim as sim

# name -> (the module that defines it, a class or a function)
PROMISED = {
    "Lidar": ("wallfollow.sim.lidar", type),
    "LidarParams": ("wallfollow.sim.lidar", type),
    "Pose": ("wallfollow.sim.pose", type),
    "RobotParams": ("wallfollow.sim.robot", type),
    "Simulation": ("wallfollow.sim.simulation", type),
    "StepResult": ("wallfollow.sim.stepper", type),
    "Stepper": ("wallfollow.sim.stepper", type),
    "Trace": ("wallfollow.sim.trace", type),
    "World": ("wallfollow.sim.world", type),
    "as_pose": ("wallfollow.sim.pose", types.FunctionType),
    "list_worlds": ("wallfollow.sim.world_loader", types.FunctionType),
    "load_world": ("wallfollow.sim.world_loader", types.FunctionType),
}


def test_all_is_the_promised_api() -> None:
    assert sorted(sim.__all__) == sorted(PROMISED)
    for name, (module, kind) in PROMISED.items():
        obj = getattr(sim, name)
        # the very object its module defines (not a copy, a wrapper or a same-named stand-in)
        assert obj is getattr(importlib.import_module(module), name), name
        assert obj.__module__ == module and obj.__name__ == name, name
        assert isinstance(obj, kind), name
        assert inspect.getdoc(obj), f"{name} has no docstring"


def test_the_public_names_are_all_there_is() -> None:
    # Everything public in the package is either in __all__ or one of its submodules.
    public = {n for n in vars(sim) if not n.startswith("_") and n != "annotations"}
    modules = {n for n in public if isinstance(getattr(sim, n), types.ModuleType)}
    assert public - modules == set(sim.__all__)


def test_the_small_helpers_do_what_the_docs_say() -> None:
    assert sim.as_pose((1, 2, 3)) == sim.Pose(1.0, 2.0, 3.0)
    names = [name for name, _ in sim.list_worlds()]
    assert {"scene1", "scene2", "corridor"} <= set(names) and names == sorted(names)
    assert isinstance(sim.load_world("scene1"), sim.World)


def test_scene1_scan_through_the_public_api() -> None:
    import numpy as np

    world = sim.load_world("scene1")
    scan = sim.Lidar(sim.LidarParams.paper_sensor()).scan(world, world.start, np.random.default_rng(0))
    assert scan.num_beams == 360
    # The start pose is 0.8 m from the followed (right) wall: the -90 degree beam sees it.
    assert abs(scan.range_at(-np.pi / 2) - 0.8) < 1e-9
