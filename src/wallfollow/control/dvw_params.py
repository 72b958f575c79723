"""The DVW parameters and the beam lookup both DVW controllers share.

``DVWParams`` holds the paper's numbers (and the safety additions' numbers); ``beam_tables``
looks the paper's beams up in a scan by angle (nearest beam,
:meth:`wallfollow.LaserScan.beam_index`; -4.5 degrees on a 1-degree lidar uses the -5
degree beam). The paper's ``DVWController`` (``control/dvw.py``), the strategy-composed
``DVWPlusController`` (``control/dvw_plus.py``) and the compiled DVW episode read both,
so they sit in a module of their own that imports neither controller.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .._checks import in_range, real_number, short_repr, unknown_key
from ..errors import ConfigError
from ..scan import LaserScan
from ..side import check_side, side_sign
from ..yaml_safe import read_yaml
from . import dvw_core as core

__all__ = ["DRIVE_BOUNDS", "MAX_HOLD_STEPS", "MAX_W_MAX_RADPS", "PARAM_BOUNDS", "BeamTables", "DVWParams", "beam_tables"]

#: The range of every number of ``DVWParams`` (on top of the signs and orderings its
#: docstring gives). The bounds keep every product that reaches the yaw rate finite:
#: eq. (12) gives ``|dv| <= Kp_t pi/2 + Kd_t pi + Kp_d max(d_w, R - d_w) + Kd_d R``, at
#: most about 2e5 m/s here, and eq. (11) divides it by an axle of at least 5 cm.
PARAM_BOUNDS: dict[str, tuple[float, float]] = {
    "fit_range_m": (0.0, 1000.0),
    "front_clip_m": (0.0, 1000.0),
    "r_safe_m": (0.0, 100.0),
    "d_effect_m": (0.0, 1000.0),
    "v_max_mps": (0.0, 20.0),
    "d_wall_m": (0.0, 100.0),
    "kp_theta": (0.0, 100.0),
    "kd_theta": (0.0, 100.0),
    "kp_d": (0.0, 100.0),
    "kd_d": (0.0, 100.0),
    "axle_m": (0.05, 5.0),
    "search_v_mps": (0.0, 20.0),
    "search_w_radps": (0.0, 20.0),
    "stop_turn_w_radps": (0.0, 20.0),
    "body_stop_lead_s": (0.0, 10.0),
}
#: The ranges of the drive model's delay and step, checked with the delay's steps
#: (``dvw_core.MAX_DRIVE_DELAY_STEPS``).
DRIVE_BOUNDS: dict[str, tuple[float, float]] = {"drive_delay_s": (0.0, 10.0), "control_period_s": (0.0, 10.0)}
#: The largest finite turn-rate limit, rad/s (``w_max_radps``; ``inf`` is no limit).
MAX_W_MAX_RADPS = 100.0
#: The most control steps a lost wall is held.
MAX_HOLD_STEPS = 100_000

_DEFAULT_WALL_DEG = (0.0, -4.5, -6.0, -9.0, -18.0, -45.0, -60.0, -90.0)
_DEFAULT_FRONT_DEG = (-18.0, 0.0, 18.0)
_ANGLE_FIELDS = ("wall_beam_angles_rad", "front_beam_angles_rad")
_STEP_FIELDS = ("hold_steps",)
_DRIVE_LIMITS = ("wheel_speed_max_mps", "wheel_accel_max_mps2")


def _fail(field: str, message: str) -> ConfigError:
    return ConfigError(message, field=field)


def _angles(name: str, value: Any, min_count: int, limit_rad: float, strict: bool) -> tuple[float, ...]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (Sequence, np.ndarray)):
        raise _fail(name, f"expected a list of angles, got {short_repr(value)}")
    out = tuple(real_number(v, f"{name}[{i}]") for i, v in enumerate(value))
    if len(out) < min_count:
        raise _fail(name, f"needs at least {min_count} angle(s), got {len(out)}")
    for i, a in enumerate(out):
        if (abs(a) >= limit_rad) if strict else (abs(a) > limit_rad):
            bound = f"{'<' if strict else '<='} {math.degrees(limit_rad):g} degrees"
            raise _fail(f"{name}[{i}]", f"|angle| must be {bound}, got {math.degrees(a):g} degrees")
    return out


@dataclass(frozen=True)
class DVWParams:
    """Parameters of the DVW controller, SI units, defaults from the paper's simulation.

    Beam angles are given for a wall on the RIGHT (the paper's negative angles, REP 103);
    with ``side="left"`` the controller mirrors every angle (and the sign of y).

    Attributes:
        wall_beam_angles_rad: angles of the P_w beams (paper: 0, -4.5, -6, -9, -18, -45,
            -60, -90 degrees); at least 2, each within +-180 degrees.
        front_beam_angles_rad: angles of the P_o beams (paper: -18, 0, 18 degrees); at
            least 1, each strictly within +-90 degrees (eq. 3 projects them ahead).
        fit_range_m: a wall beam is valid only below this range (paper: 5 m, the
            simulated lidar's maximum; kept for longer-range lidars).
        front_clip_m: P_o ranges are clipped to this (paper: 5 m); > r_safe_m.
        r_safe_m: safety radius, eq. (8); > 0.
        d_effect_m: effective distance of eq. (8); > r_safe_m.
        v_max_mps: top speed, eq. (8); > 0.
        d_wall_m: distance to keep from the wall, eq. (9); > r_safe_m.
        kp_theta, kd_theta, kp_d, kd_d: gains of eq. (12), >= 0 (D gains act on changes
            per control step, not per second).
        axle_m: wheel separation b of eq. (11), 0.05 to 5 m.
        side: ``"right"`` or ``"left"``, the wall to follow.
        hold_steps: calls the last wall is held when no line can be fitted, >= 0.
        search_v_mps: top speed while searching for a wall, >= 0.
        search_w_radps: yaw-rate magnitude of the search arc toward the wall side, >= 0.
        stop_turn_w_radps: smallest yaw rate, away from the followed wall, while the front
            stop holds v at 0 (a safety addition, on in paper mode too; see
            ``dvw_core.stop_turn_dv``), >= 0 and at most ``w_max_radps``; 0 leaves eq.
            (12)'s turn alone, which can stand still for good in a corner. The default
            0.5 rad/s (the search arc's rate) clears a 90-degree corner in about 3 s,
            well inside the stuck window of ``sim.progress``, and turns 2.9 degrees per
            0.1 s step, so the front beams sweep the corner finely.
        w_max_radps: turn-rate limit of every command, rad/s, > 0; ``inf`` (or None)
            for none, the paper's setting. A faster command is scaled, v with w, so
            its arc is kept (``dvw_core.limit_turn_rate``).
        body_stop_lead_s: the body stop (``dvw_core.body_blocked``, a safety addition)
            fires at ``r_safe_m + v * body_stop_lead_s`` ahead instead of ``r_safe_m``,
            with ``v`` eq. (8)'s speed of the step, seconds, >= 0. ``r_safe_m`` less the
            body's radius covers the way of one control step on a fresh scan with an
            ideal drive; a robot whose scans are up to a scan period old, whose drive
            acts after a delay and brakes at a finite rate goes further before it stands,
            and this is that extra time (the ``paper-robot`` profile sets it from its
            scan period, delay and wheel acceleration, docs/reproduction.md). The
            default 0 is the stop at ``r_safe_m`` alone, as in ``paper-sim``.
        drive_delay_s, wheel_speed_max_mps, wheel_accel_max_mps2, control_period_s: the
            drive model of the stop's brake and swept path (safety additions,
            ``dvw_core.drive_record``): the time from a command to the motors acting on it,
            seconds, >= 0 (whole control steps, rounded like the simulator's, at most
            ``dvw_core.MAX_DRIVE_DELAY_STEPS``); each wheel's top speed, m/s, and largest
            change of speed per second, m/s^2, both > 0 or ``inf`` (None) for none; and the
            control step, seconds, > 0. With a finite acceleration limit the controller
            replays its own recent commands through this model, brakes against the wheel
            speeds it predicts (``v = 0`` on their difference, which slows both wheels
            alike at the limit) before the stop turn, and stops when the path the body
            sweeps while it would brake reaches a return (``dvw_core.swept_path_blocked``).
            The ``paper-robot`` profile sets its drive's numbers; the defaults (no delay,
            no limits) leave both off, as in ``paper-sim``, whose ideal drive stands
            within a step on any command.

    Every number also lies within its ``PARAM_BOUNDS`` range (``hold_steps`` at most
    ``MAX_HOLD_STEPS``), so every accepted set gives finite commands.

    Raises:
        ConfigError: naming the field, for a wrong type or a nonsensical value.
    """

    wall_beam_angles_rad: tuple[float, ...] = tuple(math.radians(a) for a in _DEFAULT_WALL_DEG)
    front_beam_angles_rad: tuple[float, ...] = tuple(math.radians(a) for a in _DEFAULT_FRONT_DEG)
    fit_range_m: float = 5.0
    front_clip_m: float = 5.0
    r_safe_m: float = 0.3
    d_effect_m: float = 5.0
    v_max_mps: float = 1.0
    d_wall_m: float = 0.8
    kp_theta: float = 0.3
    kd_theta: float = 0.05
    kp_d: float = 0.2
    kd_d: float = 0.35
    axle_m: float = 0.3
    side: str = "right"
    hold_steps: int = 5
    search_v_mps: float = 0.2
    search_w_radps: float = 0.5
    # The safety additions' numbers (docs/controller.md, "Safety additions beyond the paper").
    stop_turn_w_radps: float = 0.5
    w_max_radps: float = math.inf
    body_stop_lead_s: float = 0.0
    drive_delay_s: float = 0.0
    wheel_speed_max_mps: float = math.inf
    wheel_accel_max_mps2: float = math.inf
    control_period_s: float = 0.1

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("w_max_radps", *_DRIVE_LIMITS):
            if getattr(self, name) is None:
                set_(self, name, math.inf)
            set_(self, name, real_number(getattr(self, name), name, allow_inf=True))
        set_(self, "wall_beam_angles_rad", _angles("wall_beam_angles_rad", self.wall_beam_angles_rad, 2, math.pi, False))
        set_(self, "front_beam_angles_rad", _angles("front_beam_angles_rad", self.front_beam_angles_rad, 1, math.pi / 2, True))
        for f in dataclasses.fields(self):
            if f.name in _ANGLE_FIELDS or f.name in ("side", *_STEP_FIELDS, "w_max_radps", *_DRIVE_LIMITS):
                continue
            set_(self, f.name, real_number(getattr(self, f.name), f.name))
        positive = (
            "fit_range_m", "front_clip_m", "r_safe_m", "v_max_mps", "axle_m", "w_max_radps", *_DRIVE_LIMITS,
            "control_period_s",
        )  # fmt: skip
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise _fail(name, f"must be > 0, got {getattr(self, name)}")
        non_negative = (
            "kp_theta", "kd_theta", "kp_d", "kd_d", "search_v_mps", "search_w_radps", "stop_turn_w_radps",
            "body_stop_lead_s", "drive_delay_s",
        )  # fmt: skip
        for name in non_negative:
            if getattr(self, name) < 0.0:
                raise _fail(name, f"must be >= 0, got {getattr(self, name)}")
        if self.stop_turn_w_radps > self.w_max_radps:
            raise _fail(
                "stop_turn_w_radps", f"must be <= w_max_radps ({self.w_max_radps}), got {self.stop_turn_w_radps}"
            )
        for name in ("d_wall_m", "d_effect_m", "front_clip_m"):
            if not getattr(self, name) > self.r_safe_m:
                raise _fail(name, f"must be > r_safe_m ({self.r_safe_m}), got {getattr(self, name)}")
        for name, (low, high) in PARAM_BOUNDS.items():
            in_range(getattr(self, name), name, low, high)
        if math.isfinite(self.w_max_radps) and self.w_max_radps > MAX_W_MAX_RADPS:
            raise _fail("w_max_radps", f"must be <= {MAX_W_MAX_RADPS:g} rad/s or inf, got {self.w_max_radps:g}")
        check_side(self.side)
        for name in _STEP_FIELDS:
            steps = getattr(self, name)
            if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or not 0 <= steps <= MAX_HOLD_STEPS:
                raise _fail(name, f"must be an integer in [0, {MAX_HOLD_STEPS}], got {short_repr(steps)}")
            set_(self, name, int(steps))
        for name, (low, high) in DRIVE_BOUNDS.items():
            in_range(getattr(self, name), name, low, high)
        if self.drive_delay_s / self.control_period_s > core.MAX_DRIVE_DELAY_STEPS + 0.5:
            raise _fail(
                "drive_delay_s",
                f"must be at most {core.MAX_DRIVE_DELAY_STEPS} control steps of {self.control_period_s:g} s, "
                f"got {self.drive_delay_s:g} s",
            )

    # ------------------------------------------------------------------ derived
    @property
    def side_sign(self) -> float:
        """``s`` of the signed distance error: -1.0 for a right wall, +1.0 for a left."""
        return side_sign(self.side)

    @property
    def robot_wall_angles_rad(self) -> tuple[float, ...]:
        """The wall-beam angles actually looked up: as given for a right wall, negated
        for a left wall."""
        if self.side == "right":
            return self.wall_beam_angles_rad
        return tuple(-a for a in self.wall_beam_angles_rad)

    @property
    def robot_front_angles_rad(self) -> tuple[float, ...]:
        """The front-beam angles actually looked up (negated for a left wall)."""
        if self.side == "right":
            return self.front_beam_angles_rad
        return tuple(-a for a in self.front_beam_angles_rad)

    @property
    def n_front_beams(self) -> int:
        """How many beams eq. (3) averages: the first ``n_front_beams`` entries of
        ``BeamTables.front_idx`` (the body stop's beams follow them)."""
        return len(self.front_beam_angles_rad)

    @property
    def drive_delay_steps(self) -> int:
        """``drive_delay_s`` in whole control steps, halves up (the simulator's rounding)."""
        return int(math.floor(self.drive_delay_s / self.control_period_s + 0.5 + 1e-9))

    @property
    def wheel_step_change_mps(self) -> float:
        """The largest change of a wheel's speed in one control step, m/s (``inf``: none)."""
        return self.wheel_accel_max_mps2 * self.control_period_s

    def to_vector(self) -> npt.NDArray[np.float64]:
        """Shape ``(dvw_core.P_SIZE,)`` float64 packed parameters for ``dvw_step``
        (index constants ``dvw_core.P_*``; angles are not packed, see ``beam_tables``)."""
        vec = np.empty(core.P_SIZE, dtype=np.float64)
        for i, name in enumerate(core.PARAM_NAMES):
            vec[i] = self.side_sign if name == "side" else float(getattr(self, name))
        return vec

    # ------------------------------------------------------------------ dict / YAML
    def to_dict(self) -> dict[str, Any]:
        """Plain ``{field: value}`` (angle tuples as lists, radians); ``from_dict``
        round-trips it and ``yaml.safe_dump`` can write it."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def valid_keys(cls) -> tuple[str, ...]:
        """Every key ``from_dict`` accepts: the fields and the ``*_deg`` angle keys."""
        names = [f.name for f in dataclasses.fields(cls)]
        return (*names, *(n[: -len("_rad")] + "_deg" for n in _ANGLE_FIELDS))

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any], source: str | None = None) -> DVWParams:
        """Build parameters from a mapping of field names (missing ones take defaults).

        Angle lists may be given in degrees under ``wall_beam_angles_deg`` /
        ``front_beam_angles_deg`` instead of the ``_rad`` keys (not both).

        Raises:
            ConfigError: ``source`` = the given source, ``field`` = the offending key,
                for an unknown key (the message lists the valid ones), both ``_deg``
                and ``_rad`` for one angle list, a wrong type or a bad value.
        """
        if not isinstance(mapping, Mapping):
            raise ConfigError(f"expected a mapping of parameters, got {type(mapping).__name__}", source=source)
        valid = cls.valid_keys()
        kwargs: dict[str, Any] = {}
        try:
            for key, value in mapping.items():
                if not isinstance(key, str) or key not in valid:
                    raise _fail(str(key), unknown_key(key, valid))
                if key.endswith("_deg"):
                    rad_key = key[: -len("_deg")] + "_rad"
                    if rad_key in mapping:
                        raise _fail(key, f"give either {key} or {rad_key}, not both")
                    degrees = _angles(key, value, 0, math.inf, False)
                    kwargs[rad_key] = tuple(math.radians(a) for a in degrees)
                else:
                    kwargs[key] = value
            return cls(**kwargs)
        except ConfigError as err:
            field = err.field
            if field is not None and field.split("[")[0] in _ANGLE_FIELDS:
                rad_key = field.split("[")[0]
                deg_key = rad_key[: -len("_rad")] + "_deg"
                if deg_key in mapping:  # report the key the user wrote
                    field = deg_key + field[len(rad_key) :]
            raise ConfigError(err.message, source=source, field=field) from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> DVWParams:
        """Load parameters from a YAML mapping (``wallfollow.yaml_safe.read_yaml``; an
        empty file = defaults).

        Raises:
            ConfigError: ``source`` = the path, for a file ``read_yaml`` refuses,
                a top level that is not a mapping, or any ``from_dict`` error.
        """
        source = str(path)
        data = read_yaml(path, empty_ok=True)
        if data is None:
            data = {}
        return cls.from_dict(data, source=source)

    def replace(self, **changes: Any) -> DVWParams:
        """A copy with ``changes`` applied (the keys ``from_dict`` accepts, validated)."""
        base = self.to_dict()
        for key in changes:
            if key.endswith("_deg"):
                base.pop(key[: -len("_deg")] + "_rad", None)
        return DVWParams.from_dict({**base, **changes})


# ---------------------------------------------------------------------- beam lookup
class BeamTables(NamedTuple):
    """Per-scan-metadata beam lookup for ``dvw_step`` (shapes ``(n_wall,)`` /
    ``(n_front,)``; index -1 = outside the field of view). ``front_idx`` / ``front_cos``
    hold eq. (3)'s beams (``DVWParams.n_front_beams`` of them), then every beam ahead of
    the axle (``|angle| < 90 deg``) for the body stop (``dvw_core.body_blocked``).
    ``front_cos`` has twice their length: the cosine of each front beam, then the sine of
    each (``dvw_core.swept_path_blocked`` places the returns beside the path)."""

    wall_idx: npt.NDArray[np.int64]
    wall_cos: npt.NDArray[np.float64]
    wall_sin: npt.NDArray[np.float64]
    front_idx: npt.NDArray[np.int64]
    front_cos: npt.NDArray[np.float64]


# The scan's centre angle is rounded to this grid (2^-40 rad, ~1e-12) so that a mirrored
# scan (whose angle_min is recomputed from angle_max) yields exactly negated beam angles,
# hence exactly mirrored commands; the shift is far below any lidar's accuracy.
_CENTRE_GRID = 2.0**40


# A beam counts as ahead of the axle when its cosine exceeds this (|angle| < 90 deg, with
# the beam at exactly 90 deg, whose return is beside the body, left out).
_AHEAD_COS = 1e-9


def _beam_angle(scan: LaserScan, index: int) -> float:
    """Actual angle of beam ``index``, radians, computed symmetrically about the centre."""
    half = 0.5 * (scan.num_beams - 1)
    centre = round((scan.angle_min_rad + half * scan.angle_increment_rad) * _CENTRE_GRID) / _CENTRE_GRID
    return centre + (index - half) * scan.angle_increment_rad


def beam_tables(params: DVWParams, scan: LaserScan) -> BeamTables:
    """Look the wall and front beams of ``params`` (mirrored for a left wall) up in
    ``scan``: nearest beam by angle (ties to the larger |angle|), cos/sin of the chosen
    beam's actual angle. Depends only on ``scan.metadata_key``."""

    def lookup(angles: tuple[float, ...]) -> tuple[list[int], list[float], list[float]]:
        idx: list[int] = []
        cos: list[float] = []
        sin: list[float] = []
        for a in angles:
            i = scan.beam_index(a)
            if i is None:
                idx.append(-1)
                cos.append(0.0)
                sin.append(0.0)
            else:
                ang = _beam_angle(scan, i)
                idx.append(i)
                cos.append(math.cos(ang))
                sin.append(math.sin(ang))
        return idx, cos, sin

    wi, wc, ws = lookup(params.robot_wall_angles_rad)
    fi, fc, fs = lookup(params.robot_front_angles_rad)
    for i in range(scan.num_beams):
        angle = _beam_angle(scan, i)
        c = math.cos(angle)
        if c > _AHEAD_COS:
            fi.append(i)
            fc.append(c)
            fs.append(math.sin(angle))
    return BeamTables(
        np.array(wi, dtype=np.int64),
        np.array(wc, dtype=np.float64),
        np.array(ws, dtype=np.float64),
        np.array(fi, dtype=np.int64),
        np.array(fc + fs, dtype=np.float64),
    )
