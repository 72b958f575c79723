"""The followed side of the wall: one spelling, one sign, one check for the whole package.

A side is the string ``"right"`` or ``"left"`` (as in YAML, on the command line and in
``metrics.json``). Its sign is the sign of the robot-frame ``y`` of that side (REP 103:
``y`` points left), so ``-1.0`` for a right wall and ``+1.0`` for a left wall. The DVW
error ``d1 = s (d - d_wall)``, the simulator's ground-truth half-plane, the Gymnasium
reward and the baselines all use this sign; no module keeps a sign of its own.

``check_side`` is for the edges, where a value enters from a user (a YAML file, the
command line, a constructor argument); inner code takes the checked string or its
``side_sign`` as a plain number.
"""

from __future__ import annotations

from typing import Any

from .errors import ConfigError

__all__ = ["LEFT", "RIGHT", "SIDES", "check_side", "side_sign"]

RIGHT = "right"
LEFT = "left"
#: The valid sides, in the order the command line lists them.
SIDES: tuple[str, ...] = (RIGHT, LEFT)


def check_side(value: Any, *, field: str = "side", source: str | None = None) -> str:
    """``value`` when it is ``"right"`` or ``"left"``.

    Raises:
        ConfigError: ``field``, ``source``; ``"must be 'right' or 'left', got ..."``.
    """
    if not isinstance(value, str) or value not in SIDES:
        raise ConfigError(f"must be 'right' or 'left', got {value!r}", source=source, field=field)
    return value


def side_sign(side: str) -> float:
    """``-1.0`` for ``"right"``, ``+1.0`` for ``"left"`` (the sign of the side's
    robot-frame ``y``). ``side`` must already be checked."""
    return -1.0 if side == RIGHT else 1.0
