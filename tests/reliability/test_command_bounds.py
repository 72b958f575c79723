"""Every accepted parameter set gives finite, bounded commands on any scan.

A Hypothesis property over the whole accepted parameter space of ``DVWParams`` (every
number anywhere in its ``PARAM_BOUNDS`` range, the extremes favoured) and of each
baseline's parameters (any subset of its numbers moved to an extreme its checks
accept), fed sequences of hostile scans (any layout, NaN, +-inf, 0, negative, huge and
all-no-return ranges): every command is finite, ``0 <= v <= v_max`` and, where the
parameters have a yaw-rate limit ``w_max_radps``, ``|w| <= w_max``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from strategies import messy_scans

from wallfollow import LaserScan
from wallfollow.control.baselines.common import MAX_PARAM_VALUE
from wallfollow.control.baselines.fsm import FSMController, FSMParams
from wallfollow.control.baselines.fuzzy import FuzzyController, FuzzyParams
from wallfollow.control.baselines.switching import SwitchingController, SwitchingParams
from wallfollow.control.baselines.two_beam_pd import TwoBeamPDController, TwoBeamPDParams
from wallfollow.control.dvw import DVWController
from wallfollow.control.dvw_core import MAX_DRIVE_DELAY_STEPS
from wallfollow.control.dvw_params import MAX_HOLD_STEPS, PARAM_BOUNDS, DVWParams
from wallfollow.control.dvw_plus import DVWPlusController
from wallfollow.errors import ConfigError

_ORDERED_ABOVE_R_SAFE = ("d_wall_m", "d_effect_m", "front_clip_m")


def _in(low: float, high: float) -> st.SearchStrategy[float]:
    """Anywhere in ``[low, high]`` (``low`` itself excluded when it is 0: those fields
    must be > 0), the ends and their neighbours favoured."""
    lo = math.nextafter(low, math.inf) if low == 0.0 else low
    ends = st.sampled_from((lo, high, math.nextafter(high, 0.0))).filter(lambda x: x >= lo)
    return st.one_of(ends, st.floats(lo, high))


@st.composite
def dvw_params(draw: st.DrawFn) -> DVWParams:
    values = {}
    for name, (low, high) in PARAM_BOUNDS.items():
        if name in _ORDERED_ABOVE_R_SAFE:
            continue
        zero_ok = name.startswith(("k", "search"))
        values[name] = draw(st.one_of(st.just(0.0), _in(low, high)) if zero_ok else _in(low, high))
    for name in _ORDERED_ABOVE_R_SAFE:
        high = PARAM_BOUNDS[name][1]
        assume(values["r_safe_m"] < high)
        values[name] = draw(_in(math.nextafter(values["r_safe_m"], math.inf), high))
    values["hold_steps"] = draw(st.sampled_from((0, 1, 5, MAX_HOLD_STEPS)))
    values["side"] = draw(st.sampled_from(("right", "left")))
    # the drive model: a step, a delay of whole steps, and limits or none
    period = draw(_in(0.05, 1.0))
    values["control_period_s"] = period
    values["drive_delay_s"] = draw(st.integers(0, MAX_DRIVE_DELAY_STEPS)) * period
    for name in ("wheel_speed_max_mps", "wheel_accel_max_mps2"):
        values[name] = draw(st.one_of(st.just(math.inf), _in(1.0, 20.0)))
    return DVWParams(**values)


_BASELINES = (
    (TwoBeamPDParams, TwoBeamPDController),
    (SwitchingParams, SwitchingController),
    (FSMParams, FSMController),
    (FuzzyParams, FuzzyController),
)


@st.composite
def baseline(draw: st.DrawFn) -> tuple[object, object]:
    params_cls, controller_cls = draw(st.sampled_from(_BASELINES))
    defaults = params_cls()
    numbers = [
        f.name
        for f in dataclasses.fields(params_cls)
        if isinstance(getattr(defaults, f.name), (int, float))
        and not isinstance(getattr(defaults, f.name), bool)
    ]
    chosen = draw(st.lists(st.sampled_from(numbers), min_size=1, max_size=5, unique=True))
    extremes = (0.0, 1e-9, 1e-3, 0.05, 0.5, 1.0, 5.0, 10.0, MAX_PARAM_VALUE)
    changes = {
        name: draw(st.one_of(st.sampled_from(extremes), st.floats(0.0, MAX_PARAM_VALUE)))
        for name in chosen
    }
    changes["side"] = draw(st.sampled_from(("right", "left")))
    try:
        params = params_cls(**{**dataclasses.asdict(defaults), **changes})
    except ConfigError:
        assume(False)
    return params, controller_cls(params)


def _no_return(n: int, inc: float) -> LaserScan:
    return LaserScan(-math.pi, inc, np.full(n, math.inf), 0.1, 5.0)


SCANS = st.lists(
    st.one_of(
        messy_scans(), st.builds(_no_return, st.integers(1, 360), st.just(math.radians(1.0)))
    ),
    min_size=1,
    max_size=4,
)


def _check(command: object, params: object) -> None:
    v, w = command.v_mps, command.w_radps  # type: ignore[attr-defined]
    v_max = params.v_max_mps  # type: ignore[attr-defined]
    assert math.isfinite(v) and math.isfinite(w), (v, w)
    assert 0.0 <= v <= v_max * (1 + 1e-12), (v, v_max)
    w_max = getattr(params, "w_max_radps", None)
    if w_max is not None and math.isfinite(w_max):
        assert abs(w) <= w_max * (1 + 1e-12), (w, w_max)


_SETTINGS = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@_SETTINGS
@given(params=dvw_params(), scans=SCANS, plus=st.booleans())
def test_dvw_commands_are_finite_and_bounded_for_every_accepted_parameter_set(
    params, scans, plus
) -> None:
    controller = DVWPlusController(params, dt_s=0.1) if plus else DVWController(params)
    for scan in scans:
        _check(controller.compute_command(scan), params)


@_SETTINGS
@given(chosen=baseline(), scans=SCANS)
def test_baseline_commands_are_finite_and_bounded_for_every_accepted_parameter_set(
    chosen, scans
) -> None:
    params, controller = chosen
    for scan in scans:
        _check(controller.compute_command(scan), params)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"axle_m": 1e-300, "kp_d": 1e10}, "kp_d"),
        ({"axle_m": 1e-300}, "axle_m"),
        ({"axle_m": 6.0}, "axle_m"),
        ({"kp_theta": 101.0}, "kp_theta"),
        ({"v_max_mps": 1e300}, "v_max_mps"),
        ({"hold_steps": 10**9}, "hold_steps"),
    ],
)
def test_parameters_that_would_reach_infinite_commands_are_refused(changes, field) -> None:
    with pytest.raises(ConfigError) as info:
        DVWParams(**changes)
    assert info.value.field == field


@pytest.mark.parametrize("params_cls", [cls for cls, _ in _BASELINES])
def test_baseline_axles_and_huge_values_are_refused(params_cls) -> None:
    for changes, field in (
        ({"axle_m": 0.01}, "axle_m"),
        ({"v_max_mps": 1e6}, "v_max_mps"),
        ({"control_period_s": 1e-9}, "control_period_s"),
    ):
        with pytest.raises(ConfigError) as info:
            params_cls(**changes)
        assert info.value.field == field
