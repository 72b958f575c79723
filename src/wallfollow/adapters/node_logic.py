"""What a ROS node does between its callbacks and its publishers, free of ROS.

Both nodes are thin: they turn ROS messages and clocks into the plain calls of
``NodeLogic`` and its plain results back into messages. ``build_node_logic`` is their one
start-up path (parameters -> controller -> ``SafetyGate`` -> sink); ``MessageSink`` builds
the messages from classes passed in (``import_ros_messages`` in a ROS environment, stand-ins
in the tests), so everything that decides something is unit-tested without ROS.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from typing import Any, Protocol

from ..runs.markers import MarkerSpec, fill_marker, wall_markers
from .diagnostics import (
    DIAGNOSTIC_NAME,
    DiagnosticSummary,
    EventLog,
    diagnostic_summary,
    fill_diagnostic_array,
)
from .ros_params import NodeParams, split_ros_params
from .safety import GateStep, Level, SafetyGate, Twist2D

__all__ = [
    "MessageSink",
    "NodeLogic",
    "OutputSink",
    "build_node_logic",
    "fill_twist",
    "import_ros_messages",
]


def fill_twist(msg: Any, twist: Twist2D) -> Any:
    """Write ``twist`` into a ``geometry_msgs/Twist`` (ROS 1 or 2); returns ``msg``.

    All six fields are written (as Python floats, which ROS 2 requires), so a reused
    message never carries an old value.
    """
    msg.linear.x = float(twist.linear_x_mps)
    msg.linear.y = 0.0
    msg.linear.z = 0.0
    msg.angular.x = 0.0
    msg.angular.y = 0.0
    msg.angular.z = float(twist.angular_z_radps)
    return msg


# ====================================================================== the node's logic
class OutputSink(Protocol):
    """What a ROS node supplies to ``NodeLogic``: its publishers and its logger."""

    def publish_twist(self, twist: Twist2D) -> None: ...

    def publish_markers(self, specs: tuple[MarkerSpec, ...], header: Any) -> None: ...

    def publish_diagnostics(self, summary: DiagnosticSummary, hardware_id: str) -> None: ...

    def log(self, level: Level, line: str) -> None: ...


class NodeLogic:
    """Everything a ROS node does between its callbacks and its publishers.

    The ROS 1 and ROS 2 nodes call ``on_scan`` / ``on_timer`` / ``on_shutdown`` from their
    callbacks; this class reads the node clock (``clock()``, seconds), runs the
    ``SafetyGate`` and tells the ``sink`` what to publish and log:

    * a twist whenever the gate has one, with a diagnostics status for it (when
      ``publish_diagnostics``);
    * markers for every scan that converted, in that scan's header (frame and stamp),
      and "delete" markers when the watchdog fires, so rviz shows no stale wall;
    * every event through ``EventLog`` (repeating kinds at most once a second).

    Callbacks may come from different threads (rospy): one lock serialises them, and the
    clock is read inside it, so the gate never sees time run backwards because two
    threads raced; after ``on_shutdown`` has sent its zero nothing else is published.
    """

    def __init__(
        self, gate: SafetyGate, params: NodeParams, sink: OutputSink, clock: Callable[[], float]
    ):
        self.gate = gate
        self.clock = clock
        self.params = params
        self.sink = sink
        self.events = EventLog(1.0)
        self.lock = threading.Lock()
        self.shut_down = False
        self.last_header: Any = None

    def on_scan(self, msg: Any) -> None:
        with self.lock:
            if self.shut_down:
                return
            step = self.gate.on_scan(msg, self.clock())
            header = None
            if step.scan is not None:
                header = getattr(msg, "header", None)
                self.last_header = header
            self._emit(step, marker_header=header)

    def on_timer(self) -> None:
        with self.lock:
            if self.shut_down:
                return
            step = self.gate.on_timer(self.clock())
            stale = any(e.kind == "scan-timeout" for e in step.events)
            self._emit(step, marker_header=self.last_header if stale else None)

    def on_shutdown(self) -> bool:
        """Publish the final zero; False (and nothing published) if already done."""
        with self.lock:
            if self.shut_down:
                return False
            self.shut_down = True
            self._emit(self.gate.shutdown(self.clock()), marker_header=None)
            return True

    def _emit(self, step: GateStep, *, marker_header: Any) -> None:
        for event in step.events:
            line = self.events.due(event)
            if line is not None:
                try:
                    self.sink.log(event.level, f"{event.kind}: {line}")
                except Exception:  # a logging failure must not stop the twist below
                    pass
        if step.twist is not None:
            self.sink.publish_twist(step.twist)
            if self.params.publish_diagnostics:
                frame = getattr(self.last_header, "frame_id", "") or ""
                self.sink.publish_diagnostics(diagnostic_summary(step), str(frame))
        if self.params.publish_markers and marker_header is not None:
            self.sink.publish_markers(wall_markers(step.command), marker_header)


# ====================================================================== messages
def import_ros_messages() -> dict[str, type]:
    """The message classes the nodes use, by name; ROS 1 and ROS 2 spell them alike.

    Raises:
        ImportError: outside a ROS environment.
    """
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Point, Twist, TwistStamped
    from sensor_msgs.msg import LaserScan as LaserScanMsg
    from std_msgs.msg import Header
    from visualization_msgs.msg import Marker

    return dict(
        DiagnosticArray=DiagnosticArray,
        DiagnosticStatus=DiagnosticStatus,
        KeyValue=KeyValue,
        Point=Point,
        Twist=Twist,
        TwistStamped=TwistStamped,
        LaserScan=LaserScanMsg,
        Header=Header,
        Marker=Marker,
    )


class MessageSink:
    """An ``OutputSink`` that builds ROS messages and hands them to publish functions.

    Everything ROS-version specific is passed in, so ROS 1 and ROS 2 share the message
    building (and the tests can check it with stand-in classes).

    Args:
        msgs: message classes by name, as ``import_ros_messages`` returns them.
        params: the node's parameters (``twist_stamped``, ``twist_frame_id``).
        publish: ``"cmd_vel"``, ``"markers"``, ``"diagnostics"`` -> a function that
            publishes one message on that topic.
        stamp_now: returns the current time as a header stamp of this ROS version.
        loggers: ``Level`` -> a function that logs one line.
    """

    def __init__(
        self,
        msgs: Mapping[str, Any],
        params: NodeParams,
        *,
        publish: Mapping[str, Callable[[Any], None]],
        stamp_now: Callable[[], Any],
        loggers: Mapping[Level, Callable[[str], None]],
    ):
        self.msgs = msgs
        self.params = params
        self.publish = publish
        self.stamp_now = stamp_now
        self.loggers = loggers

    def publish_twist(self, twist: Twist2D) -> None:
        if self.params.twist_stamped:
            msg = self.msgs["TwistStamped"]()
            msg.header.stamp = self.stamp_now()
            msg.header.frame_id = self.params.twist_frame_id
            fill_twist(msg.twist, twist)
        else:
            msg = fill_twist(self.msgs["Twist"](), twist)
        self.publish["cmd_vel"](msg)

    def publish_markers(self, specs: tuple[MarkerSpec, ...], header: Any) -> None:
        for spec in specs:
            self.publish["markers"](
                fill_marker(
                    self.msgs["Marker"](), spec, header=header, point_factory=self.msgs["Point"]
                )
            )

    def publish_diagnostics(self, summary: DiagnosticSummary, hardware_id: str) -> None:
        header = self.msgs["Header"]()
        header.stamp = self.stamp_now()
        msg = fill_diagnostic_array(
            self.msgs["DiagnosticArray"](),
            summary,
            header=header,
            status_factory=self.msgs["DiagnosticStatus"],
            key_value_factory=self.msgs["KeyValue"],
            name=DIAGNOSTIC_NAME,
            hardware_id=hardware_id,
        )
        self.publish["diagnostics"](msg)

    def log(self, level: Level, line: str) -> None:
        self.loggers[level](f"wallfollow: {line}")


def build_node_logic(
    values: Mapping[str, Any],
    *,
    source: str,
    clock: Callable[[], float],
    make_sink: Callable[[NodeParams], OutputSink],
) -> NodeLogic:
    """From a node's ROS parameters to its ``NodeLogic``: the one start-up path of both nodes.

    Maps ``values`` with ``split_ros_params``, builds the ``DVWController``, a
    ``SafetyGate`` limited to its ``v_max_mps`` and started at ``clock()``, and the sink
    (``make_sink(node_params)`` creates the publishers), and logs one line saying what
    the node will do.

    Raises:
        ConfigError: from ``split_ros_params``, naming ``source`` and the parameter.
    """
    from ..control.dvw import DVWController

    dvw, node = split_ros_params(values, source=source)
    gate = SafetyGate(
        DVWController(dvw),
        v_max_mps=dvw.v_max_mps,
        scan_timeout_s=node.scan_timeout_s,
        start_s=clock(),
    )
    sink = make_sink(node)
    sink.log(
        Level.OK,
        f"following the {dvw.side} wall at {dvw.d_wall_m:.3g} m, v_max {dvw.v_max_mps:.3g} m/s, "
        f"scan timeout {node.scan_timeout_s:.3g} s",
    )
    return NodeLogic(gate, node, sink, clock)
