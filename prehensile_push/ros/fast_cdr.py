"""Hand-written CDR for the 1 kHz message types (WrenchStamped, Clock) and the 100 Hz stamped ones.

Why not cyclonedds' own (de)serialiser: it costs ≈ 20 µs per WrenchStamped each way in Python,
and the 1 kHz streams cross it about ten times per millisecond in the running system (bridge,
compensator, three controllers, the monitor) — measured ≈ 15 % of a core of the stack's ≈ 160 %.
These codecs produce the same bytes (plain CDR, little endian, encapsulation 00 01 00 00;
checked against cyclonedds and rosbags in test/ros/test_wire.py) in a few µs. The 100 Hz
PoseStamped, TwistStamped and PoseWithCovarianceStamped (a header and then only doubles) cost
≈ 9 % of a lockstep run through cyclonedds (py-spy), so they have codecs too; so do the markers
and TF (encoders only, fast_cdr_viz.py). Every other type goes through cyclonedds.

Hostile input: every decoder here (the hand-written ones and :func:`decoder`'s cyclonedds
fallback) raises :class:`MalformedMessage`, and nothing else, for bytes that are not one whole
message of its type: a cut or extended buffer, an encapsulation other than plain CDR, a string or
sequence length past the end of the buffer (checked before anything is allocated for it), a
string without its NUL or not UTF-8. Doubles are taken as they come (NaN, Inf): refusing
non-finite values is the receiving node's decision, not the wire's.
"""
import struct

from cyclonedds.idl._support import Buffer

from . import fast_cdr_viz, messages as msg

_HEADER = b"\x00\x01\x00\x00"
_CDR_LE, _CDR_BE = b"\x00\x01", b"\x00\x00"
_TIME = struct.Struct("<iI")
_TIME_BE = struct.Struct(">iI")
_SIX = struct.Struct("<6d")
_UINT32 = struct.Struct("<I")


def header_stamp_ns(data: bytes) -> int | None:
    """Return the stamp [ns] of a sample whose first field is a std_msgs/Header, unparsed else.

    Read off the raw bytes (the stamp's two 32-bit fields right after the encapsulation, at
    payload offset 0, so no alignment), for a guard to refuse a replayed or older sample before
    the whole message is decoded (input_guard.py: a 10 kHz replay flood). None where the bytes
    are too short or not plain CDR: the full decoder then says what is wrong.
    """
    if len(data) < 12:
        return None
    if data[:2] == _CDR_LE:
        sec, nanosec = _TIME.unpack_from(data, 4)
    elif data[:2] == _CDR_BE:
        sec, nanosec = _TIME_BE.unpack_from(data, 4)
    else:
        return None
    return sec * 1_000_000_000 + nanosec


class MalformedMessage(ValueError):
    """Bytes that are not one whole, well-formed CDR message of the decoder's type.

    The one exception the decoders raise for bad input; the message says what was wrong. A
    ValueError, as the bad-length error it replaces was.
    """


def _padding(data: bytes) -> int:
    """Return the trailing padding (0-3 bytes) the encapsulation options announce.

    XCDR lets a writer pad the payload to 4 bytes and say so in the options' low two bits (Fast
    DDS does).
    """
    return data[3] & 3 if len(data) >= 4 else 0


def trailing_bytes_allowed(length: int, end: int, announced: int) -> bool:
    """Whether ``length - end`` unread bytes are padding, not another layout.

    Padding is what the options announce, or what fills the sample up to a 4-byte boundary:
    Cyclone pads a sample on the wire to 4 bytes without announcing it (a 17-byte String
    arrives as 20 bytes, a Bool as 8).
    """
    extra = length - end
    return extra == announced or (0 < extra < 4 and length % 4 == 0)


def _check_length(data: bytes, end: int, type_name: str) -> None:
    # A shorter buffer must not decode as zeros; a longer one by more than the padding is
    # another layout (a PoseStamped's seven doubles on a WrenchStamped topic).
    if not trailing_bytes_allowed(len(data), end, _padding(data)):
        raise MalformedMessage(f"malformed {type_name}: {len(data)} bytes, expected {end}"
                               + (f" + {_padding(data)} padding" if _padding(data) else ""))


class _BoundedBuffer(Buffer):
    """cyclonedds' read buffer, refusing to read past its end.

    Its ``read_bytes`` (strings, uint8 arrays) slices without a check, so an array past the end
    read as fewer bytes, and a sequence<Gid> claiming 2**31 elements looped 2**31 times over
    empty slices (a hang, then gigabytes of Gids). With every read checked, each element costs
    at least one byte of the buffer, so a sequence can be no longer than the message.
    """

    def read_bytes(self, length: int) -> bytes:
        if length < 0 or self._pos + length > self._size:
            raise MalformedMessage(f"{length} bytes claimed at offset {self._pos} of "
                                   f"{self._size}")
        return super().read_bytes(length)


def _checked_deserialize(msg_type: type):
    """Return cyclonedds' decoder for ``msg_type``, raising MalformedMessage for bad bytes."""
    idl, name = msg_type.__idl__, msg_type.__name__

    def decode(data: bytes):
        if len(data) < 4 or data[:2] not in (_CDR_LE, _CDR_BE):
            # cyclonedds would read any header (an odd second byte as little endian, above 3 as
            # XCDR2); our types are final structs, which ROS 2 sends as plain CDR only.
            raise MalformedMessage(f"malformed {name}: encapsulation {bytes(data[:4]).hex()} "
                                   "is not plain CDR (0000 or 0001)")
        buffer = _BoundedBuffer(data, align_offset=4)
        try:
            message = idl.deserialize(buffer)
        except Exception as exc:  # ours above, its struct.error, UnicodeDecodeError, ...
            raise MalformedMessage(f"malformed {name}: {exc}") from None
        _check_length(data, buffer.tell(), name)
        return message
    return decode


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
    if data[:2] != _CDR_LE:
        return _SLOW[msg.WrenchStamped](data)  # big endian, or refused there
    header, offset = _decode_header(data, "WrenchStamped")
    _check_length(data, offset + _SIX.size, "WrenchStamped")
    fx, fy, fz, tx, ty, tz = _SIX.unpack_from(data, offset)
    return msg.WrenchStamped(header=header, wrench=msg.Wrench(
        force=msg.Vector3(x=fx, y=fy, z=fz), torque=msg.Vector3(x=tx, y=ty, z=tz)))


def encode_clock(m: "msg.Clock") -> bytes:
    return _HEADER + _TIME.pack(m.clock.sec, m.clock.nanosec)


def decode_clock(data: bytes) -> "msg.Clock":
    if data[:2] != _CDR_LE:
        return _SLOW[msg.Clock](data)
    _check_length(data, 4 + _TIME.size, "Clock")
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
    if len(data) < 16:
        raise MalformedMessage(f"malformed {type_name}: {len(data)} bytes, no room for a header")
    sec, nanosec = _TIME.unpack_from(data, 4)
    (length,) = _UINT32.unpack_from(data, 12)
    # The length is checked against the buffer before it is used, so a huge one costs nothing.
    if length == 0 or 16 + length > len(data):
        raise MalformedMessage(f"malformed {type_name}: frame_id length {length} in a "
                               f"{len(data)}-byte message")
    if data[15 + length] != 0:
        raise MalformedMessage(f"malformed {type_name}: frame_id does not end in NUL")
    try:
        frame = data[16:15 + length].decode()
    except UnicodeDecodeError as exc:
        raise MalformedMessage(f"malformed {type_name}: frame_id is not UTF-8 ({exc})") from None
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
    if data[:2] != _CDR_LE:
        return _SLOW[msg.PoseStamped](data)
    header, offset = _decode_header(data, "PoseStamped")
    _check_length(data, offset + _SEVEN.size, "PoseStamped")
    return msg.PoseStamped(header=header, pose=_pose(_SEVEN.unpack_from(data, offset)))


def encode_twist_stamped(m: "msg.TwistStamped") -> bytes:
    v, w = m.twist.linear, m.twist.angular
    return _encode_header(m.header) + _SIX.pack(v.x, v.y, v.z, w.x, w.y, w.z)


def decode_twist_stamped(data: bytes) -> "msg.TwistStamped":
    if data[:2] != _CDR_LE:
        return _SLOW[msg.TwistStamped](data)
    header, offset = _decode_header(data, "TwistStamped")
    _check_length(data, offset + _SIX.size, "TwistStamped")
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
    if data[:2] != _CDR_LE:
        return _SLOW[msg.PoseWithCovarianceStamped](data)
    header, offset = _decode_header(data, "PoseWithCovarianceStamped")
    _check_length(data, offset + _POSE_COV.size, "PoseWithCovarianceStamped")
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


#: message class -> cyclonedds' decoder, checked (every type; the fast ones hand big endian to it)
_SLOW = {cls: _checked_deserialize(cls) for cls in msg.MESSAGE_TYPES.values()}


#: message class -> encoder, for types decoded by cyclonedds (rarely read, often written)
ENCODERS = {
    msg.MarkerArray: fast_cdr_viz.encode_marker_array,
    msg.Marker: fast_cdr_viz.encode_marker,
    msg.TFMessage: fast_cdr_viz.encode_tf_message,
}


def encoder(msg_type: type):
    return (CODECS.get(msg_type, (None, None))[0] or ENCODERS.get(msg_type)
            or (lambda m: m.serialize()))


def decoder(msg_type: type):
    """Return the decoder of ``msg_type``; it raises :class:`MalformedMessage` for bad bytes."""
    fast = CODECS.get(msg_type, (None, None))[1]
    if fast is not None:
        return fast
    return _SLOW.get(msg_type) or _checked_deserialize(msg_type)
