"""Safety property: under every fault, the controller's command is finite and within
its limits.

Two levels. (1) Closed loop: short DVW episodes in built-in worlds with one to three
random faults (any kind, any parameters the fault accepts): every command of the trace
is finite, ``0 <= v <= v_max`` and ``|w|`` within the bound eq. (12) itself implies.
(2) Open loop: every registered controller fed messy scans (any lidar layout, NaN,
+-inf, zeros) through random scan faults: finite, ``0 <= v <= v_max``.

The yaw-rate bound of the paper's law: the least-squares line passes through the
centroid of the wall points, all closer than ``fit_range_m`` (R), so ``0 <= d <= R``
and ``|d1| <= max(d_w, R - d_w)``, ``|d1'| <= R``; ``|theta| < pi/2`` and
``|theta'| < pi``. Hence ``|dv| <= Kp_t pi/2 + Kd_t pi + Kp_d max(d_w, R - d_w) + Kd_d R``
and ``|w| = 2 |dv| / b``; the search arc turns at ``search_w_radps``.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import messy_scans

from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.control.registry import controller_names, make_controller
from wallfollow.sim.faults import (
    ActuationDelay,
    BeamDropout,
    BlindSector,
    FaultInjector,
    RangeNoise,
    ScanLatency,
    SpuriousReturns,
    StaleScans,
    WheelSlip,
)
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world

_WORLDS = {name: load_world(name) for name in ("scene2", "corridor", "u_turn", "pillar")}


def _unit(hi: float = 1.0) -> st.SearchStrategy[float]:
    return st.floats(0.0, hi, allow_nan=False)


def _time_or_inf(hi: float) -> st.SearchStrategy[float]:
    return st.one_of(st.floats(0.0, hi), st.just(math.inf))


SCAN_FAULTS = st.one_of(
    st.builds(RangeNoise, _unit(2.0)),
    st.builds(BeamDropout, _unit()),
    st.builds(BlindSector, _unit(2 * math.pi), st.floats(-math.pi, math.pi), st.sampled_from(("right", "left"))),
    st.builds(SpuriousReturns, _unit(), st.floats(0.01, 20.0)),
)
TIMING_FAULTS = st.one_of(
    st.builds(StaleScans, _time_or_inf(20.0), st.one_of(st.floats(0.05, 20.0), st.just(math.inf)),
              st.one_of(st.none(), st.floats(0.0, 5.0))),  # fmt: skip
    st.builds(ScanLatency, st.floats(0.0, 3.0)),
)
DRIVE_FAULTS = st.one_of(st.builds(ActuationDelay, st.floats(0.0, 2.0)), st.builds(WheelSlip, st.floats(0.0, 3.0)))
ANY_FAULT = st.one_of(SCAN_FAULTS, TIMING_FAULTS, DRIVE_FAULTS)


def dvw_w_bound_radps(p: DVWParams) -> float:
    """The largest ``|w|`` eq. (12) can give (module docstring)."""
    r = p.fit_range_m
    dv = (p.kp_theta * math.pi / 2 + p.kd_theta * math.pi + p.kp_d * max(p.d_wall_m, r - p.d_wall_m)
          + p.kd_d * r)  # fmt: skip
    return max(2.0 * dv / p.axle_m, p.search_w_radps)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    faults=st.lists(ANY_FAULT, min_size=1, max_size=3),
    world=st.sampled_from(sorted(_WORLDS)),
    side=st.sampled_from(("right", "left")),
    seed=st.integers(0, 2**32 - 1),
)
def test_dvw_commands_stay_finite_and_bounded_under_faults(faults, world, side, seed) -> None:
    params = DVWParams(v_max_mps=0.6, side=side)
    sim = Simulation(
        _WORLDS[world], RobotParams(delay_s=0.2, wheel_speed_max_mps=0.8, wheel_accel_max_mps2=1.0),
        Lidar(LidarParams(noise_sigma_m=0.02, rate_hz=5.5)), DVWController(params), scan_period_s=1 / 5.5,
        rng=np.random.default_rng(seed), side=side, faults=faults, stop_on_collision=False,
    )  # fmt: skip
    tr = sim.run(6.0)  # raises ValueError on a non-finite command
    assert np.isfinite(tr.v_cmd_mps).all() and np.isfinite(tr.w_cmd_radps).all()
    assert (tr.v_cmd_mps >= 0.0).all() and (tr.v_cmd_mps <= params.v_max_mps).all()
    assert (np.abs(tr.w_cmd_radps) <= dvw_w_bound_radps(params) + 1e-9).all()
    for name in ("x_m", "y_m", "yaw_rad", "v_mps", "w_radps", "s_m", "clearance_m"):
        assert np.isfinite(getattr(tr, name)).all(), name


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.sampled_from(controller_names()),
    scans=st.lists(messy_scans(), min_size=1, max_size=4),
    faults=st.lists(SCAN_FAULTS, min_size=1, max_size=3),
    side=st.sampled_from(("right", "left")),
    seed=st.integers(0, 2**32 - 1),
)
def test_every_controller_is_safe_on_faulted_messy_scans(name, scans, faults, side, seed) -> None:
    v_max = 0.6
    ctrl = make_controller(name, side=side, v_max_mps=v_max, axle_m=0.3, dt_s=0.1)
    inj = FaultInjector(faults, np.random.default_rng(seed), dt_s=0.1, axle_m=0.3)
    ctrl.reset()
    for k, scan in enumerate(scans * 2):  # twice: derivative terms see a history
        cmd = ctrl.compute_command(inj.on_step(inj.on_scan(scan), 0.1 * k))
        assert math.isfinite(cmd.v_mps) and math.isfinite(cmd.w_radps), (name, cmd)
        assert 0.0 <= cmd.v_mps <= v_max + 1e-12, (name, cmd)
