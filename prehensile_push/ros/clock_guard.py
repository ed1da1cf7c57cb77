"""A node's sim clock takes a jump only when the /clock stream goes on from it.

A clock source that restarts or resumes sends a stream that continues from its new time; one
bogus sample does not (another process on the domain: a well-formed Clock of garbage, the
big-endian reading of a real sample, put every node 4.8 years ahead and timed the task out —
README "Reliability"). A sample more than ``JUMP_AHEAD_NS`` ahead of the node's time or
``JUMP_BACK_NS`` behind it is held until ``CONFIRMATIONS`` more samples follow it with no
sample of the old time between them, each at most ``STEP_NS`` after the previous (a source
publishes every millisecond; the node takes a sample every batch period, 5 ms): a restarted
source is followed after about 50 ms, while garbage, whose readings scatter over seconds, is
not (two confirmations within 1 s were not enough: the big-endian readings of consecutive real
samples agreed that closely now and then, and the task timed out again). What is refused is
counted on /diagnostics and logged at most once a second. The node's first sample is always
taken. A peer that sends a consistent clock of its own owns the time: that is for DDS security
(SROS2), not this check. Our backends only (rclpy owns its clock).
"""

#: Jumps held until the stream confirms them [ns]: ahead of the node's time (a sim over DDS
#: runs at most about real time) and back (a restarted source).
JUMP_AHEAD_NS = 10_000_000_000
JUMP_BACK_NS = 1_000_000_000
CONFIRMATIONS = 10
STEP_NS = 100_000_000


class ClockJumpFilter:
    """Judge each /clock sample of one node against its current time."""

    def __init__(self, node) -> None:
        self.node = node
        self.held: tuple[int, int] | None = None  # (last held sample [ns], samples so far)
        self.refused = 0

    def take(self, new_ns: int, now_ns: int) -> bool:
        """Return whether the node's clock takes ``new_ns`` (its time now: ``now_ns``)."""
        if now_ns == 0 or -JUMP_BACK_NS <= new_ns - now_ns <= JUMP_AHEAD_NS:
            self.held = None
            return True
        last, seen = self.held or (None, 0)
        seen = seen + 1 if last is not None and 0 <= new_ns - last <= STEP_NS else 1
        if seen > CONFIRMATIONS:
            self.held = None
            return True
        self.held = (new_ns, seen)
        self.refused += 1
        reject = getattr(self.node, "_diagnostics_reject", None)  # set by NodeDiagnostics
        if reject is not None:
            reject("/clock: a jump the next samples did not continue")
        self.node.get_logger().warning(
            f"/clock jumped {(new_ns - now_ns) * 1e-9:+.3f} s: held until the next samples go "
            f"on from it ({self.refused} held so far)", throttle_duration_sec=1.0)
        return False
