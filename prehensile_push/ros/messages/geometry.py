"""ROS 2 geometry_msgs: points, poses, twists, wrenches, transforms.

Wire-identical to rmw_cyclonedds_cpp: see the package's docstring (final structs, plain CDR).
No ``from __future__ import annotations``: cyclonedds reads the live annotations.
"""
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, float64

from ._idl import dds_name, default_field
from .std import Header


@final
@dataclass
class Vector3(IdlStruct, typename=dds_name("geometry_msgs/msg/Vector3")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Point(IdlStruct, typename=dds_name("geometry_msgs/msg/Point")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@final
@dataclass
class Quaternion(IdlStruct, typename=dds_name("geometry_msgs/msg/Quaternion")):
    # ROS's default quaternion is the identity (w = 1), not all zeros.
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@final
@dataclass
class Pose(IdlStruct, typename=dds_name("geometry_msgs/msg/Pose")):
    position: Point = default_field(Point)
    orientation: Quaternion = default_field(Quaternion)


@final
@dataclass
class PoseStamped(IdlStruct, typename=dds_name("geometry_msgs/msg/PoseStamped")):
    header: Header = default_field(Header)
    pose: Pose = default_field(Pose)


@final
@dataclass
class PoseWithCovariance(IdlStruct, typename=dds_name("geometry_msgs/msg/PoseWithCovariance")):
    pose: Pose = default_field(Pose)
    covariance: array[float64, 36] = default_field(lambda: [0.0] * 36)


@final
@dataclass
class PoseWithCovarianceStamped(
    IdlStruct, typename=dds_name("geometry_msgs/msg/PoseWithCovarianceStamped")
):
    header: Header = default_field(Header)
    pose: PoseWithCovariance = default_field(PoseWithCovariance)


@final
@dataclass
class Twist(IdlStruct, typename=dds_name("geometry_msgs/msg/Twist")):
    linear: Vector3 = default_field(Vector3)
    angular: Vector3 = default_field(Vector3)


@final
@dataclass
class TwistStamped(IdlStruct, typename=dds_name("geometry_msgs/msg/TwistStamped")):
    header: Header = default_field(Header)
    twist: Twist = default_field(Twist)


@final
@dataclass
class Wrench(IdlStruct, typename=dds_name("geometry_msgs/msg/Wrench")):
    force: Vector3 = default_field(Vector3)
    torque: Vector3 = default_field(Vector3)


@final
@dataclass
class WrenchStamped(IdlStruct, typename=dds_name("geometry_msgs/msg/WrenchStamped")):
    header: Header = default_field(Header)
    wrench: Wrench = default_field(Wrench)


@final
@dataclass
class Transform(IdlStruct, typename=dds_name("geometry_msgs/msg/Transform")):
    translation: Vector3 = default_field(Vector3)
    rotation: Quaternion = default_field(Quaternion)


@final
@dataclass
class TransformStamped(IdlStruct, typename=dds_name("geometry_msgs/msg/TransformStamped")):
    header: Header = default_field(Header)
    child_frame_id: str = ""
    transform: Transform = default_field(Transform)
