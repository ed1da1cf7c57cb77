"""InputGuard: what a node refuses of a well-formed sample, counted and logged once a second."""
import math

import pytest

import prehensile_push.ros as ros
from prehensile_push.ros import input_guard
from prehensile_push.ros.input_guard import InputGuard, pose_in_range, wrench_in_range

SENSOR = "l_force_torque_link"


class FakeClock:
    def __init__(self) -> None:
        self.ns = 10_000_000_000

    def now(self):
        return type("Now", (), {"nanoseconds": self.ns})()


class FakeNode:
    """What a guard uses of a node: its clock, its logger, its diagnostics' reject counter."""

    def __init__(self) -> None:
        self.clock = FakeClock()
        self.lines: list[str] = []
        self.rejects: dict[str, int] = {}
        self._diagnostics_reject = lambda kind: self.rejects.__setitem__(
            kind, self.rejects.get(kind, 0) + 1)

    def get_clock(self):
        return self.clock

    def get_logger(self):
        node = self
        return type("Logger", (), {"warning": lambda _self, text, **_: node.lines.append(text)})()


def wrench(stamp_ns: int, frame: str = SENSOR, f_y: float = 1.0):
    message = ros.WrenchStamped()
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    message.header.frame_id = frame
    message.wrench.force.y = f_y
    return message


@pytest.fixture
def wall(monkeypatch):
    """The guard's wall clock (rate limit, log throttle), under the test's control [s]."""
    now = [100.0]
    monkeypatch.setattr(input_guard.time, "monotonic", lambda: now[0])
    return now


def guarded(node, **kwargs):
    received = []
    guard = InputGuard(node, "wrist_ft/wrench", frame_ids=(SENSOR,), check=wrench_in_range,
                       **kwargs)
    return guard, guard.wrap(received.append), received


def test_a_live_stream_passes_untouched(wall):
    node = FakeNode()
    _guard, callback, received = guarded(node, max_rate_hz=2000.0)
    for i in range(1000):  # 1 kHz for 1 s, stamps a little behind the clock as they arrive
        node.clock.ns += 1_000_000
        wall[0] += 1e-3
        callback(wrench(node.clock.ns - 2_000_000))
    assert len(received) == 1000 and node.rejects == {} and node.lines == []


@pytest.mark.parametrize("bad, why", [
    (lambda now: wrench(now, frame="hostile_frame"), "frame_id not the contract's"),
    (lambda now: wrench(now, frame=""), "frame_id not the contract's"),
    (lambda now: wrench(now + 10_000_000_000), "stamp ahead"),
    (lambda now: wrench(now + 1_500_000_000), "stamp ahead"),
    (lambda now: wrench(now - 10_000_000_000), "stamp older"),
    (lambda now: wrench(now - 6_000_000), "stamp older"),  # out of order by 5 ms
    (lambda now: wrench(now, f_y=math.nan), "non-finite"),
    (lambda now: wrench(now, f_y=math.inf), "non-finite"),
    (lambda now: wrench(now, f_y=1e308), "beyond"),
])
def test_each_bad_sample_is_refused_and_counted(wall, bad, why):
    node = FakeNode()
    _guard, callback, received = guarded(node)
    callback(wrench(node.clock.ns - 1_000_000))  # a good sample first: the last accepted stamp
    callback(bad(node.clock.ns))
    assert len(received) == 1
    (kind,) = node.rejects
    assert kind.startswith("wrist_ft/wrench: ") and why in kind, kind
    assert len(node.lines) == 1 and "wrist_ft/wrench" in node.lines[0]


def test_a_starved_node_takes_data_newer_than_its_lagging_clock(wall):
    node = FakeNode()
    _guard, callback, received = guarded(node)
    callback(wrench(node.clock.ns))
    wall[0] += 1.5  # the node did not run for 1.5 s: its clock is 1.5 s behind the data
    callback(wrench(node.clock.ns + 1_500_000_000))
    assert len(received) == 2 and node.rejects == {}
    callback(wrench(node.clock.ns + 10_000_000_000))  # far ahead all the same
    assert len(received) == 2 and len(node.rejects) == 1


def test_a_stamp_going_back_is_taken_when_the_clock_went_back_too(wall):
    node = FakeNode()
    _guard, callback, received = guarded(node)
    callback(wrench(node.clock.ns))
    node.clock.ns = 5_000_000  # the clock source restarted: a new world at t = 5 ms
    callback(wrench(4_000_000))
    assert len(received) == 2 and node.rejects == {}


def test_a_flood_is_cut_to_the_rate_and_logged_once_a_second(wall):
    node = FakeNode()
    guard, callback, received = guarded(node, max_rate_hz=2000.0)
    for i in range(20_000):  # 10 kHz for 2 s of wall time
        wall[0] += 1e-4
        node.clock.ns += 100_000
        callback(wrench(node.clock.ns))
    # 2 kHz for 2 s plus the burst the bucket starts with (0.2 s of the rate)
    assert 4000 <= len(received) <= 4000 + 2000 * input_guard.BURST_S + 1
    assert node.rejects == {"wrist_ft/wrench: over 2000 Hz (a flood)": 20_000 - len(received)}
    assert guard.rejected == 20_000 - len(received)
    assert 2 <= len(node.lines) <= 3  # once a second, never per message


def test_a_replay_flood_is_refused_before_decoding_and_keeps_the_real_stream(wall):
    """A peer replays the latest real sample at 10 kHz beside the real 1 kHz stream (the
    hostile peer's flood): on a sensor stream (stamps_unique) our DDS executor's raw check
    refuses every repeat off its stamp's 8 bytes, before the rate is charged or the sample is
    decoded, so every real sample gets through."""
    from prehensile_push.ros import fast_cdr
    node = FakeNode()
    guard = InputGuard(node, "wrist_ft/wrench_raw", frame_ids=(SENSOR,), check=wrench_in_range,
                       max_rate_hz=2000.0, stamps_unique=True)
    guard.header_first = True
    guard.rate_in_callback = False  # as guarded_subscription sets it over our layer
    encode, decode = fast_cdr.encoder(ros.WrenchStamped), fast_cdr.decoder(ros.WrenchStamped)
    received, decoded = [], [0]
    callback = guard.wrap(received.append)

    def deliver(data: bytes) -> None:  # what dds._Subscription.deliver does
        if guard.admit_raw(data):
            decoded[0] += 1
            callback(decode(data))

    for _ms in range(2000):  # 2 s: each real sample, then ten replays of it
        wall[0] += 1e-3
        node.clock.ns += 1_000_000
        real = encode(wrench(node.clock.ns))
        for data in [real] + [real] * 10:
            deliver(data)
    assert len(received) == decoded[0] == 2000
    assert node.rejects == {"wrist_ft/wrench_raw: stamp repeats the last accepted (a replay)":
                            20_000}
    assert 2 <= len(node.lines) <= 3  # once a second, never per message
    deliver(encode(wrench(node.clock.ns - 5_000_000)))  # older: refused off the bytes too
    assert decoded[0] == 2000 and guard.rejected == 20_001


def test_equal_stamps_pass_where_the_stream_may_repeat_them(wall):
    node = FakeNode()
    _guard, callback, received = guarded(node)  # stamps_unique off: e.g. a status stream
    callback(wrench(node.clock.ns))
    callback(wrench(node.clock.ns))
    assert len(received) == 2 and node.rejects == {}


def test_a_raw_stamp_reads_as_its_decoded_header():
    from prehensile_push.ros import fast_cdr
    data = fast_cdr.encoder(ros.WrenchStamped)(wrench(12_345_678_901))
    assert fast_cdr.header_stamp_ns(data) == 12_345_678_901
    assert fast_cdr.header_stamp_ns(data[:11]) is None
    assert fast_cdr.header_stamp_ns(b"\x07\x07" + data[2:]) is None


def test_ranges():
    pose = ros.PoseStamped()
    pose.pose.orientation.w = 1.0
    assert pose_in_range(pose) is None
    pose.pose.position.x = 1e308
    assert "beyond" in pose_in_range(pose)
    pose.pose.position.x, pose.pose.orientation.w = 0.0, math.nan
    assert "quaternion" in pose_in_range(pose)
    assert wrench_in_range(wrench(0, f_y=580.0)) is None


def test_a_bogus_clock_sample_is_held_and_a_real_restart_taken():
    from prehensile_push.ros.clock_guard import ClockJumpFilter
    node = FakeNode()
    jumps = ClockJumpFilter(node)
    now = 9_870_000_000
    assert jumps.take(now + 1_000_000, now)  # the stream going on
    assert not jumps.take(150_994_946_000_000_000, now)  # 4.8 years ahead, alone: held
    assert jumps.take(now + 2_000_000, now)  # the real stream goes on
    # garbage that scatters over seconds is never taken, however long it goes on
    rng = __import__("random").Random(1)
    assert not any(jumps.take(150_994_944_000_000_000 + rng.randrange(4_300_000_000), now)
                   for _ in range(1000))
    # a restarted source (a new world from 0) is taken once its stream continues
    assert not any(jumps.take(t * 5_000_000, now) for t in range(1, 11))
    assert jumps.take(11 * 5_000_000, now)
    assert node.rejects == {"/clock: a jump the next samples did not continue": 1011}
