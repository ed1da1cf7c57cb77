"""ROS 2 message types as Cyclone DDS IDL structs, wire-identical to rmw_cyclonedds_cpp.

Each class mirrors its ROS 2 Jazzy ``.msg`` definition field by field (same names, same defaults),
so node code written against ``geometry_msgs.msg.WrenchStamped`` runs unchanged on these. The DDS
type name follows the ROS IDL mapping ``<pkg>::msg::dds_::<Type>_``, and every struct is ``final``:
that keeps the encoding plain CDR (XCDR1, encapsulation ``00 01 00 00``), which is what ROS 2
nodes send. Appendable or mutable structs would switch to XCDR2 and break compatibility.

Do not add ``from __future__ import annotations`` here: cyclonedds resolves the field types from
the live annotations (see MEASURED.md).
"""
from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, float64, int32, sequence, uint8, uint32


def _dds_name(ros_type: str) -> str:
    """'geometry_msgs/msg/Wrench' -> 'geometry_msgs.msg.dds_.Wrench_' (cyclonedds writes '.' as '::')."""
    package, _, name = ros_type.split("/")
    return f"{package}.msg.dds_.{name}_"


def _default(factory):
    return field(default_factory=factory)


# --- builtin_interfaces -------------------------------------------------------------------------


@final
@dataclass
class Time(IdlStruct, typename=_dds_name("builtin_interfaces/msg/Time")):
    sec: int32 = 0
    nanosec: uint32 = 0


@final
@dataclass
class Duration(IdlStruct, typename=_dds_name("builtin_interfaces/msg/Duration")):
    sec: int32 = 0
    nanosec: uint32 = 0


# --- std_msgs -----------------------------------------------------------------------------------


@final
@dataclass
class Header(IdlStruct, typename=_dds_name("std_msgs/msg/Header")):
    stamp: Time = _default(Time)
    frame_id: str = ""


@final
@dataclass
class Float64(IdlStruct, typename=_dds_name("std_msgs/msg/Float64")):
    data: float64 = 0.0


@final
@dataclass
class Bool(IdlStruct, typename=_dds_name("std_msgs/msg/Bool")):
    data: bool = False


@final
@dataclass
class String(IdlStruct, typename=_dds_name("std_msgs/msg/String")):
    data: str = ""


# --- geometry_msgs ------------------------------------------------------------------------------


@final
@dataclass
class Vector3(IdlStruct, typename=_dds_name("geometry_msgs/msg/Vector3")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Point(IdlStruct, typename=_dds_name("geometry_msgs/msg/Point")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Quaternion(IdlStruct, typename=_dds_name("geometry_msgs/msg/Quaternion")):
    # ROS's default quaternion is the identity (w = 1), not all zeros.
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@final
@dataclass
class Pose(IdlStruct, typename=_dds_name("geometry_msgs/msg/Pose")):
    position: Point = _default(Point)
    orientation: Quaternion = _default(Quaternion)


@final
@dataclass
class PoseStamped(IdlStruct, typename=_dds_name("geometry_msgs/msg/PoseStamped")):
    header: Header = _default(Header)
    pose: Pose = _default(Pose)


@final
@dataclass
class PoseWithCovariance(IdlStruct, typename=_dds_name("geometry_msgs/msg/PoseWithCovariance")):
    pose: Pose = _default(Pose)
    covariance: array[float64, 36] = _default(lambda: [0.0] * 36)


@final
@dataclass
class PoseWithCovarianceStamped(
    IdlStruct, typename=_dds_name("geometry_msgs/msg/PoseWithCovarianceStamped")
):
    header: Header = _default(Header)
    pose: PoseWithCovariance = _default(PoseWithCovariance)


@final
@dataclass
class Twist(IdlStruct, typename=_dds_name("geometry_msgs/msg/Twist")):
    linear: Vector3 = _default(Vector3)
    angular: Vector3 = _default(Vector3)


@final
@dataclass
class TwistStamped(IdlStruct, typename=_dds_name("geometry_msgs/msg/TwistStamped")):
    header: Header = _default(Header)
    twist: Twist = _default(Twist)


@final
@dataclass
class Wrench(IdlStruct, typename=_dds_name("geometry_msgs/msg/Wrench")):
    force: Vector3 = _default(Vector3)
    torque: Vector3 = _default(Vector3)


@final
@dataclass
class WrenchStamped(IdlStruct, typename=_dds_name("geometry_msgs/msg/WrenchStamped")):
    header: Header = _default(Header)
    wrench: Wrench = _default(Wrench)


@final
@dataclass
class Transform(IdlStruct, typename=_dds_name("geometry_msgs/msg/Transform")):
    translation: Vector3 = _default(Vector3)
    rotation: Quaternion = _default(Quaternion)


@final
@dataclass
class TransformStamped(IdlStruct, typename=_dds_name("geometry_msgs/msg/TransformStamped")):
    header: Header = _default(Header)
    child_frame_id: str = ""
    transform: Transform = _default(Transform)


# --- sensor_msgs, rosgraph_msgs, tf2_msgs -------------------------------------------------------


@final
@dataclass
class JointState(IdlStruct, typename=_dds_name("sensor_msgs/msg/JointState")):
    header: Header = _default(Header)
    name: sequence[str] = _default(list)
    position: sequence[float64] = _default(list)
    velocity: sequence[float64] = _default(list)
    effort: sequence[float64] = _default(list)


@final
@dataclass
class Clock(IdlStruct, typename=_dds_name("rosgraph_msgs/msg/Clock")):
    clock: Time = _default(Time)


@final
@dataclass
class TFMessage(IdlStruct, typename=_dds_name("tf2_msgs/msg/TFMessage")):
    transforms: sequence[TransformStamped] = _default(list)


# --- rmw_dds_common (graph discovery; `ros2 node list` reads these) ------------------------------


@final
@dataclass
class Gid(IdlStruct, typename=_dds_name("rmw_dds_common/msg/Gid")):
    # Jazzy's Gid is 16 bytes (the DDS GUID); it was 24 before Iron.
    data: array[uint8, 16] = _default(lambda: [0] * 16)


@final
@dataclass
class NodeEntitiesInfo(IdlStruct, typename=_dds_name("rmw_dds_common/msg/NodeEntitiesInfo")):
    node_namespace: str = ""
    node_name: str = ""
    reader_gid_seq: sequence[Gid] = _default(list)
    writer_gid_seq: sequence[Gid] = _default(list)


@final
@dataclass
class ParticipantEntitiesInfo(
    IdlStruct, typename=_dds_name("rmw_dds_common/msg/ParticipantEntitiesInfo")
):
    gid: Gid = _default(Gid)
    node_entities_info_seq: sequence[NodeEntitiesInfo] = _default(list)


#: Every message class by its ROS type name ('geometry_msgs/msg/WrenchStamped').
MESSAGE_TYPES: dict[str, type] = {}
for _cls in list(globals().values()):
    if isinstance(_cls, type) and issubclass(_cls, IdlStruct) and _cls is not IdlStruct:
        _pkg, _, _rest = _cls.__idl_typename__.split(".", 2)
        MESSAGE_TYPES[f"{_pkg}/msg/{_rest.removeprefix('dds_.').removesuffix('_')}"] = _cls


def ros_type_name(msg_type: type) -> str:
    """The ROS type name ('geometry_msgs/msg/WrenchStamped') of a message class."""
    package, _, rest = msg_type.__idl_typename__.split(".", 2)
    return f"{package}/msg/{rest.removeprefix('dds_.').removesuffix('_')}"


def dds_type_name(msg_type: type) -> str:
    """The DDS type name ('geometry_msgs::msg::dds_::WrenchStamped_') as seen on the wire."""
    return msg_type.__idl_typename__.replace(".", "::")


__all__ = [name for name in list(globals()) if name in {c.__name__ for c in MESSAGE_TYPES.values()}]
__all__ += ["MESSAGE_TYPES", "ros_type_name", "dds_type_name"]
