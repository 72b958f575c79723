"""``Strategies``: one strategy per decision point, the ``PAPER`` and ``DVW_PLUS`` presets."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from ...errors import ConfigError
from .derivative import DerivativeStrategy, FilteredRate, StepDifference
from .fit import FitStrategy, LeastSquaresFit, TotalLeastSquaresFit
from .lost_wall import ArcRecovery, HoldThenSearch, LostWallStrategy
from .measure import FittedLine, MeasureStrategy, NearestSurface
from .speed import ClearanceSpeed, PaperSpeed, SpeedStrategy
from .steer import FixedGainPD, PaperPD, SpeedScheduledPD, SteerStrategy
from .target import PassClearance, TargetStrategy, WallDistance

__all__ = ["DVW_PLUS", "PAPER", "PRESETS", "Strategies"]


_KINDS: dict[str, dict[str, type]] = {
    "fit": {"ols": LeastSquaresFit, "tls": TotalLeastSquaresFit},
    "measure": {"line": FittedLine, "nearest": NearestSurface},
    "target": {"wall": WallDistance, "pass": PassClearance},
    "speed": {"paper": PaperSpeed, "clearance": ClearanceSpeed},
    "derivative": {"step": StepDifference, "rate": FilteredRate},
    "steer": {"paper": PaperPD, "scheduled": SpeedScheduledPD, "fixed": FixedGainPD},
    "lost_wall": {"hold-search": HoldThenSearch, "arc": ArcRecovery},
}


@dataclass(frozen=True)
class Strategies:
    """One strategy per decision point of a DVW step (``DVWPlusController`` composes them).

    ``Strategies()`` is the paper: composed, it gives ``DVWController``'s commands, so a
    caller that sees ``is_paper`` may run the paper's controller (or its compiled step)
    instead.
    """

    fit: FitStrategy = LeastSquaresFit()
    measure: MeasureStrategy = FittedLine()
    target: TargetStrategy = WallDistance()
    speed: SpeedStrategy = PaperSpeed()
    derivative: DerivativeStrategy = StepDifference()
    steer: SteerStrategy = PaperPD()
    lost_wall: LostWallStrategy = HoldThenSearch()

    def __post_init__(self) -> None:
        for name, kinds in _KINDS.items():
            value = getattr(self, name)
            if not isinstance(value, tuple(kinds.values())):
                valid = ", ".join(k.__name__ for k in kinds.values())
                raise ConfigError(f"expected one of {valid}, got {type(value).__name__}", field=name)

    @property
    def is_paper(self) -> bool:
        """True when every strategy is the paper's choice."""
        return self == PAPER

    def replace(self, **changes: Any) -> Strategies:
        """A copy with some strategies swapped, e.g. ``replace(fit=LeastSquaresFit())``."""
        return Strategies(**{**{f.name: getattr(self, f.name) for f in fields(self)}, **changes})

    def to_dict(self) -> dict[str, Any]:
        """``{point: {"kind": name, field: value, ...}}``; ``from_dict`` round-trips it."""
        out: dict[str, Any] = {}
        for name, kinds in _KINDS.items():
            value = getattr(self, name)
            kind = next(k for k, cls in kinds.items() if isinstance(value, cls))
            out[name] = {"kind": kind, **{f.name: getattr(value, f.name) for f in fields(value)}}
        return out

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any], source: str | None = None) -> Strategies:
        """Strategies from ``{point: {"kind": name, ...fields}}``; missing points are
        the paper's.

        Raises:
            ConfigError: naming ``source`` and the dotted field for an unknown point,
                kind or field, or a bad value.
        """
        if not isinstance(mapping, Mapping):
            raise ConfigError(f"expected a mapping, got {type(mapping).__name__}", source=source)
        kwargs: dict[str, Any] = {}
        for point, spec in mapping.items():
            if point not in _KINDS:
                raise ConfigError(f"unknown strategy point; valid: {', '.join(_KINDS)}", source=source, field=str(point))
            if not isinstance(spec, Mapping) or "kind" not in spec:
                raise ConfigError("expected a mapping with a 'kind'", source=source, field=str(point))
            kinds = _KINDS[point]
            kind = spec["kind"]
            if kind not in kinds:
                raise ConfigError(
                    f"unknown kind {kind!r}; valid: {', '.join(kinds)}", source=source, field=f"{point}.kind"
                )
            klass = kinds[kind]
            names = {f.name for f in fields(klass)}
            args = {k: v for k, v in spec.items() if k != "kind"}
            for key in args:
                if key not in names:
                    valid = ", ".join(sorted(names)) or "(none)"
                    raise ConfigError(f"unknown key; valid: {valid}", source=source, field=f"{point}.{key}")
            try:
                kwargs[point] = klass(**args)
            except ConfigError as err:
                raise ConfigError(err.message, source=source, field=err.field) from None
        return cls(**kwargs)


PAPER = Strategies()

#: The ``dvw-plus`` preset: every strategy the train-world ablation kept
#: (``docs/beyond.md``, ``benchmarks/bench_ablation.py``). The robot steers on the
#: nearest surface seen from a probe ahead (``NearestSurface``) with the path-following
#: law at fixed gains (``FixedGainPD``: scheduling them with the speed did not help on
#: the train worlds, 0.022 -> 0.023 m paper-sim, 0.020 -> 0.030 m paper-robot); the
#: derivative strategy is kept for
#: bundles that compose ``PaperPD``, which reads its D inputs (this law does not).
#: The TLS / Huber fit is not in it: on the train worlds it raised the mean true wall
#: error on both profiles (0.078 -> 0.081 m paper-sim, 0.102 -> 0.107 m paper-robot).
#: ``PassClearance`` passes obstacles beyond the robot's track with a clearance, and
#: turns round those it cannot pass, where the paper's target stops at them
#: (``docs/controller.md``, "Target").
#: The probe and the distance gain follow the drive's delay (``delay_lead``,
#: ``delay_soften_per_s``): on an ideal drive a 0.45 s probe and a gain of 4 hold the
#: walls of small rooms, which the 0.6 s probe and the gain of 2 settle too slowly for;
#: a 0.2 s late drive gets the 0.6 s probe and the gain of 2 (``docs/controller.md``,
#: "Delay-aware probe and gain").
DVW_PLUS = Strategies(
    fit=LeastSquaresFit(),
    measure=NearestSurface(lookahead_s=0.45, delay_lead=0.75),
    target=PassClearance(),
    speed=ClearanceSpeed(lat_delay_soften_per_s=5.0),
    derivative=FilteredRate(),
    steer=FixedGainPD(k_d_per_m2=4.0, delay_soften_per_s=5.0),
    lost_wall=ArcRecovery(),
)

PRESETS: Mapping[str, Strategies] = {"paper": PAPER, "dvw-plus": DVW_PLUS}
