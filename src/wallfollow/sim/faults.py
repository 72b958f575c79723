"""Fault injection: what a real robot's sensor and drive do wrong, as composable objects.

A fault is a frozen, validated dataclass (its parameters); ``FaultInjector`` holds the
per-episode state of a sequence of faults and applies them at four hook points of the
simulation loop (``wallfollow.sim.simulation.Simulation(..., faults=...)``):

* ``on_scan(scan)``: once per *new* lidar scan, between the lidar and everything else
  (per-beam corruption: ``RangeNoise``, ``BeamDropout``, ``BlindSector``,
  ``SpuriousReturns``). A lidar slower than the control loop hands the same scan to
  several steps; it is corrupted once, as a real measurement is.
* ``on_step(scan, t_s)``: every control step, deciding which scan the controller gets
  (timing: ``StaleScans``, ``ScanLatency``).
* ``on_command(v, w)``: the controller's command on its way to the motors
  (``ActuationDelay``), before the robot's own delay, wheel limits and slip.
* ``on_drive(v, w)``: the twist the motors produce on its way to the ground
  (``WheelSlip``), after the robot's actuation model.

Faults act in the order given within each hook. Frames and units: ranges in metres,
angles in radians in the sensor frame (REP 103), times in simulated seconds, twists in
m/s and rad/s. Levels on the command line use the units of ``FAULT_KINDS`` (degrees for
``blind-sector``, everything else SI).

Randomness: ``FaultInjector`` takes the episode's ``np.random.Generator`` and spawns
one child generator per fault (``Generator.spawn``: the parent's stream is not
advanced). So adding a fault never shifts the lidar noise or the robot's slip of the
episode, a fault at level 0 leaves the trajectory bit for bit as without it, and a
fault's draws depend only on the seed and its position in the list, not on the other
faults' parameters. Each fault draws a fixed number of variates per call, whatever the
scene.

Invalid ranges follow REP 117 (see ``wallfollow.scan``): a fault that removes a return
reports ``+inf`` (no return), never a number that looks like a measurement.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from .._checks import real_number
from ..errors import ConfigError
from ..scan import LaserScan
from ..side import check_side, side_sign
from .robot import delay_steps

__all__ = [
    "FAULT_KINDS",
    "ActuationDelay",
    "BeamDropout",
    "BlindSector",
    "Fault",
    "FaultInjector",
    "FaultKind",
    "RangeNoise",
    "ScanLatency",
    "SpuriousReturns",
    "StaleScans",
    "WheelSlip",
    "fault_from_level",
    "fault_names",
]

_TWO_PI = 2.0 * math.pi
# Times within this many seconds count as equal: far above the binary rounding of
# k * dt_s and of the simulator's scan stamps (whose own tolerance is 1e-9 scan periods,
# more than 1e-9 s for a lidar slower than 1 Hz), far below any control step.
_TIME_TOL_S = 1e-6


def _number(value: Any, name: str, *, lo: float = 0.0, hi: float = math.inf, allow_inf: bool = False) -> float:
    out = real_number(value, name, allow_inf=allow_inf)
    if not lo <= out <= hi:
        raise ConfigError(f"must be in [{lo:g}, {hi:g}], got {out:g}", field=name)
    return out


def _measured(ranges: npt.NDArray[np.float64], scan: LaserScan) -> npt.NDArray[np.bool_]:
    """Beams holding a measurement: finite and within ``[range_min, range_max]``."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(ranges) & (ranges >= scan.range_min_m) & (ranges <= scan.range_max_m)


class Fault:
    """Base of every fault: identity hooks, overridden by each fault for its stage.

    ``stage`` is ``"scan"`` (per-beam corruption of each new scan), ``"timing"`` (which
    scan the controller gets), ``"command"`` (controller -> motors) or ``"drive"``
    (motors -> ground). ``new_state`` returns the fault's per-episode mutable state.
    """

    stage: ClassVar[str] = ""

    def new_state(self, dt_s: float) -> Any:
        return None

    def corrupt(self, ranges: npt.NDArray[np.float64], scan: LaserScan, rng: np.random.Generator) -> None:
        """Modify ``ranges`` (a writeable copy of ``scan.ranges_m``) in place."""

    def deliver(self, scan: LaserScan, t_s: float, state: Any, rng: np.random.Generator) -> LaserScan:
        return scan

    def command(self, v_mps: float, w_radps: float, state: Any, rng: np.random.Generator) -> tuple[float, float]:
        return v_mps, w_radps

    def drive(
        self, v_mps: float, w_radps: float, axle_m: float, state: Any, rng: np.random.Generator
    ) -> tuple[float, float]:
        return v_mps, w_radps


# ====================================================================== scan faults
@dataclass(frozen=True)
class RangeNoise(Fault):
    """Extra Gaussian range noise on every measured beam (dust film, vibration, a worse
    sensor): ``r + sigma_m * z``, clipped to ``[range_min, range_max]`` so a noisy
    measurement stays a measurement. Non-measurements (inf, NaN, out of range) pass
    through. Draws ``n`` standard normals per scan.

    Attributes:
        sigma_m: standard deviation, metres (>= 0). CLI ``noise``, level in metres.
    """

    sigma_m: float = 0.0
    stage: ClassVar[str] = "scan"

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma_m", _number(self.sigma_m, "sigma_m"))

    def corrupt(self, ranges: npt.NDArray[np.float64], scan: LaserScan, rng: np.random.Generator) -> None:
        z = rng.standard_normal(ranges.shape[0])
        if self.sigma_m == 0.0:
            return
        ok = _measured(ranges, scan)
        noisy = np.clip(ranges[ok] + self.sigma_m * z[ok], scan.range_min_m, scan.range_max_m)
        ranges[ok] = noisy


@dataclass(frozen=True)
class BeamDropout(Fault):
    """Random beams return nothing (``+inf``), independently per beam and scan: dark,
    shiny or steeply inclined surfaces. Draws ``n`` uniforms per scan.

    Attributes:
        prob: probability per beam and scan, in ``[0, 1]``. CLI ``dropout``, level a
            probability.
    """

    prob: float = 0.0
    stage: ClassVar[str] = "scan"

    def __post_init__(self) -> None:
        object.__setattr__(self, "prob", _number(self.prob, "prob", hi=1.0))

    def corrupt(self, ranges: npt.NDArray[np.float64], scan: LaserScan, rng: np.random.Generator) -> None:
        u = rng.random(ranges.shape[0])
        ranges[u < self.prob] = math.inf


@dataclass(frozen=True)
class BlindSector(Fault):
    """A sector of the window is covered (mud, a cable, a bracket): its beams return
    nothing (``+inf``) in every scan. No randomness.

    The sector is ``width_rad`` wide, centred ``offset_rad`` from straight ahead toward
    ``side`` (sensor frame, REP 103: ``-offset`` for ``"right"``, ``+offset`` for
    ``"left"``). The default centre, 45 degrees toward the wall, sits in the middle of
    the paper's wall beams (0 to -90 degrees), where a blinded sector hurts the fit most.

    Attributes:
        width_rad: sector width, radians, in ``[0, 2 pi]``. CLI ``blind-sector``, level
            in degrees.
        offset_rad: centre of the sector from straight ahead toward ``side``, radians.
        side: ``"right"`` or ``"left"``.
    """

    width_rad: float = 0.0
    offset_rad: float = math.pi / 4.0
    side: str = "right"
    stage: ClassVar[str] = "scan"

    def __post_init__(self) -> None:
        object.__setattr__(self, "width_rad", _number(self.width_rad, "width_rad", hi=_TWO_PI))
        object.__setattr__(self, "offset_rad", _number(self.offset_rad, "offset_rad", lo=-math.pi, hi=math.pi))
        check_side(self.side)

    @property
    def centre_rad(self) -> float:
        """Sensor-frame angle of the sector's centre, radians."""
        return side_sign(self.side) * self.offset_rad

    def mask(self, scan: LaserScan) -> npt.NDArray[np.bool_]:
        """``(n,)`` True for the beams inside the sector."""
        n = scan.ranges_m.shape[0]
        angles = scan.angle_min_rad + scan.angle_increment_rad * np.arange(n)
        rel = (angles - self.centre_rad + math.pi) % _TWO_PI - math.pi
        return np.abs(rel) <= 0.5 * self.width_rad + 1e-12

    def corrupt(self, ranges: npt.NDArray[np.float64], scan: LaserScan, rng: np.random.Generator) -> None:
        if self.width_rad > 0.0:
            ranges[self.mask(scan)] = math.inf


@dataclass(frozen=True)
class SpuriousReturns(Fault):
    """Short false echoes from dust, rain or insects: with probability ``prob`` per beam
    and scan, the beam reports a range uniform in ``[range_min, min(r, max_range_m)]``
    where ``r`` is the true reading (``range_max`` when there was no return): something
    in the beam's path, never behind the surface it would have hit. Draws ``2 n``
    uniforms per scan.

    Attributes:
        prob: probability per beam and scan, in ``[0, 1]``. CLI ``spurious``, level a
            probability.
        max_range_m: farthest a spurious echo appears, metres (> 0); 1 m by default,
            the near field where airborne dust returns light.
    """

    prob: float = 0.0
    max_range_m: float = 1.0
    stage: ClassVar[str] = "scan"

    def __post_init__(self) -> None:
        object.__setattr__(self, "prob", _number(self.prob, "prob", hi=1.0))
        max_r = _number(self.max_range_m, "max_range_m")
        if max_r <= 0.0:
            raise ConfigError(f"must be > 0, got {max_r:g}", field="max_range_m")
        object.__setattr__(self, "max_range_m", max_r)

    def corrupt(self, ranges: npt.NDArray[np.float64], scan: LaserScan, rng: np.random.Generator) -> None:
        n = ranges.shape[0]
        hit = rng.random(n) < self.prob
        u = rng.random(n)
        if not hit.any():
            return
        ok = _measured(ranges, scan)
        cap = np.where(ok, ranges, scan.range_max_m)
        cap = np.minimum(np.nan_to_num(cap, posinf=self.max_range_m), self.max_range_m)
        lo = scan.range_min_m
        hit &= cap > lo
        ranges[hit] = lo + (cap[hit] - lo) * u[hit]


# ====================================================================== timing faults
class _Delivered:
    """Per-episode state of a timing fault: the scan handed on last."""

    __slots__ = ("current", "last_input", "phase_s", "queue")

    def __init__(self) -> None:
        self.current: LaserScan | None = None
        self.last_input: LaserScan | None = None
        self.phase_s = math.nan
        self.queue: deque[tuple[float, LaserScan]] = deque()


@dataclass(frozen=True)
class StaleScans(Fault):
    """The scan stops updating for a while (a USB hiccup, a stalled driver): during a
    stall the controller keeps getting the last scan from before it.

    Stalls of ``duration_s`` begin every ``interval_s`` seconds; the first at
    ``first_s``, or at a time uniform in ``[0, interval_s)`` drawn once per episode when
    ``first_s`` is None. ``duration_s >= interval_s`` (or ``inf``) stalls the lidar for
    good from the first onset on. The same scan object is handed on during a stall,
    exactly as the simulator does between the scans of a slow lidar, so a consumer
    that watches for new scans (the ROS nodes' watchdog) sees none.

    Attributes:
        duration_s: length of each stall, seconds (>= 0, may be ``inf``). CLI ``stale``,
            level in seconds (per 10 s).
        interval_s: time between stall onsets, seconds (> 0, may be ``inf``: one stall).
        first_s: onset of the first stall, seconds (>= 0), or None for a random phase.
    """

    duration_s: float = 0.0
    interval_s: float = 10.0
    first_s: float | None = None
    stage: ClassVar[str] = "timing"

    def __post_init__(self) -> None:
        object.__setattr__(self, "duration_s", _number(self.duration_s, "duration_s", allow_inf=True))
        interval = _number(self.interval_s, "interval_s", allow_inf=True)
        if interval <= 0.0:
            raise ConfigError(f"must be > 0, got {interval:g}", field="interval_s")
        object.__setattr__(self, "interval_s", interval)
        if self.first_s is not None:
            object.__setattr__(self, "first_s", _number(self.first_s, "first_s"))

    def new_state(self, dt_s: float) -> _Delivered:
        return _Delivered()

    def stalled(self, t_s: float, phase_s: float) -> bool:
        """Whether ``t_s`` falls inside a stall when the first one starts at ``phase_s``."""
        if self.duration_s <= 0.0 or t_s + _TIME_TOL_S < phase_s:
            return False
        since = t_s - phase_s
        if math.isinf(self.interval_s) or self.duration_s >= self.interval_s:
            return since + _TIME_TOL_S >= 0.0 and since < self.duration_s - _TIME_TOL_S
        into = since - self.interval_s * math.floor(since / self.interval_s + _TIME_TOL_S)
        return into < self.duration_s - _TIME_TOL_S

    def deliver(self, scan: LaserScan, t_s: float, state: _Delivered, rng: np.random.Generator) -> LaserScan:
        if math.isnan(state.phase_s):
            # Drawn even when first_s is given, so the stream does not depend on it.
            u = rng.random()
            span = self.interval_s if math.isfinite(self.interval_s) else 0.0
            state.phase_s = self.first_s if self.first_s is not None else u * span
        if state.current is None or not self.stalled(t_s, state.phase_s):
            state.current = scan
        return state.current


@dataclass(frozen=True)
class ScanLatency(Fault):
    """Scans reach the controller ``latency_s`` after they were taken (a slow driver,
    a busy network): a scan stamped ``t`` (its arrival time when unstamped) becomes
    available at ``t + latency_s``; the controller gets the newest one available. The
    first scan is also given to the steps before it is due, as if the robot, at rest
    at its start, had been standing there for ``latency_s`` already.

    Attributes:
        latency_s: seconds (>= 0). CLI ``latency``, level in seconds.
    """

    latency_s: float = 0.0
    stage: ClassVar[str] = "timing"

    def __post_init__(self) -> None:
        object.__setattr__(self, "latency_s", _number(self.latency_s, "latency_s"))

    def new_state(self, dt_s: float) -> _Delivered:
        return _Delivered()

    def deliver(self, scan: LaserScan, t_s: float, state: _Delivered, rng: np.random.Generator) -> LaserScan:
        if scan is not state.last_input:
            state.last_input = scan
            taken = scan.stamp_s if scan.stamp_s is not None else t_s
            state.queue.append((taken + self.latency_s, scan))
        while state.queue and state.queue[0][0] <= t_s + _TIME_TOL_S:
            state.current = state.queue.popleft()[1]
        if state.current is None:
            state.current = state.queue[0][1]
        return state.current


# ====================================================================== drive faults
class _Fifo:
    __slots__ = ("buf", "head")

    def __init__(self, n: int) -> None:
        self.buf = np.zeros((n, 2))
        self.head = 0


@dataclass(frozen=True)
class ActuationDelay(Fault):
    """Extra delay between the controller's command and the motors (a slow bus, a
    motor controller's filter), on top of the robot's own ``delay_s``; rounded to whole
    control steps like it (``robot.delay_steps``). The motors start from rest.

    Attributes:
        delay_s: seconds (>= 0). CLI ``delay``, level in seconds.
    """

    delay_s: float = 0.0
    stage: ClassVar[str] = "command"

    def __post_init__(self) -> None:
        object.__setattr__(self, "delay_s", _number(self.delay_s, "delay_s"))

    def new_state(self, dt_s: float) -> _Fifo:
        return _Fifo(delay_steps(self.delay_s, dt_s))

    def command(self, v_mps: float, w_radps: float, state: _Fifo, rng: np.random.Generator) -> tuple[float, float]:
        n = state.buf.shape[0]
        if n == 0:
            return v_mps, w_radps
        h = state.head
        v_out, w_out = float(state.buf[h, 0]), float(state.buf[h, 1])
        state.buf[h, 0] = v_mps
        state.buf[h, 1] = w_radps
        state.head = (h + 1) % n
        return v_out, w_out


@dataclass(frozen=True)
class WheelSlip(Fault):
    """Loss of traction (a wet or dusty floor): each step each wheel's ground speed is
    its motor speed times ``1 - s``, ``s = min(|sigma * z|, 1)`` drawn per wheel, so a
    wheel only ever loses speed and unequal losses turn the robot. Draws 2 normals per
    step. (The robot's own ``slip_sigma`` is symmetric noise; this is traction loss.)

    Attributes:
        sigma: scale of the lost fraction, dimensionless (>= 0). CLI ``slip``, level
            dimensionless (0.1 = a typical loss of 8 % per wheel, mean of ``|z|`` 0.8).
    """

    sigma: float = 0.0
    stage: ClassVar[str] = "drive"

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma", _number(self.sigma, "sigma"))

    def drive(
        self, v_mps: float, w_radps: float, axle_m: float, state: Any, rng: np.random.Generator
    ) -> tuple[float, float]:
        z_left = rng.standard_normal()
        z_right = rng.standard_normal()
        if self.sigma == 0.0:
            return v_mps, w_radps
        half = 0.5 * w_radps * axle_m
        vl = (v_mps - half) * (1.0 - min(abs(self.sigma * z_left), 1.0))
        vr = (v_mps + half) * (1.0 - min(abs(self.sigma * z_right), 1.0))
        return 0.5 * (vl + vr), (vr - vl) / axle_m


# ====================================================================== the injector
class FaultInjector:
    """The per-episode state of a sequence of faults and the four hooks.

    Args:
        faults: the faults, applied in this order within each hook.
        rng: the episode's generator; one child per fault is spawned from it
            (``Generator.spawn``, which needs a generator made from a seed, e.g.
            ``np.random.default_rng(seed)``), so its own stream is not advanced.
        dt_s: control period, seconds (> 0).
        axle_m: wheel separation, metres (> 0), for ``on_drive``.

    Raises:
        ConfigError: ``field="faults"`` for something that is not a ``Fault``;
            ``field="rng"`` for a generator that cannot spawn.
    """

    def __init__(self, faults: Sequence[Fault], rng: np.random.Generator, *, dt_s: float, axle_m: float) -> None:
        self.faults = check_faults(faults)
        try:
            self._rngs = rng.spawn(len(self.faults)) if self.faults else []
        except (TypeError, ValueError, AttributeError) as err:
            raise ConfigError(
                f"faults need a generator made from a seed (np.random.default_rng(seed)) to spawn from: {err}",
                field="rng",
            ) from None
        self._states = [f.new_state(dt_s) for f in self.faults]
        self.axle_m = float(axle_m)
        self._scan = [i for i, f in enumerate(self.faults) if f.stage == "scan"]
        self._timing = [i for i, f in enumerate(self.faults) if f.stage == "timing"]
        self._command = [i for i, f in enumerate(self.faults) if f.stage == "command"]
        self._drive = [i for i, f in enumerate(self.faults) if f.stage == "drive"]

    def on_scan(self, scan: LaserScan) -> LaserScan:
        """A new lidar scan with the per-beam faults applied (the same object when none)."""
        if not self._scan:
            return scan
        ranges = np.array(scan.ranges_m, dtype=np.float64)  # a writeable copy
        for i in self._scan:
            self.faults[i].corrupt(ranges, scan, self._rngs[i])
        return LaserScan(
            angle_min_rad=scan.angle_min_rad,
            angle_increment_rad=scan.angle_increment_rad,
            ranges_m=ranges,
            range_min_m=scan.range_min_m,
            range_max_m=scan.range_max_m,
            stamp_s=scan.stamp_s,
            intensities=scan.intensities,
        )

    def on_step(self, scan: LaserScan, t_s: float) -> LaserScan:
        """The scan the controller gets at control time ``t_s`` (timing faults)."""
        for i in self._timing:
            scan = self.faults[i].deliver(scan, t_s, self._states[i], self._rngs[i])
        return scan

    def on_command(self, v_mps: float, w_radps: float) -> tuple[float, float]:
        """The command on its way to the motors (command faults)."""
        for i in self._command:
            v_mps, w_radps = self.faults[i].command(v_mps, w_radps, self._states[i], self._rngs[i])
        return v_mps, w_radps

    def on_drive(self, v_mps: float, w_radps: float) -> tuple[float, float]:
        """The twist on its way from the motors to the ground (drive faults)."""
        for i in self._drive:
            v_mps, w_radps = self.faults[i].drive(v_mps, w_radps, self.axle_m, self._states[i], self._rngs[i])
        return v_mps, w_radps


def check_faults(faults: Any) -> tuple[Fault, ...]:
    """``faults`` as a tuple of ``Fault`` objects (None -> empty).

    Raises:
        ConfigError: ``field="faults[i]"`` for an entry that is not a ``Fault``.
    """
    if faults is None:
        return ()
    if isinstance(faults, Fault):
        return (faults,)
    out = tuple(faults)
    for i, f in enumerate(out):
        if not isinstance(f, Fault) or not f.stage:
            raise ConfigError(f"expected a fault object, got {type(f).__name__}", field=f"faults[{i}]")
    return out


# ====================================================================== CLI names
@dataclass(frozen=True)
class FaultKind:
    """A fault as the command line knows it: one number, its level, in ``unit``.

    Attributes:
        name: CLI name (``noise``, ``dropout``, ...).
        unit: unit of the level, for ``--help``, the CSV and the plot's axis.
        description: one line.
        default_levels: the sweep ``wallfollow stress`` runs without ``--levels``.
        build: ``(level, side) -> Fault``.
    """

    name: str
    unit: str
    description: str
    default_levels: tuple[float, ...]
    build: Callable[[float, str], Fault]


def _stale(level: float, side: str) -> Fault:
    return StaleScans(duration_s=level, interval_s=10.0)


FAULT_KINDS: dict[str, FaultKind] = {
    k.name: k
    for k in (
        FaultKind("noise", "m", "extra Gaussian range noise, sigma in metres",
                  (0.0, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5), lambda lv, side: RangeNoise(lv)),
        FaultKind("dropout", "probability", "beams returning nothing, probability per beam and scan",
                  (0.0, 0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95), lambda lv, side: BeamDropout(lv)),
        FaultKind("blind-sector", "deg", "a blinded sector centred 45 deg toward the wall, width in degrees",
                  (0.0, 15.0, 30.0, 45.0, 60.0, 90.0),
                  lambda lv, side: BlindSector(math.radians(lv), side=side)),
        FaultKind("spurious", "probability", "short false echoes (dust, rain) within 1 m, probability per beam and scan",
                  (0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2), lambda lv, side: SpuriousReturns(lv)),
        FaultKind("stale", "s", "the scan freezes for this many seconds every 10 s",
                  (0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0), _stale),
        FaultKind("latency", "s", "scans reach the controller this many seconds late",
                  (0.0, 0.1, 0.2, 0.4, 0.8, 1.2, 1.6), lambda lv, side: ScanLatency(lv)),
        FaultKind("delay", "s", "extra actuation delay, seconds (whole control steps)",
                  (0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0), lambda lv, side: ActuationDelay(lv)),
        FaultKind("slip", "dimensionless", "wheel traction loss, sigma of the lost fraction per wheel and step",
                  (0.0, 0.05, 0.1, 0.2, 0.3, 0.5), lambda lv, side: WheelSlip(lv)),
    )
}  # fmt: skip


def fault_names() -> tuple[str, ...]:
    """The CLI fault names."""
    return tuple(FAULT_KINDS)


def fault_from_level(name: str, level: float, *, side: str = "right") -> Fault:
    """The fault ``name`` at ``level`` (in ``FAULT_KINDS[name].unit``) for a robot
    following the ``side`` wall.

    Raises:
        ConfigError: ``field="fault"`` for an unknown name, ``field="levels"`` for a
            level the fault refuses (the message says why).
    """
    kind = FAULT_KINDS.get(name) if isinstance(name, str) else None
    if kind is None:
        raise ConfigError(f"unknown fault {name!r}; valid faults: {', '.join(FAULT_KINDS)}", field="fault")
    try:
        return kind.build(level, side)
    except ConfigError as err:
        raise ConfigError(f"{name} level {level!r}: {err.field}: {err.message}", field="levels") from None
