"""The run profiles: the paper's values, validation, and how DVW parameters are merged."""

from __future__ import annotations

import dataclasses
import json
import math
import pickle

import pytest

from wallfollow.control.dvw import DVWParams
from wallfollow.errors import ConfigError
from wallfollow.runs.metrics import json_safe
from wallfollow.runs.profiles import (
    PROFILES,
    Profile,
    body_stop_lead_s,
    drive_model,
    get_profile,
    profile_names,
)


def test_names_and_descriptions_listed_without_building():
    assert profile_names() == ("paper-sim", "paper-robot")
    for name, (description, builder) in PROFILES.items():
        assert description and callable(builder)
        assert get_profile(name).description == description


def test_paper_sim_is_the_papers_simulation():
    p = get_profile("paper-sim")
    assert p.name == "paper-sim"
    assert p.v_max_mps == 1.0
    assert p.dt_s == 0.1
    assert p.scan_period_s == pytest.approx(0.1)  # a scan every control step
    assert p.lidar.num_beams == 360
    assert p.lidar.angle_increment_rad == pytest.approx(math.radians(1.0))
    assert p.lidar.range_max_m == 5.0
    assert p.lidar.noise_sigma_m == 0.0 and p.lidar.dropout_prob == 0.0
    assert p.robot.axle_m == 0.3
    assert p.robot.delay_s == 0.0 and p.robot.slip_sigma == 0.0
    assert math.isinf(p.robot.wheel_speed_max_mps) and math.isinf(p.robot.wheel_accel_max_mps2)


def test_paper_robot_is_the_papers_experiment():
    p = get_profile("paper-robot")
    assert p.v_max_mps == 0.6
    assert p.dt_s == 0.1
    assert p.scan_period_s == pytest.approx(1.0 / 5.5)
    assert p.scan_period_s > p.dt_s  # the controller reuses scans
    assert p.robot.delay_s > 0.0
    assert math.isfinite(p.robot.wheel_accel_max_mps2) and math.isfinite(p.robot.wheel_speed_max_mps)
    assert p.robot.wheel_speed_max_mps >= p.v_max_mps  # the top speed itself is reachable
    assert p.lidar.noise_sigma_m > 0.0
    assert p.lidar.range_min_m == 0.15 and p.lidar.range_max_m == 12.0  # RPLIDAR A1M8 datasheet


def test_unknown_profile_names_the_field_and_the_choices():
    with pytest.raises(ConfigError) as err:
        get_profile("paper-simulation")
    assert err.value.field == "profile"
    assert "paper-sim" in str(err.value) and "paper-robot" in str(err.value)


def test_profile_is_picklable_and_frozen():
    p = get_profile("paper-robot")
    q = pickle.loads(pickle.dumps(p))
    assert q == p
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.dt_s = 0.2  # type: ignore[misc]


@pytest.mark.parametrize("field,value", [("dt_s", 0.0), ("dt_s", math.nan), ("v_max_mps", -1.0), ("v_max_mps", "fast")])
def test_bad_values_are_rejected(field, value):
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(get_profile("paper-sim"), **{field: value})
    assert err.value.field == field


def test_overrides_may_not_shadow_the_profile_fields():
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(get_profile("paper-sim"), dvw_overrides=(("v_max_mps", 2.0),))
    assert err.value.field == "dvw_overrides.v_max_mps"


def test_dvw_params_layering():
    robot = get_profile("paper-robot")
    base = robot.dvw_params("left")
    assert base.v_max_mps == 0.6 and base.side == "left" and base.axle_m == robot.robot.axle_m
    assert base.kp_d == 0.2  # the paper's gain, untouched
    user = robot.dvw_params("right", {"kp_d": 0.5, "v_max_mps": 0.4})
    assert user.kp_d == 0.5 and user.v_max_mps == 0.4 and user.side == "right"
    # A user's degree spelling replaces the radian key, it does not clash with it.
    deg = robot.dvw_params("right", {"front_beam_angles_deg": [-20, 0, 20]})
    assert deg.front_beam_angles_rad == pytest.approx(tuple(math.radians(a) for a in (-20, 0, 20)))


def test_dvw_params_unknown_user_key_names_file_and_key():
    with pytest.raises(ConfigError) as err:
        get_profile("paper-sim").dvw_params("right", {"kp_distance": 1.0}, source="my.yaml")
    assert err.value.source == "my.yaml"
    assert err.value.field == "kp_distance"


def test_to_dict_is_plain_data():
    d = get_profile("paper-robot").to_dict()
    assert d["name"] == "paper-robot"
    assert d["lidar"]["rate_hz"] == 5.5
    assert d["robot"]["delay_s"] == 0.2
    assert d["scan_period_s"] == pytest.approx(1 / 5.5)
    # Strict JSON once infinities (no wheel limit) become null.
    sim = json.loads(json.dumps(json_safe(get_profile("paper-sim").to_dict()), allow_nan=False))
    assert sim["robot"]["wheel_speed_max_mps"] is None


def test_a_custom_profile_can_be_passed_through():
    custom = dataclasses.replace(get_profile("paper-sim"), name="fast", v_max_mps=1.5)
    assert get_profile(custom) is custom
    assert isinstance(custom, Profile) and custom.dvw_params("right").v_max_mps == 1.5


@pytest.mark.parametrize("controller", ["dvw", "dvw-plus", "two-beam-pd", "switching", "fsm", "fuzzy"])
def test_the_profiles_turn_rate_limit_reaches_every_controller(controller: str) -> None:
    from wallfollow.runs.episode import make_episode_controller
    from wallfollow.runs.profiles import PAPER_ROBOT_W_MAX_RADPS
    from wallfollow.runs.spec import resolve_episode

    for profile, w_max in (("paper-sim", math.inf), ("paper-robot", PAPER_ROBOT_W_MAX_RADPS)):
        ctrl = make_episode_controller(resolve_episode("corridor", controller, profile))
        assert ctrl.params.w_max_radps == w_max, (controller, profile)
    assert get_profile("paper-robot").to_dict()["w_max_radps"] == math.pi
    assert json_safe(get_profile("paper-sim").to_dict())["w_max_radps"] is None  # no limit


def test_the_turn_rate_limit_is_the_profiles_own_field() -> None:
    prof = get_profile("paper-sim")
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(prof, dvw_overrides=(("w_max_radps", 1.0),))
    assert err.value.field == "dvw_overrides.w_max_radps"
    with pytest.raises(ConfigError) as err:
        dataclasses.replace(prof, w_max_radps=0.0)
    assert err.value.field == "w_max_radps"


def test_the_body_stop_lead_covers_the_paper_robots_latency_and_braking():
    sim, robot = get_profile("paper-sim"), get_profile("paper-robot")
    assert sim.dvw_params("right").body_stop_lead_s == 0.0  # a fresh scan and an ideal drive
    lead = robot.dvw_params("right").body_stop_lead_s
    # a scan up to one period old (one step of it is paper-sim's), the drive's delay,
    # braking from v_max at 1 m/s^2
    assert lead == pytest.approx((1.0 / 5.5 - 0.1) + 0.2 + 0.6 / (2.0 * 1.0))
    assert body_stop_lead_s(sim.robot, sim.scan_period_s, sim.dt_s, sim.v_max_mps) == 0.0
    assert robot.dvw_params("right", {"body_stop_lead_s": 0.0}).body_stop_lead_s == 0.0  # a user may turn it off


def test_the_paper_robots_drive_model_is_its_drive():
    sim, robot = get_profile("paper-sim"), get_profile("paper-robot")
    defaults = DVWParams()
    for key in ("drive_delay_s", "wheel_speed_max_mps", "wheel_accel_max_mps2", "control_period_s"):
        assert getattr(sim.dvw_params("right"), key) == getattr(defaults, key)  # an ideal drive: no model
    p = robot.dvw_params("right")
    assert (p.drive_delay_s, p.wheel_speed_max_mps, p.wheel_accel_max_mps2, p.control_period_s) == (0.2, 0.8, 1.0, 0.1)
    assert p.drive_delay_steps == robot.robot.delay_steps(robot.dt_s) == 2
    assert dict(drive_model(robot.robot, robot.dt_s)) == {
        "drive_delay_s": 0.2, "wheel_speed_max_mps": 0.8, "wheel_accel_max_mps2": 1.0, "control_period_s": 0.1,
    }  # fmt: skip
    off = robot.dvw_params("right", {"wheel_accel_max_mps2": None})  # a user may turn it off
    assert math.isinf(off.wheel_step_change_mps)
