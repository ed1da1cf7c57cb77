"""Our DDS bytes equal rosbags' ROS 2 Jazzy CDR for every message type, and decode back."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.base import Nodetype

from prehensile_push.ros import fast_cdr, messages as msg

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

INT_RANGES = {"int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1), "uint8": (0, 255),
              "char": (0, 255), "int8": (-128, 127),
              "byte": (0, 127),  # octet; rosbags packs it signed, so stay where both agree
              "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1)}
floats = st.floats(allow_nan=False, width=64)
text = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=0x7E), max_size=20)


def value_strategy(node):
    """A hypothesis strategy for one rosbags field definition, as plain Python values."""
    kind, detail = node
    if kind == Nodetype.BASE:
        name = detail[0]
        if name in ("float64", "float32"):
            return floats if name == "float64" else st.floats(allow_nan=False, width=32)
        if name == "bool":
            return st.booleans()
        if name == "string":
            return text
        low, high = INT_RANGES[name]
        return st.integers(low, high)
    if kind == Nodetype.NAME:
        return struct_strategy(detail)
    if kind == Nodetype.ARRAY:
        inner, length = detail
        return st.lists(value_strategy(inner), min_size=length, max_size=length)
    if kind == Nodetype.SEQUENCE:
        inner, bound = detail
        return st.lists(value_strategy(inner), max_size=min(4, bound) if bound else 4)
    raise NotImplementedError(kind)


def struct_strategy(typename):
    fields = TYPESTORE.fielddefs[typename][1]
    return st.fixed_dictionaries({name: value_strategy(node) for name, node in fields})


def to_ours(typename, values):
    cls = msg.MESSAGE_TYPES[typename]
    kwargs = {}
    for name, node in TYPESTORE.fielddefs[typename][1]:
        kwargs[name] = _convert(node, values[name], to_ours)
    return cls(**kwargs)


def to_rosbags(typename, values):
    cls = TYPESTORE.types[typename]
    kwargs = {}
    for name, node in TYPESTORE.fielddefs[typename][1]:
        kind, detail = node
        value = _convert(node, values[name], to_rosbags)
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and detail[0][0] == Nodetype.BASE \
                and detail[0][1][0] != "string":
            dtype = {"float64": np.float64, "uint8": np.uint8, "char": np.uint8,
                     "byte": np.uint8, "int32": np.int32, "uint32": np.uint32,
                     "int64": np.int64, "uint64": np.uint64, "bool": np.bool_}[detail[0][1][0]]
            value = np.array(value, dtype=dtype)
        kwargs[name] = value
    return cls(**kwargs)


def _convert(node, value, builder):
    kind, detail = node
    if kind == Nodetype.NAME:
        return builder(detail, value)
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and detail[0][0] == Nodetype.NAME:
        return [builder(detail[0][1], v) for v in value]
    return value


@pytest.mark.parametrize("typename", sorted(msg.MESSAGE_TYPES))
def test_bytes_equal_rosbags_cdr_and_round_trip(typename):
    @settings(max_examples=25, deadline=None)
    @given(struct_strategy(typename))
    def check(values):
        ours = to_ours(typename, values)
        data = ours.serialize()
        assert data[:4] == b"\x00\x01\x00\x00"  # plain CDR, little endian
        expected = TYPESTORE.serialize_cdr(to_rosbags(typename, values), typename)
        assert bytes(expected) == data
        cls = msg.MESSAGE_TYPES[typename]
        assert fast_cdr.encoder(cls)(ours) == data  # the hand-written 1 kHz codecs, and the rest
        assert fast_cdr.decoder(cls)(data).serialize() == data
        decoded = cls.deserialize(data)
        # uint8 arrays decode as bytes rather than lists: compare through the wire form.
        assert decoded.serialize() == data
        decoded_values = TYPESTORE.deserialize_cdr(data, typename)
        assert TYPESTORE.serialize_cdr(decoded_values, typename) == expected
    check()


def test_dds_type_names_follow_ros_idl_mapping():
    assert msg.dds_type_name(msg.WrenchStamped) == "geometry_msgs::msg::dds_::WrenchStamped_"
    assert msg.dds_type_name(msg.ParticipantEntitiesInfo) == \
        "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
    assert msg.ros_type_name(msg.Clock) == "rosgraph_msgs/msg/Clock"


def test_defaults_match_ros():
    assert msg.Quaternion().w == 1.0
    assert len(msg.PoseWithCovariance().covariance) == 36
    assert len(msg.Gid().data) == 16
    assert msg.JointState().name == []


def test_fast_codec_rejects_a_truncated_wrench():
    data = fast_cdr.encode_wrench_stamped(msg.WrenchStamped())
    with pytest.raises(Exception):
        fast_cdr.decode_wrench_stamped(data[:20])
