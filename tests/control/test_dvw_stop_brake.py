"""The stop brakes before it turns: v = 0 on the last moving command's wheel difference
for the steps the wheels take to stand, then the stop turn.

With a wheel acceleration limit, a stop that asks for the opposite turn at once spends
the wheels' limit on the turn: in the warehouse map (paper-robot, seed 1) the robot ran
on at about 0.4 m/s^2 into what stopped it. Holding the wheel difference changes both
wheels by the same amount, which the drive follows at its full deceleration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallfollow import DVWController, DVWParams
from wallfollow.control import dvw_core as core
from wallfollow.errors import ConfigError
from wallfollow.scan import LaserScan
from wallfollow.sim.robot import limit_wheel_accel


def _scan(extra: dict[float, float] | None = None, wall_m: float = 0.8) -> LaserScan:
    """A 1-degree scan of a right wall ``wall_m`` away, open ahead, plus ``extra`` returns."""
    angles = np.radians(np.arange(-180.0, 180.0, 1.0))
    s = np.sin(angles)
    with np.errstate(divide="ignore"):
        ranges = np.where(s < -1e-9, wall_m / -s, np.inf)
    for deg, r in (extra or {}).items():
        ranges[int(round(deg)) + 180] = r
    return LaserScan(angle_min_rad=-math.pi, angle_increment_rad=math.radians(1.0), ranges_m=ranges,
                     range_min_m=0.05, range_max_m=5.0)  # fmt: skip


def test_stop_brake_left_counts_from_the_last_moving_command() -> None:
    assert core.stop_brake_left(False, 0.5, 3.0, 6.0, 0.6) == 0.0  # released: no brake
    assert core.stop_brake_left(True, 0.6, 0.0, 6.0, 0.6) == 6.0  # from v_max: all steps
    assert core.stop_brake_left(True, 0.25, 0.0, 6.0, 0.6) == 3.0  # ceil(6 * 0.25 / 0.6)
    assert core.stop_brake_left(True, 0.0, 2.0, 6.0, 0.6) == 2.0  # standing: counts down
    assert core.stop_brake_left(True, 0.0, 0.0, 6.0, 0.6) == 0.0  # braked: the stop turn
    assert core.stop_brake_left(True, 0.6, 0.0, 0.0, 0.6) == 0.0  # paper-sim: turn at once


def _drive_then_block(params: DVWParams, steps: int) -> tuple[list, list]:  # type: ignore[type-arg]
    ctrl = DVWController(params)
    moving = [ctrl.compute_command(_scan(wall_m=1.5)) for _ in range(3)]  # too far: a right turn
    blocked = _scan({0.0: 0.25}, wall_m=1.5)
    return moving, [ctrl.compute_command(blocked) for _ in range(steps)]


def test_the_stop_holds_the_last_turn_at_v_0_then_turns_away() -> None:
    p = DVWParams(v_max_mps=0.6, stop_brake_steps=6)
    moving, stopped = _drive_then_block(p, 10)
    last = moving[-1]
    assert last.v_mps > 0.0 and last.w_radps < -p.stop_turn_w_radps  # turning toward the wall
    n = math.ceil(6 * last.v_mps / 0.6)
    assert 1 <= n <= 6
    for cmd in stopped[:n]:  # braking: in place, on the last command's wheel difference
        assert cmd.v_mps == 0.0 and cmd.mode == "stop-turn"
        assert cmd.w_radps == pytest.approx(last.w_radps, abs=1e-12)
    for cmd in stopped[n:]:  # then the stop turn: away from the right wall at the minimum rate
        assert cmd.v_mps == 0.0 and cmd.w_radps >= p.stop_turn_w_radps - 1e-12
    # without the brake the stop turns at once, as before
    _, at_once = _drive_then_block(DVWParams(v_max_mps=0.6), 1)
    assert at_once[0].v_mps == 0.0 and at_once[0].w_radps >= 0.5 - 1e-12


def test_the_brake_restarts_only_after_a_moving_command() -> None:
    p = DVWParams(v_max_mps=0.6, stop_brake_steps=6)
    ctrl = DVWController(p)
    blocked = _scan({0.0: 0.25})
    first = [ctrl.compute_command(blocked) for _ in range(12)]  # from rest: no brake at all
    assert all(c.v_mps == 0.0 and c.w_radps >= p.stop_turn_w_radps - 1e-12 for c in first)


def test_the_brake_command_decelerates_the_drive_at_its_full_rate() -> None:
    # Wheels at the last moving command (v 0.5 m/s, w -2.6 rad/s, axle 0.3 m), 1 m/s^2,
    # 0.1 s: the brake changes both wheels alike, the stop turn (+pi) mostly the turn.
    axle, step = 0.3, 0.1
    v, half = 0.5, 0.5 * -2.6 * axle
    wheels = (v - half, v + half)

    def decel(w_cmd: float) -> float:
        h = 0.5 * w_cmd * axle
        vl, vr = limit_wheel_accel(-h, h, *wheels, 1.0 * step)
        return (v - 0.5 * (vl + vr)) / step

    assert decel(-2.6) == pytest.approx(1.0)
    assert decel(math.pi) < 0.5


@pytest.mark.parametrize("bad", [-1, 2.5, True, "3", 10**9])
def test_a_bad_brake_names_its_field(bad: object) -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams(stop_brake_steps=bad)  # type: ignore[arg-type]
    assert err.value.field == "stop_brake_steps"
    assert DVWParams(stop_brake_steps=6).to_vector()[core.P_BRAKE_STEPS] == 6.0
