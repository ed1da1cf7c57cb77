"""Fuzz the CDR decoders (ros/fast_cdr.py): hostile bytes raise MalformedMessage, nothing else.

Properties, for every message type through ``fast_cdr.decoder`` (the hand-written codecs and
the checked cyclonedds fallback):

* round trip: the hand-written encoders produce cyclonedds' bytes, and decoding them gives the
  message back bit for bit (NaN, ±Inf, ±1e308 and subnormals included);
* malformed input (a cut, a wrong encapsulation header, a huge string or sequence length, a
  flipped byte, bytes appended, random bytes) either raises :class:`fast_cdr.MalformedMessage`
  or decodes to exactly what cyclonedds' own decoder reads from the whole buffer -- never to a
  message read from part of it, never anything but that one exception, and quickly, without
  allocating for a length field's claim.

`make test` runs hypothesis' default number of examples; `make fuzz` (HYPOTHESIS_PROFILE=long,
test/conftest.py) 20 000 per property.
"""
import math
import struct
import time
import tracemalloc

import pytest
from hypothesis import assume, example, given, settings, strategies as st

from prehensile_push.ros import fast_cdr, messages as msg

from test_wire import struct_strategy, to_ours

MalformedMessage = fast_cdr.MalformedMessage
FAST_TYPES = sorted(fast_cdr.CODECS, key=lambda c: c.__name__)
ALL_TYPES = sorted(msg.MESSAGE_TYPES)
HEADER = b"\x00\x01\x00\x00"
# Deadlines off: a shared 2-core machine stalls single examples for longer than hypothesis'
# 200 ms now and then; the time bound that matters is asserted in test_huge_lengths_*.
FUZZ = settings(deadline=None)

# Every double, NaN with payloads and signalling NaNs included (as raw bit patterns, so that
# equality can be checked bit for bit), plus the edge values named in issue 15.
doubles = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -0.0]),
    st.integers(0, 2**64 - 1).map(lambda b: struct.unpack("<d", struct.pack("<Q", b))[0]))
frame_ids = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"),
                    max_size=40)
times = st.builds(msg.Time, sec=st.integers(-2**31, 2**31 - 1),
                  nanosec=st.integers(0, 2**32 - 1))
headers = st.builds(msg.Header, stamp=times, frame_id=frame_ids)
vectors = st.builds(msg.Vector3, x=doubles, y=doubles, z=doubles)
points = st.builds(msg.Point, x=doubles, y=doubles, z=doubles)
quaternions = st.builds(msg.Quaternion, x=doubles, y=doubles, z=doubles, w=doubles)
poses = st.builds(msg.Pose, position=points, orientation=quaternions)
FAST_MESSAGES = {
    msg.WrenchStamped: st.builds(msg.WrenchStamped, header=headers, wrench=st.builds(
        msg.Wrench, force=vectors, torque=vectors)),
    msg.Clock: st.builds(msg.Clock, clock=times),
    msg.PoseStamped: st.builds(msg.PoseStamped, header=headers, pose=poses),
    msg.TwistStamped: st.builds(msg.TwistStamped, header=headers, twist=st.builds(
        msg.Twist, linear=vectors, angular=vectors)),
    msg.PoseWithCovarianceStamped: st.builds(
        msg.PoseWithCovarianceStamped, header=headers, pose=st.builds(
            msg.PoseWithCovariance, pose=poses,
            covariance=st.lists(doubles, min_size=36, max_size=36))),
}
assert set(FAST_MESSAGES) == set(fast_cdr.CODECS)


@st.composite
def any_message(draw, types=ALL_TYPES):
    """(class, a message of it) for any message type; the fast types with every double."""
    typename = draw(st.sampled_from(types))
    cls = msg.MESSAGE_TYPES[typename]
    if cls in FAST_MESSAGES:
        return cls, draw(FAST_MESSAGES[cls])
    return cls, to_ours(typename, draw(struct_strategy(typename)))


def reference_decode(cls, data: bytes):
    """Return cyclonedds' own reading of ``data``, or None if it fails or leaves bytes unread.

    Unread but for the 0-3 padding bytes the encapsulation options' low bits announce (XCDR).
    Through fast_cdr's bounded buffer: cyclonedds' own reads past the end (and hung on a
    sequence<Gid> of 2**31 elements).
    """
    buffer = fast_cdr._BoundedBuffer(data, align_offset=4)
    try:
        message = cls.__idl__.deserialize(buffer)
    except Exception:
        return None
    padding = data[3] & 3 if len(data) >= 4 else 0
    whole = fast_cdr.trailing_bytes_allowed(len(data), buffer.tell(), padding)
    return message if whole else None


def check_decode(cls, data: bytes):
    """Decode ``data``: MalformedMessage, or exactly what cyclonedds reads from all of it."""
    try:
        message = fast_cdr.decoder(cls)(data)
    except MalformedMessage:
        return None
    # Anything else escaping (struct.error, IndexError, UnicodeDecodeError, ...) fails here.
    assert isinstance(message, cls)
    expected = reference_decode(cls, data)
    assert expected is not None, f"accepted bytes cyclonedds cannot read whole: {data.hex()}"
    assert message.serialize() == expected.serialize()
    return message


# -- round trip ----------------------------------------------------------------------------------
@FUZZ
@given(any_message())
@example((msg.WrenchStamped, msg.WrenchStamped(wrench=msg.Wrench(
    force=msg.Vector3(x=math.nan, y=math.inf, z=-1e308)))))
def test_round_trip_equals_cyclonedds(case):
    cls, message = case
    data = message.serialize()                      # cyclonedds' serialiser
    assert fast_cdr.encoder(cls)(message) == data
    decoded = fast_cdr.decoder(cls)(data)
    assert decoded.serialize() == data              # bit for bit, NaN payloads too
    assert cls.deserialize(fast_cdr.encoder(cls)(decoded)).serialize() == data


# -- malformed input -----------------------------------------------------------------------------
@FUZZ
@given(any_message(), st.data())
@example((msg.WrenchStamped, msg.WrenchStamped()), None)   # the cut at 20 bytes of test_wire
def test_truncated_is_rejected(case, data):
    cls, message = case
    wire = message.serialize()
    cut = 20 if data is None else data.draw(st.integers(0, len(wire) - 1), label="cut")
    cut = min(cut, len(wire) - 1)
    with pytest.raises(MalformedMessage):
        fast_cdr.decoder(cls)(wire[:cut])


@FUZZ
@given(any_message(), st.binary(min_size=4, max_size=4))
@example((msg.Clock, msg.Clock()), b"\x00\x00\x00\x00")          # big-endian CDR
@example((msg.WrenchStamped, msg.WrenchStamped()), b"\x00\x07\x00\x00")  # XCDR2
@example((msg.PoseStamped, msg.PoseStamped()), b"RIFF")
@example((msg.String, msg.String()), b"\x00\x01\x00\x03")   # announces padding it lacks
def test_wrong_encapsulation_header(case, header):
    cls, message = case
    wire = message.serialize()
    check_decode(cls, header + wire[4:])
    if header[:2] not in (b"\x00\x00", b"\x00\x01") or header[3] & 3:   # neither CDR_BE nor CDR_LE
        with pytest.raises(MalformedMessage):
            fast_cdr.decoder(cls)(header + wire[4:])


@FUZZ
@given(any_message(), st.binary(min_size=1, max_size=64))
@example((msg.WrenchStamped, msg.WrenchStamped()), b"\x00" * 8)  # a 7th double: a PoseStamped?
@example((msg.Clock, msg.Clock()), b"\x00")
def test_appended_bytes_are_rejected(case, extra):
    cls, message = case
    wire = message.serialize()
    assume(not (len(extra) < 4 and (len(wire) + len(extra)) % 4 == 0))  # padding: below
    with pytest.raises(MalformedMessage):
        fast_cdr.decoder(cls)(wire + extra)


@FUZZ
@given(any_message())
@example((msg.String, msg.String(data="hello 1")))   # 17 bytes, 20 on the wire (test_dds)
@example((msg.Bool, msg.Bool(data=True)))             # 5 bytes, 8 on the wire
def test_padding_to_four_bytes_is_accepted(case):
    """Cyclone pads a sample on the wire to a 4-byte boundary without announcing it."""
    cls, message = case
    wire = message.serialize()
    padded = wire + b"\x00" * ((-len(wire)) % 4)
    assert fast_cdr.decoder(cls)(padded).serialize() == wire


@FUZZ
@given(any_message(), st.data())
def test_mutated_bytes(case, data):
    cls, message = case
    wire = bytearray(message.serialize())
    for _ in range(data.draw(st.integers(1, 4), label="mutations")):
        i = data.draw(st.integers(4, len(wire) - 1), label="at") if len(wire) > 4 else 0
        wire[i] = data.draw(st.integers(0, 255), label="byte")
    check_decode(cls, bytes(wire))


@FUZZ
@given(st.sampled_from(ALL_TYPES), st.booleans(), st.binary(max_size=200))
@example("geometry_msgs/msg/WrenchStamped", True, b"\x00" * 12)
@example("geometry_msgs/msg/WrenchStamped", True, b"\x00" * 8 + b"\x01\x00\x00\x00\xff"
         + b"\x00" * 51)                                        # frame_id without its NUL
@example("geometry_msgs/msg/PoseStamped", True, b"\x00" * 8 + b"\x02\x00\x00\x00\xff\x00"
         + b"\x00" * 58)                                        # frame_id not UTF-8
@example("rosgraph_msgs/msg/Clock", False, b"")
def test_random_bytes(typename, with_header, data):
    # with_header: behind a valid encapsulation header, so that the body gets explored too
    check_decode(msg.MESSAGE_TYPES[typename], HEADER + data if with_header else data)


def _length_fields(cls, wire: bytes):
    """Offsets of the uint32s in ``wire`` that cyclonedds cannot read as 2**31 - 1.

    The string and sequence lengths among them (and some string contents: check_decode is the
    oracle, not "must raise").
    """
    offsets = []
    for offset in range(4, len(wire) - 3, 4):
        trial = bytearray(wire)
        trial[offset:offset + 4] = b"\xff\xff\xff\x7f"
        if reference_decode(cls, bytes(trial)) is None:
            offsets.append(offset)
    return offsets


@FUZZ
@given(any_message(), st.integers(2**16, 2**32 - 1), st.data())
@example((msg.WrenchStamped, msg.WrenchStamped()), 2**32 - 1, None)
@example((msg.JointState, msg.JointState(name=["a"])), 2**31, None)
@example((msg.NodeEntitiesInfo, msg.NodeEntitiesInfo()), 2**31 - 1, None)   # was a hang
def test_huge_lengths_are_rejected_fast_and_small(case, length, data):
    cls, message = case
    wire = message.serialize()
    candidates = _length_fields(cls, wire)
    if not candidates:
        return
    offset = candidates[0] if data is None else data.draw(st.sampled_from(candidates))
    hostile = wire[:offset] + struct.pack("<I", length) + wire[offset + 4:]
    tracemalloc.start()
    started = time.perf_counter()
    try:
        check_decode(cls, hostile)
        _current, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - started < 1.0
    assert peak < 1 << 20, f"{peak} bytes allocated for a {len(hostile)}-byte message"


def test_another_layout_under_the_same_name_is_rejected():
    """A PoseStamped (7 doubles) or a Twist (no header) on a WrenchStamped topic is refused."""
    pose = msg.PoseStamped(header=msg.Header(frame_id="world")).serialize()
    twist = msg.Twist().serialize()
    for data in (pose, twist, msg.Clock().serialize(), msg.Vector3().serialize()):
        with pytest.raises(MalformedMessage):
            fast_cdr.decode_wrench_stamped(data)
    with pytest.raises(MalformedMessage):
        fast_cdr.decoder(msg.JointState)(msg.TwistStamped().serialize())


def test_malformed_message_is_a_value_error():
    """Callers that caught ValueError (the old bad-length error) still catch every reject."""
    assert issubclass(MalformedMessage, ValueError)


# -- the node side -------------------------------------------------------------------------------
@settings(deadline=None, max_examples=10)
@given(st.lists(st.binary(max_size=80), min_size=1, max_size=300))
def test_node_counts_rejects_and_logs_once_a_second(samples):
    """A flood of bad samples: each counted as a reject, one log line, the good one delivered."""
    import logging

    import prehensile_push.ros as ros
    from prehensile_push.ros.diagnostics import NodeDiagnostics

    ctx = ros.init([], backend="inproc")       # one per example: nothing left from the last
    lines = []
    handler = logging.Handler()
    handler.emit = lambda record: lines.append(record.getMessage())
    try:
        node = ros.Node("listener")
        logging.getLogger(node.get_logger().name).addHandler(handler)
        diagnostics = NodeDiagnostics(node)
        got = []
        sub = node.create_subscription(ros.WrenchStamped, "/w", got.append, 1000)
        bad = [s for s in samples if s != ros.WrenchStamped().serialize()]
        for sample in bad:
            sub.impl.push(sample)
        sub.impl.push(ros.WrenchStamped().serialize())
        for _ in range(len(bad) + 1):
            ctx.spin_once()
        assert len(got) == 1                               # went on past every bad sample
        assert sub.malformed_count == len(bad)
        assert diagnostics.rejects.get("malformed /w", 0) == len(bad)
        # All within well under a second of the node's clock: one line, not one per sample.
        assert len([t for t in lines if "malformed" in t]) == min(len(bad), 1)
    finally:
        logging.getLogger(node.get_logger().name).removeHandler(handler)
        ros.shutdown(ctx)


def test_dds_delivery_counts_a_reject():
    """The DDS subscription's delivery (raw samples from ddspy_take) takes the same path."""
    from types import SimpleNamespace

    from prehensile_push.ros.dds import _Subscription
    from prehensile_push.ros.node import Subscription

    rejects, warnings = [], []
    logger = SimpleNamespace(warning=lambda text, **kw: warnings.append((text, kw)))
    node = SimpleNamespace(_diagnostics_reject=rejects.append, get_logger=lambda: logger)
    sub = Subscription(node, "/wrench", msg.WrenchStamped, lambda m: None, None)
    impl = _Subscription.__new__(_Subscription)       # no reader: only deliver() is under test
    impl.subscription, impl.decode = sub, fast_cdr.decoder(msg.WrenchStamped)
    impl.deliver(b"\x00\x01\x00\x00\xff\xff\xff\xff")
    assert rejects == ["malformed /wrench"] and sub.malformed_count == 1
    assert warnings[0][1] == {"throttle_duration_sec": 1.0}
