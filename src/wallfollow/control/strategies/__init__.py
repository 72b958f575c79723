"""The strategies ``DVWPlusController`` composes: the paper's choices and better ones.

One module per kind (``fit``, ``measure``, ``target``, ``speed``, ``derivative``,
``steer``, ``lost_wall``) and ``bundle`` for ``Strategies`` and the presets; every
public name is re-exported here.

A DVW control step has seven places where the paper made one fixed choice. Each is a
strategy kind here, with one small interface the composed step calls; every variant is
a frozen dataclass (its numbers, validated once) that implements it:

* **fit** (the virtual wall, eqs. 4-7), ``FitStrategy.fit(xs, ys, side) -> LineFit``:
  ``LeastSquaresFit`` (the paper's ordinary least squares ``y = a x + b``) or
  ``TotalLeastSquaresFit`` (orthogonal distances, so a wall ahead gives ``theta ->
  +-90 deg`` instead of a blown-up slope, with optional Huber weights so one stray point
  from an obstacle or a door edge cannot tilt the wall).
* **measure** (the ``d`` and ``theta`` the robot steers on), ``MeasureStrategy.bind(params,
  dt_s) -> MeasureLaw``: ``FittedLine`` (the paper: the fitted wall's) or
  ``NearestSurface`` (the nearest surface on the followed side, over every beam of that
  half-plane, seen from a probe that moves ahead with the speed; at an outer corner
  with a wall close ahead, the surface beside the robot up to where it ends).
* **target** (eq. 9's ``d_w`` and what it is compared with), ``TargetStrategy.bind(params,
  dt_s) -> TargetLaw``: ``WallDistance`` (the paper: the measured distance and angle,
  and ``d_wall_m``) or ``PassClearance`` (``d_wall_m`` lowered to pass an obstacle
  beyond the robot's track with a clearance, along a ramp the steer law is told the
  direction of; where no way past is open, the obstacle on the track as the surface
  to keep ``d_wall_m`` from, so the robot turns round it).
* **speed** (eq. 8), ``SpeedStrategy.bind(params, dt_s) -> SpeedLaw``: ``PaperSpeed``
  (eq. 8 on the mean ``r cos(theta)`` of three front beams, and the one-beam stop) or
  ``ClearanceSpeed`` (the free distance inside the corridor the body sweeps ahead, a
  time-to-collision and a stopping-distance limit, a lateral-acceleration limit on the
  commanded turn, and an acceleration limit the controller knows about; while the
  corridor is blocked, a latched minimum turn away from the blocker).
* **derivative** (the D inputs of eq. 12), ``DerivativeStrategy.bind(params, dt_s) ->
  DerivativeLaw``: ``StepDifference`` (the paper's change per control step) or
  ``FilteredRate`` (a low-pass filtered rate per second between distinct scans, so the
  behaviour does not change with the control or scan rate).
* **steer** (eq. 12's law), ``SteerStrategy.bind(params, dt_s) -> SteerLaw``:
  ``PaperPD`` (eq. 12 with the gains of ``DVWParams``), ``SpeedScheduledPD`` (a
  path-following law whose distance gain grows with the speed) or ``FixedGainPD`` (the
  same law with the gain frozen at one speed).
* **lost wall** (nothing measured), ``LostWallStrategy.bind(params, dt_s) -> LostWallLaw``:
  ``HoldThenSearch`` (the paper controller's fallback: hold the last wall for
  ``hold_steps`` calls, then a slow arc; ``DVWParams`` holds its numbers) or
  ``ArcRecovery`` (hold for a time, then an arc of a given radius toward the wall side,
  after a timeout one revolution in place, then the documented final behaviour: approach
  the nearest return until wall points are valid again).

A fit is stateless. The speed, derivative and lost-wall kinds keep memory between calls
(the last speed, the previous fit, a timer), so the frozen strategy binds to one
controller: ``bind`` returns a fresh law object, owned by that controller, with
``reset`` for a new episode. The measure, target and steer laws bind too (to the
parameters and the scan's beam table) but keep nothing from one call to the next, so
they have no ``reset``.
The numbers behind each law are pure functions below their strategy (``ols_fit``,
``tls_fit``, ``nearest_surface``, ``wall_frame``, ``pass_target``, ``clearance_speed``,
``corridor_clearance``,
``blocked_turn``, ``filtered_rate``, ``path_turn``, ``delay_softened_gain``,
``arc_recovery``, ``approach_turn``, ``beside_edge``),
so they are tested on their own.

``Strategies`` bundles one of each. ``PAPER`` is the paper (composed, it computes the
commands of ``DVWController`` bit for bit); ``DVW_PLUS`` is the ``dvw-plus`` preset.
Frames: robot frame REP 103 (x forward, y left); points are given for the followed side
as measured (a left wall's points have y > 0); ``side`` is ``s = -1`` for a right wall,
``+1`` for a left wall, as in ``dvw_core`` and ``wallfollow.side``.
"""

from __future__ import annotations

from .bundle import DVW_PLUS, PAPER, PRESETS, Strategies
from .derivative import (
    DerivativeLaw,
    DerivativeStrategy,
    FilteredRate,
    StepDifference,
    filtered_rate,
)
from .fit import (
    FitStrategy,
    LeastSquaresFit,
    LineFit,
    TotalLeastSquaresFit,
    huber_weights,
    ols_fit,
    tls_fit,
)
from .lost_wall import (
    ArcRecovery,
    HoldThenSearch,
    LostWallCommand,
    LostWallLaw,
    LostWallStrategy,
    approach_turn,
    arc_recovery,
    nearest_bearing,
)
from .measure import (
    FittedLine,
    MeasureLaw,
    Measurement,
    MeasureStrategy,
    NearestSurface,
    beside_edge,
    nearest_surface,
    side_beams,
)
from .speed import (
    ClearanceSpeed,
    PaperSpeed,
    SpeedLaw,
    SpeedStrategy,
    blocked_turn,
    clearance_speed,
    cone_beams,
    corridor_clearance,
)
from .steer import (
    FixedGainPD,
    PaperPD,
    SpeedScheduledPD,
    SteerLaw,
    SteerStrategy,
    delay_softened_gain,
    path_turn,
)
from .target import (
    PassClearance,
    Target,
    TargetLaw,
    TargetStrategy,
    WallDistance,
    pass_target,
    wall_frame,
)

__all__ = [
    "DVW_PLUS",
    "PAPER",
    "PRESETS",
    "ArcRecovery",
    "ClearanceSpeed",
    "DerivativeLaw",
    "DerivativeStrategy",
    "FilteredRate",
    "FitStrategy",
    "FittedLine",
    "FixedGainPD",
    "HoldThenSearch",
    "LeastSquaresFit",
    "LineFit",
    "LostWallCommand",
    "LostWallLaw",
    "LostWallStrategy",
    "MeasureLaw",
    "MeasureStrategy",
    "Measurement",
    "NearestSurface",
    "PaperPD",
    "PaperSpeed",
    "PassClearance",
    "SpeedLaw",
    "SpeedScheduledPD",
    "SpeedStrategy",
    "SteerLaw",
    "SteerStrategy",
    "StepDifference",
    "Strategies",
    "Target",
    "TargetLaw",
    "TargetStrategy",
    "TotalLeastSquaresFit",
    "WallDistance",
    "approach_turn",
    "arc_recovery",
    "beside_edge",
    "blocked_turn",
    "clearance_speed",
    "cone_beams",
    "corridor_clearance",
    "delay_softened_gain",
    "filtered_rate",
    "huber_weights",
    "nearest_bearing",
    "nearest_surface",
    "ols_fit",
    "pass_target",
    "path_turn",
    "side_beams",
    "tls_fit",
    "wall_frame",
]
