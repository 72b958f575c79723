"""Run profiles: the sensor, the robot, the controller's top speed and the timing of a run.

Two built-in profiles reproduce the paper's two settings (every value, and why, is in
``docs/reproduction.md``):

* ``paper-sim``: the paper's MATLAB simulation (Sec. IV-A): a 1-degree, 5 m, noiseless
  lidar scanned every control step, an ideal robot (no delay, no wheel limits),
  ``v_max`` 1 m/s, control step 0.1 s.
* ``paper-robot``: the paper's Wall-Guard experiment (Sec. IV-B): ``v_max`` 0.6 m/s,
  control step 0.1 s, scans at 5.5 Hz from an RPLIDAR A1-class sensor with its range
  noise, an actuation delay and wheel speed and acceleration limits.

A profile is a frozen dataclass, so runs and benchmark workers can pass it around and
pickle it. The simulator's parameter classes are imported only when a profile is built
(``get_profile``), so listing the names costs nothing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .._checks import positive_number, real_number
from ..errors import ConfigError

if TYPE_CHECKING:
    from ..control.dvw import DVWParams
    from ..sim.lidar import LidarParams
    from ..sim.robot import RobotParams

__all__ = [
    "PAPER_ROBOT_W_MAX_RADPS",
    "PROFILES",
    "Profile",
    "body_stop_lead_s",
    "drive_model",
    "get_profile",
    "paper_robot",
    "paper_sim",
    "profile_names",
    "with_lidar",
]


@dataclass(frozen=True)
class Profile:
    """Everything about a run that is neither the world nor the controller's gains.

    Attributes:
        name: the command-line name, e.g. ``"paper-sim"``.
        description: one line for ``--help`` and the docs.
        lidar: the simulated sensor.
        robot: the simulated drive (axle, body radius, limits, delay, slip).
        v_max_mps: top forward speed every controller is built with, m/s (DVW's
            ``v_max_mps``, the baselines' top speed).
        dt_s: control step, seconds (> 0). The time between scans is the lidar's
            (``scan_period_s = 1 / lidar.rate_hz``); a period longer than ``dt_s`` makes
            the controller reuse the latest scan.
        dvw_overrides: further ``DVWParams`` fields this profile sets, as
            ``(key, value)`` pairs with SI keys. The paper kept its gains between
            simulation and robot, so ``paper-sim`` sets none and ``paper-robot`` only the
            safety additions that depend on its timing and drive, ``body_stop_lead_s``
            (:func:`body_stop_lead_s`) and the drive model (:func:`drive_model`).
        w_max_radps: the robot's turn-rate limit every controller is built with, rad/s
            (DVW's ``w_max_radps``, the baselines' ``BaselineParams.w_max_radps``);
            ``inf`` for none (``paper-sim``: the paper's ideal drive).
    """

    name: str
    description: str
    lidar: LidarParams
    robot: RobotParams
    v_max_mps: float
    dt_s: float
    dvw_overrides: tuple[tuple[str, Any], ...] = field(default=())
    w_max_radps: float = math.inf

    def __post_init__(self) -> None:
        for key in ("v_max_mps", "dt_s"):
            value = positive_number(getattr(self, key), key, source=f"profile {self.name}", types=(int, float))
            object.__setattr__(self, key, value)
        w_max = real_number(self.w_max_radps, "w_max_radps", source=f"profile {self.name}", allow_inf=True)
        if not w_max > 0.0:
            raise ConfigError(f"must be > 0, got {w_max}", source=f"profile {self.name}", field="w_max_radps")
        object.__setattr__(self, "w_max_radps", w_max)
        keys = [k for k, _ in self.dvw_overrides]
        for reserved in ("side", "v_max_mps", "axle_m", "w_max_radps"):
            if reserved in keys:
                raise ConfigError(
                    f"{reserved!r} is set by the run (side) or the profile's own fields, not here",
                    source=f"profile {self.name}",
                    field=f"dvw_overrides.{reserved}",
                )
        object.__setattr__(self, "dvw_overrides", tuple((str(k), v) for k, v in self.dvw_overrides))

    @property
    def scan_period_s(self) -> float:
        """Seconds between scans: ``1 / lidar.rate_hz``."""
        return 1.0 / float(self.lidar.rate_hz)

    def dvw_base(self, side: str) -> dict[str, Any]:
        """The ``DVWParams`` fields this profile fixes for a run on ``side``: the top
        speed, the robot's axle and turn-rate limit, the side and the overrides. User
        settings go on top."""
        return {
            "side": side,
            "v_max_mps": self.v_max_mps,
            "axle_m": float(self.robot.axle_m),
            "w_max_radps": self.w_max_radps,
            **dict(self.dvw_overrides),
        }

    def dvw_params(self, side: str, user: Mapping[str, Any] | None = None, *, source: str | None = None) -> DVWParams:
        """``DVWParams`` for this profile: the paper's defaults, then ``dvw_base(side)``,
        then the ``user`` mapping (e.g. a ``--params`` YAML; ``source`` names its file
        in errors). Validation (unknown keys, ``_deg``/``_rad`` pairs) is
        ``DVWParams.from_dict``'s."""
        from ..control.dvw import DVWParams

        merged: dict[str, Any] = self.dvw_base(side)
        if user:
            for key in list(merged):
                # A user's ``*_deg`` spelling replaces our ``*_rad`` key, never clashes with it.
                if key.endswith("_rad") and key[:-4] + "_deg" in user:
                    del merged[key]
            merged.update(user)
        return DVWParams.from_dict(merged, source=source)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form for ``metrics.json`` (the simulator's params as dicts)."""
        return {
            "name": self.name,
            "description": self.description,
            "v_max_mps": self.v_max_mps,
            "dt_s": self.dt_s,
            "scan_period_s": self.scan_period_s,
            "w_max_radps": self.w_max_radps,
            "lidar": _as_dict(self.lidar),
            "robot": _as_dict(self.robot),
            "dvw_overrides": dict(self.dvw_overrides),
        }


def _as_dict(params: Any) -> dict[str, Any]:
    if hasattr(params, "to_dict"):
        return dict(params.to_dict())
    return dataclasses.asdict(params)


# ------------------------------------------------------------------------- the paper's
_SIM_DESCRIPTION = "the paper's simulation: v_max 1 m/s, noiseless 1-degree 5 m lidar every 0.1 s step, ideal drive"
_ROBOT_DESCRIPTION = (
    "the paper's robot experiment: v_max 0.6 m/s, dt 0.1 s, RPLIDAR A1-class lidar at 5.5 Hz "
    "(sigma 2 cm, 1% dropouts), 0.2 s actuation delay, wheels 0.8 m/s and 1 m/s^2, 1% slip, "
    "turn rate at most 180 deg/s"
)


#: The paper-robot's turn-rate limit, rad/s: 180 deg/s, the largest rotational velocity of
#: the Kobuki base of the TurtleBot 2, a differential drive of the paper's size (0.35 m
#: across; docs/reproduction.md gives the source). The paper does not give its robot's.
PAPER_ROBOT_W_MAX_RADPS = math.pi


def body_stop_lead_s(robot: RobotParams, scan_period_s: float, dt_s: float, v_max_mps: float) -> float:
    """``DVWParams.body_stop_lead_s`` for a drive, a scan period and a control step, seconds.

    The body stop's own margin, ``r_safe_m`` less the body's radius (0.1 m), covers the
    way of one control step on a fresh scan with an ideal drive: ``paper-sim``, lead 0.
    A slower lidar's scan is up to ``scan_period_s - dt_s`` older than that when a step
    reads it, the drive's delay passes before the stop acts, and the wheels then brake
    at their acceleration limit ``a`` over ``v^2 / (2 a) <= v * v_max / (2 a)``. The sum
    of those times, times the speed ``v <= v_max``, bounds the extra way.
    """
    braking_s = 0.0 if math.isinf(robot.wheel_accel_max_mps2) else v_max_mps / (2.0 * robot.wheel_accel_max_mps2)
    return max(0.0, scan_period_s - dt_s) + robot.delay_s + braking_s


def drive_model(robot: RobotParams, dt_s: float) -> tuple[tuple[str, float], ...]:
    """The ``DVWParams`` drive model of a drive and a control step: its delay, wheel speed
    and acceleration limits and the step, as ``(key, value)`` overrides.

    The stop brakes against the wheel speeds the model predicts and checks the path the
    body sweeps while it brakes (``dvw_core.swept_path_blocked``); an ideal drive (no
    limits, ``paper-sim``) needs neither, and the parameters' defaults are that drive.
    """
    return (
        ("drive_delay_s", float(robot.delay_s)),
        ("wheel_speed_max_mps", float(robot.wheel_speed_max_mps)),
        ("wheel_accel_max_mps2", float(robot.wheel_accel_max_mps2)),
        ("control_period_s", float(dt_s)),
    )


def paper_sim() -> Profile:
    """The paper's simulation (Sec. IV-A), see ``docs/reproduction.md``."""
    from ..sim.lidar_presets import paper_lidar
    from ..sim.robot import RobotParams

    return Profile(
        name="paper-sim",
        description=_SIM_DESCRIPTION,
        lidar=paper_lidar(),  # scanned every 0.1 s control step
        robot=RobotParams(
            axle_m=0.3,
            wheel_speed_max_mps=math.inf,
            wheel_accel_max_mps2=math.inf,
            delay_s=0.0,
            slip_sigma=0.0,
        ),
        v_max_mps=1.0,
        dt_s=0.1,
    )


def paper_robot() -> Profile:
    """The paper's robot experiment (Sec. IV-B), see ``docs/reproduction.md``."""
    from ..sim.lidar_presets import rplidar_a1
    from ..sim.robot import RobotParams

    lidar = rplidar_a1()  # the RPLIDAR A1M8 datasheet's range and rate, our noise model
    robot = RobotParams(
        axle_m=0.3,
        wheel_speed_max_mps=0.8,
        wheel_accel_max_mps2=1.0,
        delay_s=0.2,
        slip_sigma=0.01,
    )
    v_max_mps, dt_s = 0.6, 0.1
    return Profile(
        name="paper-robot",
        description=_ROBOT_DESCRIPTION,
        lidar=lidar,
        robot=robot,
        v_max_mps=v_max_mps,
        dt_s=dt_s,
        dvw_overrides=(
            ("body_stop_lead_s", body_stop_lead_s(robot, 1.0 / float(lidar.rate_hz), dt_s, v_max_mps)),
            *drive_model(robot, dt_s),
        ),
        w_max_radps=PAPER_ROBOT_W_MAX_RADPS,
    )


#: name -> (one-line description, builder), so that ``--help`` can list the profiles
#: without importing the simulator.
PROFILES: Mapping[str, tuple[str, Any]] = {
    "paper-sim": (_SIM_DESCRIPTION, paper_sim),
    "paper-robot": (_ROBOT_DESCRIPTION, paper_robot),
}


def profile_names() -> tuple[str, ...]:
    """The built-in profile names."""
    return tuple(PROFILES)


def get_profile(name: str | Profile) -> Profile:
    """The built-in profile ``name`` (a ``Profile`` is returned as is).

    Raises:
        ConfigError: ``field="profile"`` naming the valid profiles.
    """
    if isinstance(name, Profile):
        return name
    entry = PROFILES.get(name) if isinstance(name, str) else None
    if entry is None:
        raise ConfigError(f"unknown profile {name!r}; valid profiles: {', '.join(PROFILES)}", field="profile")
    return entry[1]()


def with_lidar(profile: Profile, lidar: LidarParams, name: str) -> Profile:
    """``profile`` with ``lidar`` in place of its own (``--lidar NAME``); the description
    says which lidar it is, the profile keeps its name."""
    return dataclasses.replace(profile, lidar=lidar, description=f"{profile.description}; lidar {name}")
