"""ROS 2 service types our layer serves or calls, as Cyclone DDS structs (rclpy's shape).

Each service type ``pkg/srv/Name`` is a class with ``Request`` and ``Response`` members, as in
rclpy (``from std_srvs.srv import Trigger``; ``Trigger.Request()``). On the wire (rmw_cyclonedds,
``serdata.cpp``/``Serialization.cpp``) a request or reply is the plain CDR of the struct with a
16-byte header in front of the body — the client's 64-bit id and the request's sequence number —
on the topics ``rq/<service>Request`` and ``rr/<service>Reply``, with type names
``pkg::srv::dds_::Name_Request_`` / ``_Response_``. The header is a multiple of 8 bytes, so the
body's alignment is that of the plain struct: we (de)serialise the plain struct and splice it.

An empty request carries rosidl's ``structure_needs_at_least_one_member`` byte, as C++ does.
"""
import types
from dataclasses import MISSING, dataclass, field
from functools import lru_cache

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import int64, sequence, uint8, uint64

from .messages import (
    ListParametersResult, ParameterDescriptorMsg, ParameterMsg, ParameterValue,
    SetParametersResult,
)


def _name(ros_service: str, part: str) -> str:
    package, _, name = ros_service.split("/")
    return f"{package}.srv.dds_.{name}_{part}_"


def _default(factory):
    return field(default_factory=factory)


@lru_cache(maxsize=None)
def wire_type(part: type) -> type:
    """Build the DDS topic type of a request/response: the header's fields, then ``part``'s.

    Cyclone checks written CDR against the topic's type, so the topic must describe the
    header too; its bytes are exactly ``pack(guid, seq, part().serialize())``.
    """
    annotations = {"client_guid": uint64, "sequence_number": int64, **part.__annotations__}

    def body(namespace: dict) -> None:
        namespace["__annotations__"] = annotations
        namespace["client_guid"] = 0
        namespace["sequence_number"] = 0
        for name in part.__annotations__:
            original = part.__dataclass_fields__[name]
            namespace[name] = (field(default=original.default)
                               if original.default_factory is MISSING
                               else field(default_factory=original.default_factory))
    cls = types.new_class(part.__name__ + "Wire", (IdlStruct,),
                          {"typename": part.__idl_typename__}, body)
    return final(dataclass(cls))


class ServiceType:
    """Base of a service type: ``Request``, ``Response`` and the ROS name ``pkg/srv/Name``."""

    Request: type
    Response: type
    ros_name: str


# --- std_srvs/srv/Trigger ----------------------------------------------------------------------

@final
@dataclass
class _TriggerRequest(IdlStruct, typename=_name("std_srvs/srv/Trigger", "Request")):
    structure_needs_at_least_one_member: uint8 = 0


@final
@dataclass
class _TriggerResponse(IdlStruct, typename=_name("std_srvs/srv/Trigger", "Response")):
    success: bool = False
    message: str = ""


class Trigger(ServiceType):
    ros_name = "std_srvs/srv/Trigger"
    Request = _TriggerRequest
    Response = _TriggerResponse


# --- rcl_interfaces: the parameter services every node offers -----------------------------------

@final
@dataclass
class _ListParametersRequest(IdlStruct,
                             typename=_name("rcl_interfaces/srv/ListParameters", "Request")):
    prefixes: sequence[str] = _default(list)
    depth: uint64 = 0

    DEPTH_RECURSIVE = 0


@final
@dataclass
class _ListParametersResponse(IdlStruct,
                              typename=_name("rcl_interfaces/srv/ListParameters", "Response")):
    result: ListParametersResult = _default(ListParametersResult)


class ListParameters(ServiceType):
    ros_name = "rcl_interfaces/srv/ListParameters"
    Request = _ListParametersRequest
    Response = _ListParametersResponse


@final
@dataclass
class _GetParametersRequest(IdlStruct,
                            typename=_name("rcl_interfaces/srv/GetParameters", "Request")):
    names: sequence[str] = _default(list)


@final
@dataclass
class _GetParametersResponse(IdlStruct,
                             typename=_name("rcl_interfaces/srv/GetParameters", "Response")):
    values: sequence[ParameterValue] = _default(list)


class GetParameters(ServiceType):
    ros_name = "rcl_interfaces/srv/GetParameters"
    Request = _GetParametersRequest
    Response = _GetParametersResponse


@final
@dataclass
class _SetParametersRequest(IdlStruct,
                            typename=_name("rcl_interfaces/srv/SetParameters", "Request")):
    parameters: sequence[ParameterMsg] = _default(list)


@final
@dataclass
class _SetParametersResponse(IdlStruct,
                             typename=_name("rcl_interfaces/srv/SetParameters", "Response")):
    results: sequence[SetParametersResult] = _default(list)


class SetParameters(ServiceType):
    ros_name = "rcl_interfaces/srv/SetParameters"
    Request = _SetParametersRequest
    Response = _SetParametersResponse


@final
@dataclass
class _SetParametersAtomicallyRequest(
        IdlStruct, typename=_name("rcl_interfaces/srv/SetParametersAtomically", "Request")):
    parameters: sequence[ParameterMsg] = _default(list)


@final
@dataclass
class _SetParametersAtomicallyResponse(
        IdlStruct, typename=_name("rcl_interfaces/srv/SetParametersAtomically", "Response")):
    result: SetParametersResult = _default(SetParametersResult)


class SetParametersAtomically(ServiceType):
    ros_name = "rcl_interfaces/srv/SetParametersAtomically"
    Request = _SetParametersAtomicallyRequest
    Response = _SetParametersAtomicallyResponse


@final
@dataclass
class _DescribeParametersRequest(
        IdlStruct, typename=_name("rcl_interfaces/srv/DescribeParameters", "Request")):
    names: sequence[str] = _default(list)


@final
@dataclass
class _DescribeParametersResponse(
        IdlStruct, typename=_name("rcl_interfaces/srv/DescribeParameters", "Response")):
    descriptors: sequence[ParameterDescriptorMsg] = _default(list)


class DescribeParameters(ServiceType):
    ros_name = "rcl_interfaces/srv/DescribeParameters"
    Request = _DescribeParametersRequest
    Response = _DescribeParametersResponse


@final
@dataclass
class _GetParameterTypesRequest(
        IdlStruct, typename=_name("rcl_interfaces/srv/GetParameterTypes", "Request")):
    names: sequence[str] = _default(list)


@final
@dataclass
class _GetParameterTypesResponse(
        IdlStruct, typename=_name("rcl_interfaces/srv/GetParameterTypes", "Response")):
    types: sequence[uint8] = _default(list)


class GetParameterTypes(ServiceType):
    ros_name = "rcl_interfaces/srv/GetParameterTypes"
    Request = _GetParameterTypesRequest
    Response = _GetParameterTypesResponse


SERVICE_TYPES: dict[str, type] = {
    cls.ros_name: cls for cls in (Trigger, ListParameters, GetParameters, SetParameters,
                                  SetParametersAtomically, DescribeParameters, GetParameterTypes)}
