"""wallfollow.sim's public names: what the simulator issue and the docs promise."""

import wallfollow.sim as sim

PROMISED = {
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
}


def test_all_is_the_promised_api() -> None:
    assert set(sim.__all__) == PROMISED
    for name in sim.__all__:
        assert getattr(sim, name) is not None


def test_scene1_scan_through_the_public_api() -> None:
    import numpy as np

    world = sim.load_world("scene1")
    scan = sim.Lidar(sim.LidarParams.paper_sensor()).scan(world, world.start, np.random.default_rng(0))
    assert scan.num_beams == 360
    # The start pose is 0.8 m from the followed (right) wall: the -90 degree beam sees it.
    assert abs(scan.range_at(-np.pi / 2) - 0.8) < 1e-9
