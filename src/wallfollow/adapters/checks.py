"""The number check of the ROS nodes' own settings, shared by their parameters and their gate."""

from __future__ import annotations

import math
from typing import Any

from ..errors import ConfigError

__all__ = ["check_float"]


def check_float(value: Any, name: str, *, positive: bool = True) -> float:
    """``value`` as a float: a real number (not a bool), finite, and > 0 unless not ``positive``.

    Raises:
        ConfigError: ``field`` = ``name``; ``"expected a number, got ..."`` or
            ``"must be a finite number > 0, got ..."``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"expected a number, got {value!r}", field=name)
    out = float(value)
    if not math.isfinite(out) or (positive and out <= 0.0):
        raise ConfigError(f"must be a finite number > 0, got {value!r}", field=name)
    return out
