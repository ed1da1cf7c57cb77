"""Hand-written CDR for the 1 kHz message types (WrenchStamped, Clock) and the 100 Hz stamped ones.

Why not cyclonedds' own (de)serialiser: it costs ≈ 20 µs per WrenchStamped each way in Python,
and the 1 kHz streams cross it about ten times per millisecond in the running system (bridge,
compensator, three controllers, the monitor) — measured ≈ 15 % of a core of the stack's ≈ 160 %.
These codecs produce the same bytes (plain CDR, little endian, encapsulation 00 01 00 00;
checked against cyclonedds and rosbags in test/ros/test_wire.py) in a few µs. The 100 Hz
PoseStamped, TwistStamped and PoseWithCovarianceStamped (a header and then only doubles) cost
≈ 9 % of a lockstep run through cyclonedds (py-spy), so they have codecs too. Every other type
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


def _encode_header(header: "msg.Header") -> bytes:
    """Return the header's CDR, padded so that the doubles after it are 8-byte aligned."""
    frame = header.frame_id.encode()
    string = struct.pack("<I", len(frame) + 1) + frame + b"\x00"
    return b"".join((_HEADER, _TIME.pack(header.stamp.sec, header.stamp.nanosec), string,
                     b"\x00" * _pad(8 + len(string))))


def _decode_header(data: bytes, type_name: str) -> tuple["msg.Header", int]:
    """Return the header and the offset of the (8-byte aligned) doubles after it."""
    sec, nanosec = _TIME.unpack_from(data, 4)
    (length,) = struct.unpack_from("<I", data, 12)
    if length == 0 or 16 + length > len(data):
        raise ValueError(f"malformed {type_name}: bad frame_id length")
    frame = data[16:16 + length - 1].decode()
    offset = 16 + length
    return (msg.Header(stamp=msg.Time(sec=sec, nanosec=nanosec), frame_id=frame),
            offset + _pad(offset - 4))


_SEVEN = struct.Struct("<7d")
_POSE_COV = struct.Struct("<43d")


def encode_pose_stamped(m: "msg.PoseStamped") -> bytes:
    p, q = m.pose.position, m.pose.orientation
    return _encode_header(m.header) + _SEVEN.pack(p.x, p.y, p.z, q.x, q.y, q.z, q.w)


def _pose(v) -> "msg.Pose":
    return msg.Pose(position=msg.Point(x=v[0], y=v[1], z=v[2]),
                    orientation=msg.Quaternion(x=v[3], y=v[4], z=v[5], w=v[6]))


def decode_pose_stamped(data: bytes) -> "msg.PoseStamped":
    header, offset = _decode_header(data, "PoseStamped")
    return msg.PoseStamped(header=header, pose=_pose(_SEVEN.unpack_from(data, offset)))


def encode_twist_stamped(m: "msg.TwistStamped") -> bytes:
    v, w = m.twist.linear, m.twist.angular
    return _encode_header(m.header) + _SIX.pack(v.x, v.y, v.z, w.x, w.y, w.z)


def decode_twist_stamped(data: bytes) -> "msg.TwistStamped":
    header, offset = _decode_header(data, "TwistStamped")
    vx, vy, vz, wx, wy, wz = _SIX.unpack_from(data, offset)
    return msg.TwistStamped(header=header, twist=msg.Twist(
        linear=msg.Vector3(x=vx, y=vy, z=vz), angular=msg.Vector3(x=wx, y=wy, z=wz)))


def encode_pose_with_covariance_stamped(m: "msg.PoseWithCovarianceStamped") -> bytes:
    p, q = m.pose.pose.position, m.pose.pose.orientation
    if len(m.pose.covariance) != 36:
        raise ValueError(f"covariance must have 36 elements, got {len(m.pose.covariance)}")
    return _encode_header(m.header) + _POSE_COV.pack(p.x, p.y, p.z, q.x, q.y, q.z, q.w,
                                                     *m.pose.covariance)


def decode_pose_with_covariance_stamped(data: bytes) -> "msg.PoseWithCovarianceStamped":
    header, offset = _decode_header(data, "PoseWithCovarianceStamped")
    v = _POSE_COV.unpack_from(data, offset)
    return msg.PoseWithCovarianceStamped(header=header, pose=msg.PoseWithCovariance(
        pose=_pose(v), covariance=list(v[7:])))


#: message class -> (encode, decode)
CODECS = {
    msg.WrenchStamped: (encode_wrench_stamped, decode_wrench_stamped),
    msg.Clock: (encode_clock, decode_clock),
    msg.PoseStamped: (encode_pose_stamped, decode_pose_stamped),
    msg.TwistStamped: (encode_twist_stamped, decode_twist_stamped),
    msg.PoseWithCovarianceStamped: (encode_pose_with_covariance_stamped,
                                    decode_pose_with_covariance_stamped),
}


def encoder(msg_type: type):
    return CODECS.get(msg_type, (None, None))[0] or (lambda m: m.serialize())


def decoder(msg_type: type):
    return CODECS.get(msg_type, (None, None))[1] or msg_type.deserialize
