"""The closed-loop run the dvw-plus tests share: one paper-sim episode of a strategy set in
a world built by the test, following the right wall, seed 0."""

from __future__ import annotations

import numpy as np

from wallfollow.control import strategies as st
from wallfollow.control.dvw_plus import DVWPlusController
from wallfollow.runs.profiles import get_profile
from wallfollow.sim import Lidar, Simulation, World
from wallfollow.sim.trace import Trace

PROFILE = get_profile("paper-sim")


def run_dvw_plus(
    world: World, strategies: st.Strategies, start: tuple[float, float, float], duration_s: float, **params: float
) -> Trace:
    """The trace of ``duration_s`` seconds from ``start`` with paper-sim's DVWParams and ``params``."""
    p = PROFILE.dvw_params("right", params)
    sim = Simulation(
        world, PROFILE.robot, Lidar(PROFILE.lidar), DVWPlusController(p, strategies, dt_s=PROFILE.dt_s),
        dt_s=PROFILE.dt_s, scan_period_s=PROFILE.scan_period_s, rng=np.random.default_rng(0),
        start=start, side="right", d_wall_m=p.d_wall_m,
    )  # fmt: skip
    return sim.run(duration_s)
