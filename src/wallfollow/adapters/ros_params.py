"""ROS parameters <-> ``DVWParams`` and the node's own ``NodeParams``, free of ROS.

``split_ros_params`` maps the node's private ROS parameters onto a ``DVWParams`` (the
same names as its fields; ``*_deg`` variants of the ``*_rad`` fields, as
``DVWParams.from_dict`` accepts) and the node's own ``NodeParams`` (``scan_timeout_s``
and friends). An unknown name or a bad value is a ``ConfigError`` naming the parameter.
``dvw_params_to_ros``, ``ros_param_defaults`` and ``ros_params_to_declare`` go the other
way, for the parameter files and for what a ROS 2 node declares.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError
from .checks import check_float

if TYPE_CHECKING:
    from ..control.dvw import DVWParams

__all__ = [
    "NodeParams",
    "dvw_params_to_ros",
    "ros_param_defaults",
    "ros_params_to_declare",
    "split_ros_params",
]


@dataclass(frozen=True)
class NodeParams:
    """The node's own parameters (everything that is not a ``DVWParams`` field).

    Attributes:
        scan_timeout_s: no scan for this long (node clock, seconds) -> zero twist until
            scans return. > 0.
        watchdog_period_s: period of the timer that checks the watchdog, seconds; the
            zero twist comes at most this long after the timeout. > 0 and
            <= ``scan_timeout_s``.
        twist_stamped: publish ``geometry_msgs/TwistStamped`` instead of ``Twist`` on
            ``cmd_vel``.
        twist_frame_id: ``header.frame_id`` of a ``TwistStamped``.
        publish_markers: publish the virtual wall as ``visualization_msgs/Marker``.
        publish_diagnostics: publish ``diagnostic_msgs/DiagnosticArray`` on
            ``/diagnostics``.

    Raises:
        ConfigError: naming the field for a wrong type or an out-of-range value.
    """

    scan_timeout_s: float = 0.5
    watchdog_period_s: float = 0.05
    twist_stamped: bool = False
    twist_frame_id: str = "base_link"
    publish_markers: bool = True
    publish_diagnostics: bool = True

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "scan_timeout_s", check_float(self.scan_timeout_s, "scan_timeout_s"))
        period = check_float(self.watchdog_period_s, "watchdog_period_s")
        if period > self.scan_timeout_s:
            raise ConfigError(
                f"must be <= scan_timeout_s ({self.scan_timeout_s}), got {period}",
                field="watchdog_period_s",
            )
        set_(self, "watchdog_period_s", period)
        for name in ("twist_stamped", "publish_markers", "publish_diagnostics"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(
                    f"expected true or false, got {getattr(self, name)!r}", field=name
                )
        if not isinstance(self.twist_frame_id, str) or not self.twist_frame_id:
            raise ConfigError(
                f"expected a non-empty string, got {self.twist_frame_id!r}", field="twist_frame_id"
            )

    @classmethod
    def from_dict(cls, values: Mapping[str, Any], *, source: str | None = None) -> NodeParams:
        """Build from a mapping of some of the field names; other keys are an error."""
        names = {f.name for f in dataclasses.fields(cls)}
        for key in values:
            if key not in names:
                raise ConfigError(
                    f"unknown node parameter; valid: {', '.join(sorted(names))}",
                    source=source,
                    field=key,
                )
        try:
            return cls(**values)
        except ConfigError as err:
            raise ConfigError(err.message, source=source, field=err.field) from None


_NODE_PARAM_NAMES = frozenset(f.name for f in dataclasses.fields(NodeParams))

# Parameters every ROS 2 node has, or that ROS tooling adds; they are not ours to check.
_IGNORED_PARAMS = frozenset({"use_sim_time", "start_type_description_service"})
_IGNORED_PREFIXES = ("qos_overrides.",)


def _dvw_params_cls() -> type[DVWParams]:
    # Imported on first use: the safety gate works with any controller and its tests
    # need no DVW.
    from ..control.dvw import DVWParams

    return DVWParams


def _dvw_fields() -> dict[str, dataclasses.Field[Any]]:
    return {f.name: f for f in dataclasses.fields(_dvw_params_cls())}


def _twin(name: str) -> str | None:
    """``x_rad`` <-> ``x_deg``: the other spelling of an angle parameter, if any."""
    if name.endswith("_rad"):
        return name[: -len("_rad")] + "_deg"
    if name.endswith("_deg"):
        return name[: -len("_deg")] + "_rad"
    return None


def _dvw_param_names() -> frozenset[str]:
    """The keys ``DVWParams.from_dict`` accepts: its fields and the ``*_deg`` angle keys."""
    return frozenset(_dvw_params_cls().valid_keys())


def _from_ros_value(value: Any, default: Any) -> Any:
    """Undo what ROS does to parameter values: lists (or rclpy's ``array.array``) for
    tuples, ``1`` for ``1.0``.

    Only conversions that cannot change a value happen here; everything else is left for
    ``DVWParams`` to reject with its own message.
    """
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if (
        isinstance(default, tuple)
        and not isinstance(value, (str, bytes))
        and hasattr(value, "__iter__")
    ):
        return tuple(
            float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in value
        )
    return value


def split_ros_params(
    values: Mapping[str, Any], *, source: str | None = None
) -> tuple[DVWParams, NodeParams]:
    """Map a node's private ROS parameters onto ``(DVWParams, NodeParams)``.

    Args:
        values: parameter name -> value, as ``rospy.get_param("~")`` or the ROS 2 node's
            parameters give them. Names are ``DVWParams`` fields (``kp_theta``,
            ``d_wall_m``, ...), the ``*_deg`` spelling of a ``*_rad`` field
            (``wall_beam_angles_deg``), or ``NodeParams`` fields. ``use_sim_time`` and
            ``qos_overrides.*`` are ROS's own and ignored.
        source: what to name in errors, e.g. ``"ROS parameters of /wallfollow"``.

    Returns:
        The controller's parameters (defaults for what is not given) and the node's.

    Raises:
        ConfigError: ``source`` and ``field`` set, for an unknown name (listing the
            valid ones), both spellings of one angle, or a bad value.
    """
    dvw_names = _dvw_param_names()
    fields = _dvw_fields()
    dvw_values: dict[str, Any] = {}
    node_values: dict[str, Any] = {}
    for key, value in values.items():
        if key in _IGNORED_PARAMS or key.startswith(_IGNORED_PREFIXES):
            continue
        if key in _NODE_PARAM_NAMES:
            node_values[key] = value
        elif key in dvw_names:
            field = fields.get(key) or fields[_twin(key) or key]
            default = field.default if field.default is not dataclasses.MISSING else None
            dvw_values[key] = _from_ros_value(value, default)
        else:
            valid = ", ".join(sorted(dvw_names | _NODE_PARAM_NAMES))
            raise ConfigError(f"unknown parameter; valid names: {valid}", source=source, field=key)
    try:
        dvw = _dvw_params_cls().from_dict(dvw_values, source=source)
    except ConfigError as err:
        if err.source is None and source is not None:
            raise ConfigError(err.message, source=source, field=err.field) from None
        raise
    return dvw, NodeParams.from_dict(node_values, source=source)


def _to_ros_value(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_to_ros_value(v) for v in value]
    if isinstance(value, bool):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    return value


def dvw_params_to_ros(params: DVWParams) -> dict[str, Any]:
    """``params`` as ROS parameter values: field name -> bool, int, float, str or list.

    The inverse of the ``DVWParams`` half of ``split_ros_params`` (radians, the field
    names themselves).
    """
    return {f.name: _to_ros_value(getattr(params, f.name)) for f in dataclasses.fields(params)}


def ros_param_defaults() -> dict[str, Any]:
    """Every parameter the nodes read with its default: ``DVWParams`` then ``NodeParams``."""
    out = dvw_params_to_ros(_dvw_params_cls()())
    out.update({f.name: _to_ros_value(f.default) for f in dataclasses.fields(NodeParams)})
    return out


def ros_params_to_declare(given: Iterable[str]) -> dict[str, Any]:
    """The defaults a ROS 2 node declares next to the parameters the user ``given``.

    A default is left out when the user gave the other spelling of the same angle
    (``wall_beam_angles_deg`` given -> ``wall_beam_angles_rad`` not declared), so the
    two never meet in ``split_ros_params``; and when the user gave the name itself.
    """
    given_set = set(given)
    out = {}
    for name, value in ros_param_defaults().items():
        twin = _twin(name)
        if name in given_set or (twin is not None and twin in given_set):
            continue
        out[name] = value
    return out
