"""ROS 2 message types as Cyclone DDS IDL structs, wire-identical to rmw_cyclonedds_cpp.

Each class mirrors its ROS 2 Jazzy ``.msg`` definition field by field (same names, same defaults),
so node code written against ``geometry_msgs.msg.WrenchStamped`` runs unchanged on these. The DDS
type name follows the ROS IDL mapping ``<pkg>::msg::dds_::<Type>_``, and every struct is ``final``:
that keeps the encoding plain CDR (XCDR1, encapsulation ``00 01 00 00``), which is what ROS 2
nodes send. Appendable or mutable structs would switch to XCDR2 and break compatibility.

One module per group of ROS packages (std: builtin_interfaces and std_msgs; geometry;
sensor: sensor_msgs, rosgraph_msgs, tf2_msgs; visualization; system: rcl_interfaces and
diagnostic_msgs; graph: rmw_dds_common); this package re-exports them all. Do not add ``from
__future__ import annotations`` to any of them: cyclonedds resolves the field types from the
live annotations (see MEASURED.md).
"""
from cyclonedds.idl import IdlStruct

from .std import (  # noqa: F401  (re-exported)
    Time, Duration, Header, Float64, Bool, String, ColorRGBA,
)
from .geometry import (  # noqa: F401  (re-exported)
    Vector3, Point, Quaternion, Pose, PoseStamped, PoseWithCovariance,
    PoseWithCovarianceStamped, Twist, TwistStamped, Wrench, WrenchStamped, Transform,
    TransformStamped,
)
from .sensor import (  # noqa: F401  (re-exported)
    JointState, Clock, TFMessage, CompressedImage,
)
from .visualization import (  # noqa: F401  (re-exported)
    UVCoordinate, MeshFile, Marker, MarkerArray,
)
from .system import (  # noqa: F401  (re-exported)
    FloatingPointRangeMsg, IntegerRangeMsg, ParameterValue, ParameterMsg,
    ParameterDescriptorMsg, SetParametersResult, ListParametersResult, ParameterEvent, Log,
    KeyValue, DiagnosticStatus, DiagnosticArray,
)
from .graph import (  # noqa: F401  (re-exported)
    Gid, NodeEntitiesInfo, ParticipantEntitiesInfo,
)

#: Every message class by its ROS type name ('geometry_msgs/msg/WrenchStamped').
MESSAGE_TYPES: dict[str, type] = {}
for _cls in list(globals().values()):
    if isinstance(_cls, type) and issubclass(_cls, IdlStruct) and _cls is not IdlStruct:
        _pkg, _, _rest = _cls.__idl_typename__.split(".", 2)
        MESSAGE_TYPES[f"{_pkg}/msg/{_rest.removeprefix('dds_.').removesuffix('_')}"] = _cls


def ros_type_name(msg_type: type) -> str:
    """Return the ROS type name ('geometry_msgs/msg/WrenchStamped') of a message class."""
    package, kind, rest = msg_type.__idl_typename__.split(".", 2)  # kind: msg, or srv
    return f"{package}/{kind}/{rest.removeprefix('dds_.').removesuffix('_')}"


def dds_type_name(msg_type: type) -> str:
    """Return the DDS type name ('geometry_msgs::msg::dds_::WrenchStamped_') seen on the wire."""
    return msg_type.__idl_typename__.replace(".", "::")


__all__ = [name for name in list(globals())
           if name in {c.__name__ for c in MESSAGE_TYPES.values()}]
__all__ += ["MESSAGE_TYPES", "ros_type_name", "dds_type_name"]
