"""Reading YAML files and checking the fields that world files and map files share.

``read_yaml`` parses with ``yaml.safe_load`` semantics and refuses duplicate keys; the
``parse_*`` helpers, ``start_from_mapping`` and ``check_keys`` turn one field of the
parsed mapping into a plain checked value, or raise a ``wallfollow.errors.ConfigError``
naming the file and the dotted field. Both ``wallfollow.sim.world_loader`` and ``wallfollow.sim.maps`` build on
this module, so neither needs the other.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .._checks import real_number
from ..errors import ConfigError
from .pose import Pose

__all__ = ["check_keys", "parse_number", "parse_text", "read_yaml", "start_from_mapping"]

_START_KEYS = ("x_m", "y_m", "yaw_rad", "yaw_deg")


def parse_number(value: Any, source: str | None, field_: str, what: str = "a number") -> float:
    """A finite int or float (not a bool, not a string, not a numpy scalar) as float;
    else a ConfigError."""
    return real_number(value, field_, source=source, what=what, types=(int, float))


def check_keys(
    data: Mapping[str, Any], valid: Sequence[str], source: str | None, where: str
) -> None:
    """Refuse the first key of ``data`` that is not in ``valid``, naming it under ``where``."""
    unknown = [k for k in data if k not in valid]
    if unknown:
        key = unknown[0]
        field_ = f"{where}.{key}" if where else str(key)
        raise ConfigError(
            f"unknown key {key!r}; valid keys are: {', '.join(valid)}", source=source, field=field_
        )


def start_from_mapping(value: Any, source: str | None, field_: str = "start") -> Pose:
    """A start pose from ``{x_m, y_m, yaw_rad}`` or ``{x_m, y_m, yaw_deg}``.

    The yaw's unit is in its key, so a bare ``[x, y, yaw]`` list is refused with the
    mapping that says the same (list starts hold radians), filled in with its numbers.
    """
    if not isinstance(value, Mapping):
        raise ConfigError(_start_form_message(value, field_), source=source, field=field_)
    check_keys(value, _START_KEYS, source, field_)
    for key in ("x_m", "y_m"):
        if key not in value:
            raise ConfigError(f"missing key {key!r}", source=source, field=f"{field_}.{key}")
    has_rad, has_deg = "yaw_rad" in value, "yaw_deg" in value
    if has_rad == has_deg:
        raise ConfigError(
            "give exactly one of yaw_rad or yaw_deg", source=source, field=f"{field_}.yaw_rad"
        )
    x = parse_number(value["x_m"], source, f"{field_}.x_m")
    y = parse_number(value["y_m"], source, f"{field_}.y_m")
    if has_rad:
        yaw = parse_number(value["yaw_rad"], source, f"{field_}.yaw_rad")
    else:
        yaw = math.radians(parse_number(value["yaw_deg"], source, f"{field_}.yaw_deg"))
    return Pose(x, y, yaw)


def _start_form_message(value: Any, field_: str) -> str:
    """Why ``value`` is not a start mapping, and the mapping to write instead."""
    if isinstance(value, (list, tuple)) and len(value) == 3:
        x, y, yaw = value
        return (
            f"a list {list(value)!r} does not say the yaw's unit; write "
            f"{field_}: {{x_m: {x}, y_m: {y}, yaw_rad: {yaw}}} (or yaw_deg for degrees)"
        )
    return f"expected {{x_m, y_m, yaw_rad}} or {{x_m, y_m, yaw_deg}}, got {value!r}"


def parse_text(value: Any, source: str | None, field_: str, *, empty_ok: bool) -> str:
    """A string value; ``empty_ok=False`` refuses ``""``."""
    if not isinstance(value, str) or (not empty_ok and not value.strip()):
        kind = "a string" if empty_ok else "a non-empty string"
        raise ConfigError(f"expected {kind}, got {value!r}", source=source, field=field_)
    return value


def read_yaml(path: str | os.PathLike[str]) -> Any:
    """Parse a YAML file with ``yaml.safe_load`` semantics, refusing duplicate keys.

    Raises:
        ConfigError: the file is missing or unreadable, is not valid YAML (the message
            gives line and column), repeats a key, or is empty.
    """
    import yaml  # lazily: `import wallfollow` needs numpy only

    source = str(path)

    class _StrictLoader(yaml.SafeLoader):
        pass

    def _mapping(
        loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False
    ) -> dict[Any, Any]:
        seen: dict[Any, Any] = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:
                continue  # construct_mapping below reports an unhashable key
            if key in seen:
                line = key_node.start_mark.line + 1
                raise ConfigError(
                    f"key {key!r} appears twice (again on line {line}); remove one",
                    source=source,
                    field=str(key),
                )
            seen[key] = True
        return loader.construct_mapping(node, deep=deep)

    _StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("file not found", source=source) from None
    except IsADirectoryError:
        raise ConfigError("is a directory, expected a YAML file", source=source) from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"is not UTF-8 text ({exc.reason})", source=source) from None
    except OSError as exc:
        raise ConfigError(f"cannot read the file: {exc.strerror}", source=source) from None
    try:
        data = yaml.load(text, Loader=_StrictLoader)  # a SafeLoader subclass: safe_load semantics
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = exc.problem or exc.context or "invalid YAML"
        raise ConfigError(f"YAML syntax error{where}: {what}", source=source) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"YAML error: {exc}", source=source) from None
    if data is None:
        raise ConfigError("the file is empty", source=source)
    return data
