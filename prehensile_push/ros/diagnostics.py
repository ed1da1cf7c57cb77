"""Per-node ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), as diagnostic_updater publishes it.

Once a second of the node's clock each node publishes one DiagnosticStatus named
``<node>: state`` (hardware_id ``prehensile_push``): its level and message (OK "running", WARN
with the reason of a safe hold), the achieved rate of each counted loop or stream against its
nominal rate, and the counts of what it rejected (malformed or non-finite input, refused
parameter sets). Written against the rclpy API (timers, publishers), so it runs on every
backend; hand-written because diagnostic_updater's Python package is not in our minimal Jazzy
and carries ROS-only dependencies.
"""
from typing import Any

import prehensile_push.ros as ros

OK, WARN, ERROR, STALE = 0, 1, 2, 3
HARDWARE_ID = "prehensile_push"


class NodeDiagnostics:
    """Counters and state of one node, published on ``/diagnostics`` every ``period_s``."""

    def __init__(self, node, nominal_rates_hz: dict[str, float] | None = None,
                 period_s: float = 1.0) -> None:
        self.node = node
        self.nominal_rates_hz = dict(nominal_rates_hz or {})
        self.counts: dict[str, int] = {name: 0 for name in self.nominal_rates_hz}
        self.rejects: dict[str, int] = {}
        self.level, self.message = OK, "running"
        self.values: dict[str, Any] = {}
        self._last_counts = dict(self.counts)
        self._last_ns: int | None = None
        self._pub = node.create_publisher(ros.DiagnosticArray, "/diagnostics", 10)
        self._timer = node.create_timer(period_s, self.publish)

    def count(self, name: str, n: int = 1) -> None:
        """One more event of a loop or stream (a control step, a message in or out)."""
        self.counts[name] = self.counts.get(name, 0) + n

    def reject(self, kind: str) -> None:
        """One more input refused (kind: e.g. 'non-finite wrench', 'parameter set')."""
        self.rejects[kind] = self.rejects.get(kind, 0) + 1

    def set_state(self, level: int, message: str) -> None:
        self.level, self.message = level, message

    def status(self, now_ns: int) -> "ros.DiagnosticStatus":
        dt_s = None if self._last_ns is None else (now_ns - self._last_ns) * 1e-9
        values = [ros.KeyValue(key="level", value=str(self.level))]
        for name, count in sorted(self.counts.items()):
            if dt_s:
                rate = (count - self._last_counts.get(name, 0)) / dt_s
                nominal = self.nominal_rates_hz.get(name)
                values.append(ros.KeyValue(key=f"{name} rate [Hz]", value=f"{rate:.1f}"
                                           + (f" (nominal {nominal:g})" if nominal else "")))
            values.append(ros.KeyValue(key=f"{name} count", value=str(count)))
        for kind, count in sorted(self.rejects.items()):
            values.append(ros.KeyValue(key=f"rejected: {kind}", value=str(count)))
        for key, value in sorted(self.values.items()):
            values.append(ros.KeyValue(key=key, value=str(value)))
        name = f"{self.node.get_name()}: state"
        return ros.DiagnosticStatus(level=bytes([self.level]) if _BYTE_LEVEL else self.level,
                                    name=name, message=self.message, hardware_id=HARDWARE_ID,
                                    values=values)

    def publish(self) -> None:
        now_ns = self.node.get_clock().now().nanoseconds
        array = ros.DiagnosticArray()
        array.header.stamp = self.node.get_clock().now().to_msg()
        array.status = [self.status(now_ns)]
        self._pub.publish(array)
        self._last_counts, self._last_ns = dict(self.counts), now_ns


#: rclpy's DiagnosticStatus.level is a ``byte`` field (Python bytes of length 1); ours an int.
_BYTE_LEVEL = ros.BACKEND == "rclpy"
