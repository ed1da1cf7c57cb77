"""ROS 2 rcl_interfaces (parameters, /rosout) and diagnostic_msgs.

Wire-identical to rmw_cyclonedds_cpp: see the package's docstring (final structs, plain CDR).
No ``from __future__ import annotations``: cyclonedds reads the live annotations.
"""
from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import float64, int64, sequence, uint32, uint64, uint8

from ._idl import dds_name, default_field
from .std import Time, Header


@final
@dataclass
class FloatingPointRangeMsg(IdlStruct,
                            typename=dds_name("rcl_interfaces/msg/FloatingPointRange")):
    from_value: float64 = 0.0
    to_value: float64 = 0.0
    step: float64 = 0.0


@final
@dataclass
class IntegerRangeMsg(IdlStruct, typename=dds_name("rcl_interfaces/msg/IntegerRange")):
    from_value: int64 = 0
    to_value: int64 = 0
    step: uint64 = 0


@final
@dataclass
class ParameterValue(IdlStruct, typename=dds_name("rcl_interfaces/msg/ParameterValue")):
    type: uint8 = 0
    bool_value: bool = False
    integer_value: int64 = 0
    double_value: float64 = 0.0
    string_value: str = ""
    byte_array_value: sequence[uint8] = default_field(list)
    bool_array_value: sequence[bool] = default_field(list)
    integer_array_value: sequence[int64] = default_field(list)
    double_array_value: sequence[float64] = default_field(list)
    string_array_value: sequence[str] = default_field(list)


@final
@dataclass
class ParameterMsg(IdlStruct, typename=dds_name("rcl_interfaces/msg/Parameter")):
    name: str = ""
    value: ParameterValue = default_field(ParameterValue)


@final
@dataclass
class ParameterDescriptorMsg(IdlStruct,
                             typename=dds_name("rcl_interfaces/msg/ParameterDescriptor")):
    name: str = ""
    type: uint8 = 0
    description: str = ""
    additional_constraints: str = ""
    read_only: bool = False
    dynamic_typing: bool = False
    floating_point_range: sequence[FloatingPointRangeMsg, 1] = default_field(list)
    integer_range: sequence[IntegerRangeMsg, 1] = default_field(list)


@final
@dataclass
class SetParametersResult(IdlStruct, typename=dds_name("rcl_interfaces/msg/SetParametersResult")):
    successful: bool = False
    reason: str = ""


@final
@dataclass
class ListParametersResult(IdlStruct,
                           typename=dds_name("rcl_interfaces/msg/ListParametersResult")):
    names: sequence[str] = default_field(list)
    prefixes: sequence[str] = default_field(list)


@final
@dataclass
class ParameterEvent(IdlStruct, typename=dds_name("rcl_interfaces/msg/ParameterEvent")):
    stamp: Time = default_field(Time)
    node: str = ""
    new_parameters: sequence[ParameterMsg] = default_field(list)
    changed_parameters: sequence[ParameterMsg] = default_field(list)
    deleted_parameters: sequence[ParameterMsg] = default_field(list)


@final
@dataclass
class Log(IdlStruct, typename=dds_name("rcl_interfaces/msg/Log")):
    stamp: Time = default_field(Time)
    level: uint8 = 0
    name: str = ""
    msg: str = ""
    file: str = ""
    function: str = ""
    line: uint32 = 0

    DEBUG = 10
    INFO = 20
    WARN = 30
    ERROR = 40
    FATAL = 50


@final
@dataclass
class KeyValue(IdlStruct, typename=dds_name("diagnostic_msgs/msg/KeyValue")):
    key: str = ""
    value: str = ""


@final
@dataclass
class DiagnosticStatus(IdlStruct, typename=dds_name("diagnostic_msgs/msg/DiagnosticStatus")):
    level: uint8 = 0
    name: str = ""
    message: str = ""
    hardware_id: str = ""
    values: sequence[KeyValue] = default_field(list)

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@final
@dataclass
class DiagnosticArray(IdlStruct, typename=dds_name("diagnostic_msgs/msg/DiagnosticArray")):
    header: Header = default_field(Header)
    status: sequence[DiagnosticStatus] = default_field(list)
