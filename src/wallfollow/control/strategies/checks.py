"""The number checks every strategy's ``__post_init__`` uses (a dotted field name)."""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import fields
from typing import Any

from ...errors import ConfigError

__all__ = ["check_field", "check_float_fields"]


def check_field(owner: str, name: str, value: Any, *, low: float, strict: bool = True, integer: bool = False) -> None:
    bad_type = isinstance(value, bool) or not isinstance(value, (int, float))
    if integer and not bad_type and not float(value).is_integer():
        bad_type = True
    if bad_type or not math.isfinite(value) or (value <= low if strict else value < low):
        rel = ">" if strict else ">="
        kind = "an integer" if integer else "a finite number"
        raise ConfigError(f"must be {kind} {rel} {low:g}, got {value!r}", field=f"{owner}.{name}")


def check_float_fields(strategy: Any, owner: str, *, zero_ok: Collection[str] = ()) -> None:
    """Every field of the frozen dataclass ``strategy`` a finite number ``> 0`` (``>= 0``
    for the names in ``zero_ok``), stored back as a float."""
    for f in fields(strategy):
        value = getattr(strategy, f.name)
        check_field(owner, f.name, value, low=0.0, strict=f.name not in zero_ok)
        object.__setattr__(strategy, f.name, float(value))
