"""Stalled lidar: the simulated robot runs DVW through the ROS nodes' own ``SafetyGate``
(its ``Watchdog``), the scan stream freezes for good (``StaleScans(inf)``), and the
robot must come to a stop within the timeout without touching anything.

``GatedController`` is what the nodes do, on the simulator's clock: a new scan object
goes to ``gate.on_scan``, a step without one to ``gate.on_timer`` (the nodes' timer),
and the twist of the last call that had one stands in between, as ``cmd_vel`` does on a
real base. The bounds are the gate's and the robot's own numbers: the zero twist is
commanded no later than ``scan_timeout_s`` plus one control step after the last fresh
scan; the wheels are at rest one actuation delay plus the braking time at the wheel
acceleration limit after that.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallfollow.adapters.safety import SafetyGate
from wallfollow.control.dvw import DVWController
from wallfollow.control.protocol import Command
from wallfollow.runs.profiles import paper_robot
from wallfollow.sim.faults import StaleScans
from wallfollow.sim.lidar import Lidar
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world

TIMEOUT_S = 0.5


class GatedController:
    """A ``Controller`` that runs another through ``SafetyGate`` like the ROS nodes."""

    def __init__(self, gate: SafetyGate, dt_s: float, axle_m: float) -> None:
        self.gate = gate
        self.dt_s = dt_s
        self.axle_m = axle_m
        self.k = 0
        self.last_scan = None
        self.timeouts: list[float] = []

    def reset(self) -> None:
        self.k = 0
        self.last_scan = None
        self.gate.controller.reset()

    def compute_command(self, scan) -> Command:
        now = self.k * self.dt_s
        self.k += 1
        if scan is not self.last_scan:
            self.last_scan = scan
            step = self.gate.on_scan(scan, now)
        else:
            step = self.gate.on_timer(now)
        self.timeouts += [e.time_s for e in step.events if e.kind == "scan-timeout"]
        twist = self.gate.last_twist  # the twist on cmd_vel now (None from the gate: unchanged)
        mode = "timeout" if self.gate.timed_out else (step.command.mode if step.command else "between-scans")
        return Command.from_v_w(twist.linear_x_mps, twist.angular_z_radps, self.axle_m, mode)


@pytest.mark.parametrize(("world", "stall_s", "seed"), [
    ("scene2", 12.0, 0), ("scene2", 31.3, 1), ("scene2", 47.9, 2), ("scene1", 25.0, 3), ("u_turn", 18.2, 4),
])  # fmt: skip
def test_stalled_lidar_stops_within_the_timeout_without_contact(world, stall_s, seed) -> None:
    prof = paper_robot()
    w = load_world(world)
    params = prof.dvw_params(w.side or "right")
    gate = SafetyGate(DVWController(params), v_max_mps=params.v_max_mps, scan_timeout_s=TIMEOUT_S)
    ctrl = GatedController(gate, prof.dt_s, prof.robot.axle_m)
    sim = Simulation(
        w, prof.robot, Lidar(prof.lidar), ctrl, dt_s=prof.dt_s, scan_period_s=prof.scan_period_s,
        rng=np.random.default_rng(seed), stop_at_lap=False,
        faults=[StaleScans(duration_s=math.inf, interval_s=math.inf, first_s=stall_s)],
    )  # fmt: skip
    tr = sim.run(stall_s + 6.0)
    assert tr.collisions == () and tr.end_reason == "duration"
    # The robot was really driving when the lidar stalled.
    before = (tr.t_s > stall_s - 2.0) & (tr.t_s < stall_s)
    assert tr.v_mps[before].max() > 0.1
    last_scan_s = float(np.nanmax(tr.scan_stamp_s))
    # (a scan is handed on at the first control step after it: up to one period + one step)
    assert stall_s - prof.scan_period_s - prof.dt_s - 1e-9 < last_scan_s <= stall_s + 1e-9
    # The gate raised the timeout once, within the timeout plus one control step.
    assert len(ctrl.timeouts) == 1
    assert TIMEOUT_S <= ctrl.timeouts[0] - last_scan_s <= TIMEOUT_S + prof.dt_s + 1e-9
    zero_cmd = tr.t_s >= last_scan_s + TIMEOUT_S + prof.dt_s + 1e-9
    assert (tr.v_cmd_mps[zero_cmd] == 0.0).all() and (tr.w_cmd_radps[zero_cmd] == 0.0).all()
    # The wheels follow: delay, then braking at the acceleration limit from at most the
    # wheel speed limit.
    rp = prof.robot
    brake_s = rp.wheel_speed_max_mps / rp.wheel_accel_max_mps2
    at_rest_s = last_scan_s + TIMEOUT_S + prof.dt_s + rp.delay_s + brake_s + prof.dt_s
    rest = tr.t_s >= at_rest_s
    assert rest.sum() > 10
    assert (tr.v_mps[rest] == 0.0).all() and (tr.w_radps[rest] == 0.0).all()
    assert np.ptp(tr.x_m[rest]) == 0.0 and np.ptp(tr.y_m[rest]) == 0.0
    assert tr.clearance_m.min() > 0.0
