"""ROS 2 builtin_interfaces and std_msgs: the stamps and plain values.

Wire-identical to rmw_cyclonedds_cpp: see the package's docstring (final structs, plain CDR).
No ``from __future__ import annotations``: cyclonedds reads the live annotations.
"""
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import float32, float64, int32, uint32

from ._idl import dds_name, default_field


@final
@dataclass
class Time(IdlStruct, typename=dds_name("builtin_interfaces/msg/Time")):
    sec: int32 = 0
    nanosec: uint32 = 0


@final
@dataclass
class Duration(IdlStruct, typename=dds_name("builtin_interfaces/msg/Duration")):
    sec: int32 = 0
    nanosec: uint32 = 0


# --- std_msgs -----------------------------------------------------------------------------------


@final
@dataclass
class Header(IdlStruct, typename=dds_name("std_msgs/msg/Header")):
    stamp: Time = default_field(Time)
    frame_id: str = ""


@final
@dataclass
class Float64(IdlStruct, typename=dds_name("std_msgs/msg/Float64")):
    data: float64 = 0.0


@final
@dataclass
class Bool(IdlStruct, typename=dds_name("std_msgs/msg/Bool")):
    data: bool = False


@final
@dataclass
class String(IdlStruct, typename=dds_name("std_msgs/msg/String")):
    data: str = ""


@final
@dataclass
class ColorRGBA(IdlStruct, typename=dds_name("std_msgs/msg/ColorRGBA")):
    r: float32 = 0.0
    g: float32 = 0.0
    b: float32 = 0.0
    a: float32 = 0.0
