"""The start gate that ends a lap.

A lap is complete when, after travelling more than ``min_distance_m`` (10 m) of path,
the robot's centre crosses the *start gate*: the segment through the start position,
perpendicular to the start heading, reaching ``half_width_m`` (1.5 m) to each side,
crossed in the direction of the start heading.

The test works on the chord of one control step (the centre's positions at ``t_k`` and
``t_k+1``); over a 0.1 s step at 1 m/s the arc leaves its chord by well under a
millimetre. Side of the gate is the signed distance along the start heading,
``a = (p - g) . h``. A crossing is counted when ``a`` goes from strictly negative to
non-negative, a half-open rule: a step ending exactly on the line counts, and the next
step starting from it does not, so a crossing is never counted twice; a backwards
crossing never counts.

``gate_crossing`` is in the numba subset; the compiled episode
(``wallfollow.runs.compiled``) compiles it unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import ConfigError
from .pose import Pose, as_pose

__all__ = [
    "GATE_HALF_WIDTH_M",
    "LAP_MIN_DISTANCE_M",
    "LapGate",
    "gate_crossing",
]

GATE_HALF_WIDTH_M = 1.5
"""How far the gate reaches to each side of the start position, metres."""

LAP_MIN_DISTANCE_M = 10.0
"""Path length the robot must have travelled before a gate crossing ends a lap, metres."""


def gate_crossing(
    x0_m: float,
    y0_m: float,
    s0_m: float,
    x1_m: float,
    y1_m: float,
    s1_m: float,
    gate_x_m: float,
    gate_y_m: float,
    gate_yaw_rad: float,
    half_width_m: float,
    min_distance_m: float,
) -> float:
    """Where the step from ``(x0, y0)`` to ``(x1, y1)`` completes a lap, or ``-1.0``.

    Args:
        x0_m, y0_m, s0_m: centre and cumulative path length at the start of the step.
        x1_m, y1_m, s1_m: the same at its end.
        gate_x_m, gate_y_m, gate_yaw_rad: the start pose (world frame).
        half_width_m: reach of the gate to each side, metres.
        min_distance_m: path length needed before a crossing counts, metres; compared
            with the path length at the crossing point, which must be *more* than it.

    Returns:
        The fraction ``f`` in ``(0, 1]`` of the step at which the chord crosses the gate
        (the crossing point is ``p0 + f (p1 - p0)``), or ``-1.0`` when the step does not
        complete a lap: no forward crossing, a crossing beyond ``half_width_m``, or one
        before ``min_distance_m`` of path.
    """
    hx = math.cos(gate_yaw_rad)
    hy = math.sin(gate_yaw_rad)
    a0 = (x0_m - gate_x_m) * hx + (y0_m - gate_y_m) * hy
    a1 = (x1_m - gate_x_m) * hx + (y1_m - gate_y_m) * hy
    if not (a0 < 0.0 and a1 >= 0.0):
        return -1.0
    f = a0 / (a0 - a1)
    xc = x0_m + f * (x1_m - x0_m)
    yc = y0_m + f * (y1_m - y0_m)
    lateral = (yc - gate_y_m) * hx - (xc - gate_x_m) * hy
    if abs(lateral) > half_width_m:
        return -1.0
    if not s0_m + f * (s1_m - s0_m) > min_distance_m:
        return -1.0
    return f


@dataclass(frozen=True)
class LapGate:
    """The start gate of a lap at ``start`` (see the module docstring).

    Attributes:
        start: the start pose (world frame); the gate runs through it, perpendicular to
            its heading.
        half_width_m: reach to each side, metres (> 0).
        min_distance_m: path length before a crossing counts, metres (>= 0).
    """

    start: Pose
    half_width_m: float = GATE_HALF_WIDTH_M
    min_distance_m: float = LAP_MIN_DISTANCE_M

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "start", as_pose(self.start))
        except ValueError as err:
            raise ConfigError(str(err), field="start") from None
        hw = float(self.half_width_m)
        if not (math.isfinite(hw) and hw > 0.0):
            raise ConfigError(f"must be a finite number > 0, got {hw}", field="half_width_m")
        md = float(self.min_distance_m)
        if not (math.isfinite(md) and md >= 0.0):
            raise ConfigError(f"must be a finite number >= 0, got {md}", field="min_distance_m")
        object.__setattr__(self, "half_width_m", hw)
        object.__setattr__(self, "min_distance_m", md)

    def crossing(self, p0: Any, s0_m: float, p1: Any, s1_m: float) -> float | None:
        """``gate_crossing`` for the step from ``p0`` (path length ``s0_m``) to ``p1``
        (``s1_m``); ``p0``/``p1`` are ``(x_m, y_m, ...)`` sequences. ``None`` when the
        step does not complete a lap, else the fraction of the step."""
        f = gate_crossing(
            float(p0[0]),
            float(p0[1]),
            float(s0_m),
            float(p1[0]),
            float(p1[1]),
            float(s1_m),
            self.start.x,
            self.start.y,
            self.start.yaw,
            self.half_width_m,
            self.min_distance_m,
        )
        return None if f < 0.0 else f
