"""The stop's drive model: the controller replays its own commands through the drive's
delay and wheel limits, brakes against the wheel speeds it predicts (v = 0 on their
difference, both wheels slowing alike at the acceleration limit) and stops when the path
the body sweeps while it brakes reaches a return.

In the warehouse map (paper-robot, seed 1) a stop that asked for the opposite turn at once
spent the wheels' limit on the turn and the robot ran on at about 0.4 m/s^2; braking on
the last command's turn instead reversed wheels that, behind the delay, still turned the
other way (a held-out bench room, seed 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallfollow import DVWController, DVWParams
from wallfollow.control import dvw_core as core
from wallfollow.errors import ConfigError
from wallfollow.scan import LaserScan
from wallfollow.sim.robot import actuate

DRIVE = {"drive_delay_s": 0.2, "wheel_speed_max_mps": 0.8, "wheel_accel_max_mps2": 1.0, "control_period_s": 0.1}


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


def test_the_model_drives_the_wheels_the_simulated_drive_drives() -> None:
    p = DVWParams(v_max_mps=0.6, **DRIVE)
    pvec, state = p.to_vector().tolist(), core.new_state()
    fifo, head, wheels = np.zeros((p.drive_delay_steps, 2)), 0, np.zeros(2)
    rng = np.random.default_rng(0)
    for _ in range(60):
        v, w = float(rng.uniform(0.0, 0.6)), float(rng.uniform(-3.0, 3.0))
        predicted = core.drive_predict(state, pvec)  # what the command issued now meets
        ahead = [fifo.copy(), head, wheels.copy()]
        for _ in range(p.drive_delay_steps):  # the simulated drive, fed zeros after the delay
            _, _, ahead[1] = actuate(0.0, 0.0, ahead[0], ahead[1], ahead[2], 0.3, 0.8, 0.1, 0.0, rng)
        assert predicted == pytest.approx(tuple(ahead[2]), abs=1e-12)
        core.drive_record(state, pvec, v, w)
        _, _, head = actuate(v, w, fifo, head, wheels, 0.3, 0.8, 0.1, 0.0, rng)
        assert (state[core.S_WHEEL_L], state[core.S_WHEEL_R]) == pytest.approx(tuple(wheels), abs=1e-12)


def _drive_then_block(params: DVWParams, steps: int) -> tuple[list, list]:  # type: ignore[type-arg]
    ctrl = DVWController(params)
    moving = [ctrl.compute_command(_scan(wall_m=1.5)) for _ in range(6)]  # too far: a right turn
    blocked = _scan({0.0: 0.25}, wall_m=1.5)
    return moving, [ctrl.compute_command(blocked) for _ in range(steps)]


def test_the_stop_brakes_on_the_predicted_wheels_then_turns_away() -> None:
    p = DVWParams(v_max_mps=0.6, **DRIVE)
    moving, stopped = _drive_then_block(p, 14)
    assert moving[-1].v_mps > 0.0 and moving[-1].w_radps < -p.stop_turn_w_radps  # turning toward the wall
    # replay the commands: the wheels each stop command meets, two steps later
    state, pvec = core.new_state(), p.to_vector().tolist()
    for cmd in moving:
        core.drive_record(state, pvec, cmd.v_mps, cmd.w_radps)
    braking = 0
    for cmd in stopped:
        left, right = core.drive_predict(state, pvec)
        assert cmd.v_mps == 0.0 and cmd.mode == "stop-turn"
        if left + right > 0.0:  # the wheels still move: their difference, at v = 0
            braking += 1
            assert cmd.w_radps == pytest.approx((right - left) / 0.3, abs=1e-12)
        else:  # standing: the stop turn, away from the right wall at the minimum rate
            assert cmd.w_radps >= p.stop_turn_w_radps - 1e-12
        core.drive_record(state, pvec, cmd.v_mps, cmd.w_radps)
    assert 3 <= braking <= 2 + 6  # the delay, then at most 0.6 m/s at 1 m/s^2
    assert stopped[-1].w_radps >= p.stop_turn_w_radps - 1e-12
    # without a drive model the stop turns at once
    _, at_once = _drive_then_block(DVWParams(v_max_mps=0.6), 1)
    assert at_once[0].v_mps == 0.0 and at_once[0].w_radps >= 0.5 - 1e-12


def test_a_stop_from_rest_turns_at_once() -> None:
    p = DVWParams(v_max_mps=0.6, **DRIVE)
    ctrl = DVWController(p)
    first = [ctrl.compute_command(_scan({0.0: 0.25})) for _ in range(12)]
    assert all(c.v_mps == 0.0 and c.w_radps >= p.stop_turn_w_radps - 1e-12 for c in first)


def _turning_state(p: DVWParams, v: float, w: float) -> list[float]:
    state, pvec = core.new_state(), p.to_vector().tolist()
    for _ in range(20):
        core.drive_record(state, pvec, v, w)
    return state


def test_the_swept_path_sees_a_return_the_turn_carries_the_body_onto() -> None:
    # Turning right at 2.6 rad/s at 0.5 m/s (2.3 at 0.45 within the wheel limit): a return
    # 0.2 m ahead and 0.3 m right is outside the straight corridor (0.25 m), but the arc and
    # the brake carry the body to about (0.17, -0.11), within 0.25 m of it.
    p = DVWParams(v_max_mps=0.6, **DRIVE)
    pvec = p.to_vector().tolist()
    state = _turning_state(p, 0.5, -2.6)
    angles = [math.radians(a) for a in range(-89, 90)]
    idx = list(range(len(angles)))
    cos_sin = [math.cos(a) for a in angles] + [math.sin(a) for a in angles]

    def blocked(x: float, y: float, v: float = 0.5, w: float = -2.6) -> bool:
        r, a = math.hypot(x, y), math.degrees(math.atan2(y, x))
        ranges = [math.inf] * len(angles)
        ranges[int(round(a)) + 89] = r
        assert not core.body_blocked(ranges, 0.05, 5.0, idx, cos_sin, 0, 0.3, 0.0)
        return core.swept_path_blocked(ranges, 0.05, 5.0, idx, cos_sin, 0, 0.25, state, pvec, v, w)

    assert blocked(0.2, -0.3)
    assert not blocked(0.2, 0.3)  # the mirrored return: the turn takes the body away from it
    state = _turning_state(p, 0.5, 0.0)
    assert not blocked(0.2, -0.3, w=0.0)  # driving straight it passes beside the body


def test_paper_defaults_have_no_drive_model() -> None:
    p = DVWParams()
    assert p.drive_delay_steps == 0 and math.isinf(p.wheel_step_change_mps)
    v = p.to_vector()
    assert v[core.P_DELAY_STEPS] == 0.0 and math.isinf(v[core.P_WHEEL_MAX]) and math.isinf(v[core.P_WHEEL_CHANGE])
    q = DVWParams(**DRIVE)
    assert q.drive_delay_steps == 2 and q.wheel_step_change_mps == pytest.approx(0.1)
    assert DVWParams(wheel_accel_max_mps2=None).wheel_accel_max_mps2 == math.inf


@pytest.mark.parametrize(
    ("field", "bad"),
    [("drive_delay_s", -0.1), ("drive_delay_s", 1.1), ("wheel_accel_max_mps2", 0.0), ("wheel_speed_max_mps", -1.0),
     ("control_period_s", 0.0), ("control_period_s", math.inf), ("wheel_accel_max_mps2", "fast")],
)  # fmt: skip
def test_a_bad_drive_model_names_its_field(field: str, bad: object) -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams(**{field: bad})  # type: ignore[arg-type]
    assert err.value.field == field


def test_a_delay_of_too_many_tiny_steps_names_the_delay() -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams(drive_delay_s=1.0, control_period_s=1e-300)
    assert err.value.field == "drive_delay_s"
    assert DVWParams(drive_delay_s=1.0, control_period_s=0.1).drive_delay_steps == core.MAX_DRIVE_DELAY_STEPS
