"""What a node checks on an input before it uses it: rate, frame id, stamp, range.

Any process on the DDS domain can write to a node's topics (README "Reliability": a hostile
peer). Bytes that do not decode are dropped by the layer (node.py ``drop_malformed``); an
:class:`InputGuard` in front of a subscription's callback refuses the well-formed samples a
node must not act on:

- **a flood**: more than ``max_rate_hz`` (a token bucket on the wall clock with a burst of
  ``BURST_S`` of samples, which a late executor pass on a loaded machine finds queued). Over our
  DDS layer the executor asks the guard before it decodes a sample (``Subscription.admit_raw``),
  so a flood costs a node about a take per sample; on rclpy the guard counts in the callback.
  There the stamp is read off the raw bytes first (``fast_cdr.header_stamp_ns``) and a sample
  older than the last accepted, or on a sensor stream (``stamps_unique``) a repeat of it, is
  refused before the rate is charged: a replay flood (the latest real sample again and again,
  session 23: the compensator at 2.24× its CPU) neither takes the real samples' tokens nor
  costs a decode;
  In lockstep (inproc) nothing foreign can publish and the rate is not limited, so runs stay
  deterministic;
- **a frame id** that is not the contract's (README "Topics");
- **a stamp ahead of the node's clock** by more than ``FUTURE_TOLERANCE_S`` plus what that
  clock could have advanced since it last moved (a starved node's lags), or **older than
  the last accepted one** (the past, out of order): a future stamp would make the input look
  fresh while the real stream's samples are dropped as older. A stamp that goes back is accepted
  only when the node's own clock went back too (its source restarted: a new simulated world).
  On a sensor stream (``stamps_unique``: the 1 kHz wrenches, one sample per physics step or
  sensor reading) a stamp **equal** to the last accepted is a repeat and refused too;
- **a value out of range** (``check(message)`` returns why, e.g. a wrench beyond any sensor).

Each reject is counted on the node's ``/diagnostics`` (``rejected: <topic>: <why>``) and
logged at most once a second per node (one call site, throttled), never once per message.
"""
import dataclasses
import math
import time
from typing import Callable

from .convert import clock_ns_function, stamp_ns
from .fast_cdr import header_stamp_ns

#: A stamp may be this far ahead of the node's clock [s], beyond the allowance below. 0.1 s
#: refused real data at load 11–28 on 2 cores (in one run a planner refused 54 estimates, a
#: compensator 595 raw wrenches, and the estimation did not end) — a node's best-effort /clock
#: lags its data by more than the allowance sees; so 1 s, and a peer's stamp less than 1 s
#: ahead gets through (it holds a wrench filter's value for as long: README "Hostile input").
#: Hosts on wall time must be synchronised (chrony).
FUTURE_TOLERANCE_S = 1.0
#: The node's clock may lag the data by what it could have advanced since it last moved: a
#: starved node takes its /clock (depth 1, newest) after the older data of the same executor
#: pass, and the baseline run at load 14–28 refused real /arm/pose samples 0.1 s "ahead" with a
#: fixed tolerance. Sim time runs at most about as fast as the wall clock over DDS; this factor
#: leaves room for a faster one.
CLOCK_LAG_FACTOR = 1.5
#: A node's clock that goes back this far restarted (a new world), not a reordering [ns].
CLOCK_RESTART_NS = 1_000_000_000
#: Samples a guard lets through at once, in seconds of its rate: the backlog of a late pass.
BURST_S = 0.2
#: A node logs its rejects at most this often [s, wall clock].
LOG_PERIOD_S = 1.0
#: Past these a wrench is no sensor's reading (the ATI Mini45 saturates at 580 N / 20 N·m): a
#: 1e308 sample would overflow the task-frame map or hold the low-pass off scale for minutes.
WRENCH_LIMIT_N = 1e4
WRENCH_LIMIT_NM = 1e3
#: Past this a set-point velocity [m/s, rad/s] is no gripper's (the planner's are cm/s).
TWIST_LIMIT = 10.0
#: Past this a position [m] is no point of a robot's workspace.
POSITION_LIMIT_M = 1e3


class InputGuard:
    """The checks of one subscription (module docstring); ``wrap`` a callback with them."""

    def __init__(self, node, topic: str, frame_ids: tuple[str, ...] | None = None,
                 max_rate_hz: float | None = None,
                 check: Callable[[object], str | None] | None = None,
                 stamped: bool = True, now_ns: Callable[[], int] | None = None,
                 stamps_unique: bool = False) -> None:
        self.node, self.topic = node, topic
        #: the time stamps are judged against (default: the node's clock; the sim bridge's is
        #: the wall clock while its commands are stamped in sim time, so it gives the world's)
        self.now_ns = now_ns or clock_ns_function(node.get_clock())
        self.frame_ids = frame_ids
        self.max_rate_hz = max_rate_hz
        self.check = check
        self.stamped = stamped
        #: each sample has its own stamp (a sensor stream): an equal stamp is a repeat
        self.stamps_unique = stamps_unique
        #: the raw bytes start with a std_msgs/Header (set by guarded_subscription)
        self.header_first = False
        self.rejected = 0
        self.last_stamp_ns: int | None = None
        self.last_clock_ns: int | None = None
        self._tokens = self._burst = max(10.0, (max_rate_hz or 0.0) * BURST_S)
        self._tokens_at: float | None = None
        self._flood = f"over {max_rate_hz:g} Hz (a flood)" if max_rate_hz else ""
        self.rate_in_callback = True  # False once the executor asks before decoding
        self._detail = ""  # what the log line adds to the last reject's kind
        self._clock_seen_ns, self._clock_seen_wall = -1, 0.0  # the node's clock when it moved

    def wrap(self, callback: Callable) -> Callable:
        def guarded(message) -> None:
            if self.rate_in_callback and not self.admit_rate():
                return
            reason = self.reason(message)
            if reason is not None:
                self.reject(reason)
                return
            callback(message)
        return guarded

    def admit_raw(self, data: bytes) -> bool:
        """Asked by our DDS executor before it decodes ``data``: False drops it (counted).

        A stamp the order rule refuses costs only its 8 bytes' read; then the rate.
        """
        if self.stamped and self.header_first and self.last_stamp_ns is not None:
            stamp = header_stamp_ns(data)
            if stamp is not None:
                why = self._order_reason(stamp, self.now_ns())
                if why is not None:
                    self.reject(why)
                    return False
        return self.admit_rate()

    def admit_rate(self) -> bool:
        """Take one sample's token; False (counted) when the topic is flooded."""
        if self.max_rate_hz is None:
            return True
        now = time.monotonic()
        if self._tokens_at is not None:
            self._tokens = min(self._burst,
                               self._tokens + (now - self._tokens_at) * self.max_rate_hz)
        self._tokens_at = now
        if self._tokens < 1.0:
            self.reject(self._flood)
            return False
        self._tokens -= 1.0
        return True

    def reason(self, message) -> str | None:
        """Return why ``message`` is refused (None: accept it, and remember its stamp)."""
        header = getattr(message, "header", None) if self.stamped else None
        stamp = now = None
        if header is not None:
            if self.frame_ids is not None and header.frame_id not in self.frame_ids:
                # the kind stays one string (a peer's random frame ids must not grow the
                # counters); the log line says which frame came
                self._detail = f": {header.frame_id[:40]!r}, not {self.frame_ids[0]!r}"
                return "frame_id not the contract's"
            stamp = stamp_ns(header)
            now = self.now_ns()
            if now > 0 and stamp > now + self._lag_allowance_ns(now) + FUTURE_TOLERANCE_S * 1e9:
                return "stamp ahead of the node's clock"
            why = self._order_reason(stamp, now)
            if why is not None:
                return why
        if self.check is not None:
            why = self.check(message)
            if why is not None:
                return why
        if stamp is not None:
            self.last_stamp_ns, self.last_clock_ns = stamp, now
        return None

    def _order_reason(self, stamp: int, now: int) -> str | None:
        """Return why ``stamp`` [ns] breaks the stream's order, None if it does not.

        ``now`` is the node's clock [ns]; a clock gone back by CLOCK_RESTART_NS restarted.
        """
        if self.last_stamp_ns is None or now < self.last_clock_ns - CLOCK_RESTART_NS:
            return None
        if stamp < self.last_stamp_ns:
            return "stamp older than the last accepted (past or out of order)"
        if stamp == self.last_stamp_ns and self.stamps_unique:
            return "stamp repeats the last accepted (a replay)"
        return None

    def _lag_allowance_ns(self, now: int) -> float:
        """Return how far the node's clock may lag the data: its advance since it last moved."""
        wall = time.monotonic()
        if now != self._clock_seen_ns:
            self._clock_seen_ns, self._clock_seen_wall = now, wall
            return 0.0
        return CLOCK_LAG_FACTOR * (wall - self._clock_seen_wall) * 1e9

    def reject(self, reason: str) -> None:
        self.rejected += 1
        count = getattr(self.node, "_diagnostics_reject", None)  # set by NodeDiagnostics
        if count is not None:
            count(f"{self.topic}: {reason}")
        # At most one line a second per node, whatever the topic, on the wall clock (sim time
        # may crawl or stop), checked before anything is formatted: a flood is 10^4 rejects/s.
        now = time.monotonic()
        last = getattr(self.node, "_input_guard_logged_s", None)
        if last is not None and now - last < LOG_PERIOD_S:
            return
        self.node._input_guard_logged_s = now
        detail, self._detail = self._detail, ""
        self.node.get_logger().warning(
            f"rejected input on {self.topic}: {reason}{detail} ({self.rejected} on this topic "
            "so far; every reject is counted on /diagnostics, this line comes at most once a "
            "second)")


def guarded_subscription(node, msg_type: type, topic: str, callback: Callable, qos, *,
                         frame_ids: tuple[str, ...] | None = None,
                         max_rate_hz: float | None = None,
                         check: Callable[[object], str | None] | None = None,
                         stamped: bool = True,
                         now_ns: Callable[[], int] | None = None,
                         stamps_unique: bool = False) -> InputGuard:
    """Subscribe ``callback`` behind an :class:`InputGuard`; return the guard."""
    guard = InputGuard(node, topic, frame_ids, max_rate_hz, check, stamped, now_ns,
                       stamps_unique)
    fields = dataclasses.fields(msg_type) if dataclasses.is_dataclass(msg_type) else ()
    guard.header_first = bool(fields) and fields[0].name == "header"
    subscription = node.create_subscription(msg_type, topic, guard.wrap(callback), qos)
    if hasattr(subscription, "admit_raw") and max_rate_hz is not None:
        # our layer: refuse a flood's samples before decoding them (lockstep never asks)
        subscription.admit_raw = guard.admit_raw
        guard.rate_in_callback = False
    return guard


def _finite_within(values, limit: float) -> bool:
    return all(math.isfinite(v) and abs(v) <= limit for v in values)


def wrench_in_range(message) -> str | None:
    """Return why a geometry_msgs/WrenchStamped is refused (non-finite, beyond any sensor)."""
    f, t = message.wrench.force, message.wrench.torque
    if not _finite_within((f.x, f.y, f.z), WRENCH_LIMIT_N) \
            or not _finite_within((t.x, t.y, t.z), WRENCH_LIMIT_NM):
        return f"wrench non-finite or beyond {WRENCH_LIMIT_N:g} N / {WRENCH_LIMIT_NM:g} N·m"
    return None


def twist_in_range(message) -> str | None:
    """Return why a geometry_msgs/TwistStamped is refused (non-finite, past 10 m/s, rad/s)."""
    v, w = message.twist.linear, message.twist.angular
    if not _finite_within((v.x, v.y, v.z, w.x, w.y, w.z), TWIST_LIMIT):
        return f"twist non-finite or beyond {TWIST_LIMIT:g} m/s, rad/s"
    return None


def pose_in_range(message) -> str | None:
    """Return why a geometry_msgs/PoseStamped is refused (non-finite, far, bad quaternion)."""
    p, q = message.pose.position, message.pose.orientation
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w) \
        if _finite_within((q.x, q.y, q.z, q.w), 10.0) else math.nan
    if not _finite_within((p.x, p.y, p.z), POSITION_LIMIT_M) or not 0.5 <= norm <= 2.0:
        return f"pose non-finite, beyond {POSITION_LIMIT_M:g} m or with a bad quaternion"
    return None
