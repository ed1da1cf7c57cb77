"""Hand-written CDR for the two 1 kHz message types (WrenchStamped, Clock).

Why not cyclonedds' own (de)serialiser: it costs ≈ 20 µs per WrenchStamped each way in Python,
and the 1 kHz streams cross it about ten times per millisecond in the running system (bridge,
compensator, three controllers, the monitor) — measured ≈ 15 % of a core of the stack's ≈ 160 %.
These codecs produce the same bytes (plain CDR, little endian, encapsulation 00 01 00 00;
checked against cyclonedds and rosbags in test/ros/test_wire.py) in a few µs. Every other type
goes through cyclonedds.
"""
import struct

from . import messages as msg

_HEADER = b"\x00\x01\x00\x00"
_TIME = struct.Struct("<iI")
_SIX = struct.Struct("<6d")


def _pad(n: int) -> int:
    return (-n) & 7


def encode_wrench_stamped(m: "msg.WrenchStamped") -> bytes:
    frame = m.header.frame_id.encode()
    stamp = _TIME.pack(m.header.stamp.sec, m.header.stamp.nanosec)
    string = struct.pack("<I", len(frame) + 1) + frame + b"\x00"
    body_len = 8 + len(string)  # offsets are relative to the payload, after the encapsulation
    f, t = m.wrench.force, m.wrench.torque
    return b"".join((_HEADER, stamp, string, b"\x00" * _pad(body_len),
                     _SIX.pack(f.x, f.y, f.z, t.x, t.y, t.z)))


def decode_wrench_stamped(data: bytes) -> "msg.WrenchStamped":
    sec, nanosec = _TIME.unpack_from(data, 4)
    (length,) = struct.unpack_from("<I", data, 12)
    if length == 0 or 16 + length > len(data):
        raise ValueError("malformed WrenchStamped: bad frame_id length")
    frame = data[16:16 + length - 1].decode()
    offset = 16 + length
    offset += _pad(offset - 4)
    fx, fy, fz, tx, ty, tz = _SIX.unpack_from(data, offset)
    return msg.WrenchStamped(
        header=msg.Header(stamp=msg.Time(sec=sec, nanosec=nanosec), frame_id=frame),
        wrench=msg.Wrench(force=msg.Vector3(x=fx, y=fy, z=fz),
                          torque=msg.Vector3(x=tx, y=ty, z=tz)))


def encode_clock(m: "msg.Clock") -> bytes:
    return _HEADER + _TIME.pack(m.clock.sec, m.clock.nanosec)


def decode_clock(data: bytes) -> "msg.Clock":
    sec, nanosec = _TIME.unpack_from(data, 4)
    return msg.Clock(clock=msg.Time(sec=sec, nanosec=nanosec))


#: message class -> (encode, decode)
CODECS = {
    msg.WrenchStamped: (encode_wrench_stamped, decode_wrench_stamped),
    msg.Clock: (encode_clock, decode_clock),
}


def encoder(msg_type: type):
    return CODECS.get(msg_type, (None, None))[0] or (lambda m: m.serialize())


def decoder(msg_type: type):
    return CODECS.get(msg_type, (None, None))[1] or msg_type.deserialize
