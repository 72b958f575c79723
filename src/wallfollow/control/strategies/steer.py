"""The steer kind: the wheel-speed difference from the measured distance and angle.

The paper's eq. (12) is a PD law on ``dv`` with fixed gains: ``dv`` does not depend on
the speed, and its gains act on ``dv`` of the fitted line's ``d`` and ``theta``. The
path-following law ``path_turn`` sets the yaw rate from the measured distance and
angle: ``SpeedScheduledPD`` scales its distance gain with the speed, so the robot
closes an error over the same *distance* whatever its speed; ``FixedGainPD`` keeps the
gain of one speed, so a slower robot closes it over a shorter distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from .. import dvw_core
from ..dvw_params import DVWParams
from .checks import check_float_fields

__all__ = [
    "FixedGainPD",
    "PaperPD",
    "SpeedScheduledPD",
    "SteerLaw",
    "SteerStrategy",
    "delay_softened_gain",
    "path_turn",
]


class SteerLaw(Protocol):
    """A steer strategy bound to one controller (``SteerStrategy.bind``)."""

    def delta_v(self, theta_rad: float, dtheta: float, d1_m: float, dd1: float, v_mps: float) -> float:
        """``dv`` (m/s, eq. 10's wheel difference) for the angle ``theta_rad``, the
        signed distance error ``d1_m`` (eq. 9), their D inputs (from the derivative
        law) and the speed commanded on the previous call ``v_mps``."""
        ...


class SteerStrategy(Protocol):
    """The steer kind (eq. 12's place in the step)."""

    def bind(self, params: DVWParams, dt_s: float) -> SteerLaw:
        """A law for one controller with ``params``, called every ``dt_s`` seconds."""
        ...


@dataclass(frozen=True)
class PaperPD:
    """Eq. (12) with the gains of ``DVWParams`` (``dvw_core.pd_delta_v``)."""

    def bind(self, params: DVWParams, dt_s: float) -> SteerLaw:
        return _PaperPDLaw(params)


class _PaperPDLaw:
    def __init__(self, params: DVWParams) -> None:
        self._g = (params.kp_theta, params.kd_theta, params.kp_d, params.kd_d)

    def delta_v(self, theta_rad: float, dtheta: float, d1_m: float, dd1: float, v_mps: float) -> float:
        kp_t, kd_t, kp_d, kd_d = self._g
        return dvw_core.pd_delta_v(theta_rad, dtheta, d1_m, dd1, kp_t, kd_t, kp_d, kd_d)


def path_turn(theta_rad: float, d1_m: float, v_mps: float, k_d_per_m2: float, k_theta_per_s: float) -> float:
    """Yaw rate of the path-following law, rad/s: ``w = v k_d d1 + k_theta theta``.

    With a straight wall, ``d1' = v theta`` and ``theta' = -w`` (right wall; mirrored
    for a left one), so in path length ``s`` the error obeys ``d1'' + (k_theta / v) d1'
    + k_d d1 = 0``: a spatial natural frequency ``sqrt(k_d)`` per metre whatever the
    speed, damped more the slower the robot goes.
    """
    return v_mps * k_d_per_m2 * d1_m + k_theta_per_s * theta_rad


@dataclass(frozen=True)
class SpeedScheduledPD:
    """``path_turn`` at the last commanded speed (at least ``v_min_mps``); the D inputs
    are not used (``theta`` is the distance error's rate per metre).

    Attributes:
        k_d_per_m2: distance gain per metre of path on an ideal drive, 1/m^2 (> 0).
        k_theta_per_s: angle gain, 1/s (> 0).
        v_min_mps: the speed the distance gain uses at least, m/s (> 0), so a robot
            that stands still still turns toward the wall distance.
        delay_soften_per_s: how fast the distance gain falls with the drive's delay
            (``delay_softened_gain``), 1/s (>= 0; 0 keeps it whatever the delay).
    """

    k_d_per_m2: float = 2.0
    k_theta_per_s: float = 1.0
    v_min_mps: float = 0.2
    delay_soften_per_s: float = 0.0

    def __post_init__(self) -> None:
        _check_gains(self)

    def bind(self, params: DVWParams, dt_s: float) -> SteerLaw:
        k_d = delay_softened_gain(self.k_d_per_m2, self.delay_soften_per_s, params.drive_delay_s)
        return _PathLaw(k_d, self.k_theta_per_s, self.v_min_mps, math.inf, params.axle_m)


def _check_gains(law: SpeedScheduledPD | FixedGainPD) -> None:
    """Every field a finite number, > 0 (``delay_soften_per_s``: >= 0), stored as float."""
    check_float_fields(law, "steer", zero_ok=("delay_soften_per_s",))


@dataclass(frozen=True)
class FixedGainPD:
    """``path_turn`` with the distance gain frozen at the speed ``v_ref_mps``: the law
    of ``SpeedScheduledPD`` without the schedule (the ``dvw-plus`` preset's law).

    Attributes:
        k_d_per_m2: distance gain per metre of path at ``v_ref_mps`` on an ideal drive,
            1/m^2 (> 0).
        k_theta_per_s: angle gain, 1/s (> 0).
        v_ref_mps: the speed the distance gain is taken at, m/s (> 0).
        delay_soften_per_s: how fast the distance gain falls with the drive's delay
            (``DVWParams.drive_delay_s``; ``delay_softened_gain``), 1/s (>= 0; 0 keeps
            it whatever the delay).
    """

    k_d_per_m2: float = 2.0
    k_theta_per_s: float = 1.0
    v_ref_mps: float = 1.0
    delay_soften_per_s: float = 0.0

    def __post_init__(self) -> None:
        _check_gains(self)

    def bind(self, params: DVWParams, dt_s: float) -> SteerLaw:
        k_d = delay_softened_gain(self.k_d_per_m2, self.delay_soften_per_s, params.drive_delay_s)
        return _PathLaw(k_d, self.k_theta_per_s, self.v_ref_mps, self.v_ref_mps, params.axle_m)


def delay_softened_gain(k_d_per_m2: float, soften_per_s: float, delay_s: float) -> float:
    """The distance gain for a drive that acts ``delay_s`` late: ``k_d / (1 + soften *
    delay)``, 1/m^2.

    A delay costs the loop ``omega * delay`` of phase at its natural frequency
    ``omega = sqrt(k_d v_ref v)`` (rad/s), so a stiff gain that holds a small room's
    walls on an ideal drive overshoots and weaves on a late one; the softened gain keeps
    the stiffness an ideal drive can use and lowers it as the delay grows (with
    ``soften_per_s`` 5, a 0.2 s delay halves it).
    """
    return k_d_per_m2 / (1.0 + soften_per_s * delay_s)


class _PathLaw:
    """``path_turn`` as ``dv = w axle / 2`` (eq. 11), at the last speed clamped to
    ``[v_low, v_high]`` (both ``v_ref`` for ``FixedGainPD``)."""

    def __init__(self, k_d: float, k_theta: float, v_low: float, v_high: float, axle_m: float) -> None:
        self._k_d = k_d
        self._k_theta = k_theta
        self._v_low = v_low
        self._v_high = v_high
        self._half_axle = 0.5 * axle_m

    def delta_v(self, theta_rad: float, dtheta: float, d1_m: float, dd1: float, v_mps: float) -> float:
        v = min(max(v_mps, self._v_low), self._v_high)
        return self._half_axle * path_turn(theta_rad, d1_m, v, self._k_d, self._k_theta)
