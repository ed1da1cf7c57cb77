"""ROS 2 sensor_msgs, rosgraph_msgs and tf2_msgs.

Wire-identical to rmw_cyclonedds_cpp: see the package's docstring (final structs, plain CDR).
No ``from __future__ import annotations``: cyclonedds reads the live annotations.
"""
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import float64, sequence, uint8

from ._idl import dds_name, default_field
from .std import Time, Header
from .geometry import TransformStamped


@final
@dataclass
class JointState(IdlStruct, typename=dds_name("sensor_msgs/msg/JointState")):
    header: Header = default_field(Header)
    name: sequence[str] = default_field(list)
    position: sequence[float64] = default_field(list)
    velocity: sequence[float64] = default_field(list)
    effort: sequence[float64] = default_field(list)


@final
@dataclass
class Clock(IdlStruct, typename=dds_name("rosgraph_msgs/msg/Clock")):
    clock: Time = default_field(Time)


@final
@dataclass
class TFMessage(IdlStruct, typename=dds_name("tf2_msgs/msg/TFMessage")):
    transforms: sequence[TransformStamped] = default_field(list)


@final
@dataclass
class CompressedImage(IdlStruct, typename=dds_name("sensor_msgs/msg/CompressedImage")):
    header: Header = default_field(Header)
    format: str = ""
    data: sequence[uint8] = default_field(list)
