"""The controller registry: names, descriptions, errors, and that each name builds."""

from __future__ import annotations

import numpy as np
import pytest

from wallfollow import Controller, LaserScan
from wallfollow.control.registry import CONTROLLERS, controller_names, make_controller
from wallfollow.errors import ConfigError

SHARED = {"side": "right", "v_max_mps": 1.0, "axle_m": 0.3, "dt_s": 0.1}
BASELINES = [n for n in CONTROLLERS if n not in ("dvw", "dvw-plus")]


def _corridor_scan() -> LaserScan:
    """A robot 0.8 m left of a straight wall on its right, 360 beams, 5 m range."""
    ang = np.deg2rad(np.arange(-180.0, 180.0))
    with np.errstate(divide="ignore"):
        r = np.where(np.sin(ang) < -1e-9, 0.8 / -np.sin(ang), np.inf)
    r = np.where(r <= 5.0, r, np.inf)
    return LaserScan(float(ang[0]), float(np.deg2rad(1.0)), r, 0.05, 5.0)


def test_names_and_descriptions() -> None:
    assert controller_names()[0] == "dvw"
    assert set(controller_names()) <= {"dvw", "dvw-plus", "two-beam-pd", "switching", "fsm", "fuzzy"}
    for name, spec in CONTROLLERS.items():
        assert spec.name == name
        assert spec.description and "\n" not in spec.description


def test_registry_is_read_only() -> None:
    with pytest.raises(TypeError):
        CONTROLLERS["x"] = CONTROLLERS["dvw"]  # type: ignore[index]


def test_unknown_name_lists_valid_names() -> None:
    with pytest.raises(ConfigError) as info:
        make_controller("pid", **SHARED)
    assert info.value.field == "controller"
    for name in CONTROLLERS:
        assert name in str(info.value)


@pytest.mark.parametrize("name", list(CONTROLLERS))
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"side": "up"}, "side"),
        ({"side": None}, "side"),
        ({"v_max_mps": 0.0}, "v_max_mps"),
        ({"v_max_mps": float("nan")}, "v_max_mps"),
        ({"axle_m": -0.3}, "axle_m"),
        ({"axle_m": "0.3"}, "axle_m"),
    ],
)
def test_bad_shared_settings(name: str, kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError) as info:
        make_controller(name, **{**SHARED, **kwargs})  # type: ignore[arg-type]
    assert info.value.field == field


@pytest.mark.parametrize("name", ["dvw-plus", *BASELINES])
@pytest.mark.parametrize("dt_s", [0.0, -0.1, float("inf"), "0.1"])
def test_a_bad_control_period_is_rejected_by_what_reads_it(name: str, dt_s: object) -> None:
    with pytest.raises(ConfigError) as info:
        make_controller(name, **{**SHARED, "dt_s": dt_s})  # type: ignore[arg-type]
    assert info.value.field == ("dt_s" if name == "dvw-plus" else "control_period_s")


@pytest.mark.parametrize("name", BASELINES)
def test_baselines_take_the_control_period_and_no_strategies(name: str) -> None:
    from wallfollow.control.strategies import DVW_PLUS

    ctrl = make_controller(name, **{**SHARED, "dt_s": 0.05})
    assert ctrl.params.control_period_s == 0.05  # type: ignore[attr-defined]
    with pytest.raises(ConfigError) as info:
        make_controller(name, **SHARED, strategies=DVW_PLUS)
    assert info.value.field == "strategies"


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_every_controller_declares_its_modes(name: str) -> None:
    ctrl = make_controller(name, **SHARED)
    names = type(ctrl).mode_names  # type: ignore[attr-defined]
    assert isinstance(names, tuple) and names and len(set(names)) == len(names)
    assert ctrl.compute_command(_corridor_scan()).mode in names


@pytest.mark.parametrize("name", [n for n in CONTROLLERS if n != "dvw"])
@pytest.mark.parametrize("side", ["right", "left"])
def test_each_baseline_builds_and_runs(name: str, side: str) -> None:
    ctrl = make_controller(name, side=side, v_max_mps=0.7, axle_m=0.4, dt_s=0.1)
    assert isinstance(ctrl, Controller)
    ctrl.reset()
    scan = _corridor_scan()
    cmd = ctrl.compute_command(scan if side == "right" else scan.mirrored())
    assert 0.0 <= cmd.v_mps <= 0.7
    assert np.isfinite(cmd.w_radps)
    # The wheel speeds use the axle that was passed in.
    assert cmd.v_right_mps - cmd.v_left_mps == pytest.approx(cmd.w_radps * 0.4)


def test_dvw_builds_from_shared_settings_and_from_params() -> None:
    from wallfollow.control.dvw import DVWController, DVWParams

    ctrl = make_controller("dvw", side="left", v_max_mps=0.6, axle_m=0.3, dt_s=0.1)
    assert isinstance(ctrl, DVWController)
    assert ctrl.params.side == "left"
    assert ctrl.params.v_max_mps == 0.6
    params = DVWParams(side="right", v_max_mps=0.5, axle_m=0.25)
    ctrl = make_controller("dvw", side="left", v_max_mps=1.0, axle_m=0.3, dvw_params=params, dt_s=0.1)
    assert ctrl.params is params
    cmd = ctrl.compute_command(_corridor_scan())
    assert 0.0 <= cmd.v_mps <= 0.5
