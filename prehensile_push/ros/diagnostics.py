"""Per-node ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), as diagnostic_updater publishes it.

Once a second of the node's clock each node publishes one DiagnosticStatus named
``<node>: state`` (hardware_id ``prehensile_push``): its level and message (OK "running", WARN
with the reason of a safe hold), the achieved rate of each counted loop or stream against its
nominal rate, the counts of what it rejected (malformed or non-finite input, refused
parameter sets) and, where a node measures one, a latency's p50/p99/max since its start
(``<name> latency p99 [ms]``). Written against the rclpy API (timers, publishers), so it runs
on every backend; hand-written because diagnostic_updater's Python package is not in our
minimal Jazzy and carries ROS-only dependencies.
"""
import math
from typing import Any

import numpy as np

import prehensile_push.ros as ros

OK, WARN, ERROR, STALE = 0, 1, 2, 3
HARDWARE_ID = "prehensile_push"


class LatencyHistogram:
    """Latencies over a whole run in fixed bins: p50/p99/max without keeping every sample.

    Bins of ``resolution_s`` up to ``limit_s`` and one overflow bin; percentiles report a bin's
    upper edge (so they err high by at most one bin), the maximum is exact. Hand-written rather
    than HdrHistogram: a numpy array of counts is all a 100 Hz loop needs, and it adds no
    dependency to the robot side.
    """

    def __init__(self, resolution_s: float = 5e-5, limit_s: float = 0.5) -> None:
        self.resolution_s = resolution_s
        self.counts = np.zeros(int(round(limit_s / resolution_s)) + 1, dtype=np.int64)
        self.max_s = -math.inf

    def record(self, latency_s: float) -> None:
        if not math.isfinite(latency_s):
            return
        index = int(max(latency_s, 0.0) / self.resolution_s)
        self.counts[min(index, len(self.counts) - 1)] += 1
        self.max_s = max(self.max_s, latency_s)

    @property
    def total(self) -> int:
        return int(self.counts.sum())

    def percentile_s(self, q: float) -> float:
        """Return the q-th percentile (0–100) [s]: NaN with no sample, the max in the overflow."""
        total = self.total
        if total == 0:
            return math.nan
        index = int(np.searchsorted(np.cumsum(self.counts), math.ceil(q / 100.0 * total)))
        if index >= len(self.counts) - 1:
            return self.max_s
        return min((index + 1) * self.resolution_s, self.max_s)

    def summary_ms(self) -> dict[str, float]:
        """Return {p50, p99, max} in milliseconds (NaN with no sample)."""
        if self.total == 0:
            return {"p50": math.nan, "p99": math.nan, "max": math.nan}
        return {"p50": round(self.percentile_s(50) * 1e3, 3),
                "p99": round(self.percentile_s(99) * 1e3, 3),
                "max": round(self.max_s * 1e3, 3)}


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
        self.latencies: dict[str, LatencyHistogram] = {}
        self._last_counts = dict(self.counts)
        self._last_ns: int | None = None
        # Our subscriptions count samples that did not decode here ("malformed /topic").
        node._diagnostics_reject = self.reject
        self._pub = node.create_publisher(ros.DiagnosticArray, "/diagnostics", 10)
        self._timer = node.create_timer(period_s, self.publish)

    def count(self, name: str, n: int = 1) -> None:
        """One more event of a loop or stream (a control step, a message in or out)."""
        self.counts[name] = self.counts.get(name, 0) + n

    def reject(self, kind: str) -> None:
        """One more input refused (kind: e.g. 'non-finite wrench', 'parameter set')."""
        self.rejects[kind] = self.rejects.get(kind, 0) + 1

    def latency(self, name: str, latency_s: float) -> None:
        """One more latency sample of ``name`` [s]; published as p50/p99/max since the start."""
        self.latencies.setdefault(name, LatencyHistogram()).record(latency_s)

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
        for name, histogram in sorted(self.latencies.items()):
            for stat, value in histogram.summary_ms().items():
                values.append(ros.KeyValue(key=latency_key(name, stat), value=str(value)))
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


def latency_key(name: str, stat: str) -> str:
    """Return the KeyValue key of one latency statistic (stat: p50, p99 or max) [ms]."""
    return f"{name} latency {stat} [ms]"


#: rclpy's DiagnosticStatus.level is a ``byte`` field (Python bytes of length 1); ours an int.
_BYTE_LEVEL = ros.BACKEND == "rclpy"
