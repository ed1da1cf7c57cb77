"""The parameter services, /parameter_events and live updates of our Node (rclpy's semantics).

Every node offers ``~/list_parameters``, ``~/get_parameters``, ``~/set_parameters``,
``~/set_parameters_atomically``, ``~/describe_parameters`` and ``~/get_parameter_types``
(rcl_interfaces/srv), so ``ros2 param list/get/set/describe/dump`` work against it. A set is
checked against the declared type, range and read-only flag, then offered to the node's
``add_on_set_parameters_callback`` callbacks (a node rejects what it cannot take while running),
then applied and announced on ``/parameter_events``.
"""
from typing import Any

from . import messages as msg
from .parameters import (
    Parameter, ParameterDescriptor, ParameterError, ParameterType, parameter_type_of,
)
from .qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from . import srv_types as srv

#: rmw_qos_profile_parameter_events: reliable, volatile, keep last 1000.
PARAMETER_EVENTS_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                  durability=DurabilityPolicy.VOLATILE)

_FIELD = {
    ParameterType.BOOL: "bool_value", ParameterType.INTEGER: "integer_value",
    ParameterType.DOUBLE: "double_value", ParameterType.STRING: "string_value",
    ParameterType.BYTE_ARRAY: "byte_array_value", ParameterType.BOOL_ARRAY: "bool_array_value",
    ParameterType.INTEGER_ARRAY: "integer_array_value",
    ParameterType.DOUBLE_ARRAY: "double_array_value",
    ParameterType.STRING_ARRAY: "string_array_value",
}


def to_value_msg(value: Any) -> msg.ParameterValue:
    kind = parameter_type_of(value)
    out = msg.ParameterValue(type=int(kind))
    if kind == ParameterType.DOUBLE_ARRAY:
        value = [float(v) for v in value]
    elif kind in (ParameterType.BOOL_ARRAY, ParameterType.INTEGER_ARRAY,
                  ParameterType.STRING_ARRAY):
        value = list(value)
    if kind != ParameterType.NOT_SET:
        setattr(out, _FIELD[kind], value)
    return out


def from_value_msg(value: msg.ParameterValue) -> Any:
    kind = ParameterType(value.type)
    if kind == ParameterType.NOT_SET:
        return None
    out = getattr(value, _FIELD[kind])
    return list(out) if isinstance(out, (list, tuple)) else out


def to_descriptor_msg(name: str, value: Any, d: ParameterDescriptor) -> msg.ParameterDescriptorMsg:
    return msg.ParameterDescriptorMsg(
        name=name, type=int(parameter_type_of(value)), description=d.description,
        additional_constraints=d.additional_constraints, read_only=d.read_only,
        floating_point_range=[msg.FloatingPointRangeMsg(r.from_value, r.to_value, r.step)
                              for r in d.floating_point_range],
        integer_range=[msg.IntegerRangeMsg(r.from_value, r.to_value, r.step)
                       for r in d.integer_range])


def parameter_event(node, new=(), changed=()) -> msg.ParameterEvent:
    stamp = node.get_clock().now().to_msg()
    return msg.ParameterEvent(
        stamp=stamp, node=node.get_fully_qualified_name(),
        new_parameters=[msg.ParameterMsg(p.name, to_value_msg(p.value)) for p in new],
        changed_parameters=[msg.ParameterMsg(p.name, to_value_msg(p.value)) for p in changed])


class ParameterServices:
    """The six rcl_interfaces services of one node, answering from its parameter table."""

    def __init__(self, node) -> None:
        self.node = node
        base = node.get_fully_qualified_name()
        self.services = [
            node.create_service(srv.ListParameters, f"{base}/list_parameters", self._list),
            node.create_service(srv.GetParameters, f"{base}/get_parameters", self._get),
            node.create_service(srv.SetParameters, f"{base}/set_parameters", self._set),
            node.create_service(srv.SetParametersAtomically,
                                f"{base}/set_parameters_atomically", self._set_atomically),
            node.create_service(srv.DescribeParameters, f"{base}/describe_parameters",
                                self._describe),
            node.create_service(srv.GetParameterTypes, f"{base}/get_parameter_types",
                                self._types),
        ]

    def _list(self, request, response):
        names = sorted(self.node._parameters)
        prefixes = list(request.prefixes)
        depth = request.depth
        result = msg.ListParametersResult()
        for name in names:
            if prefixes and not any(name == p or name.startswith(p + ".") for p in prefixes):
                continue
            if depth and name.count(".") >= depth and not prefixes:
                continue
            result.names.append(name)
            if "." in name:
                prefix = name.rsplit(".", 1)[0]
                if prefix not in result.prefixes:
                    result.prefixes.append(prefix)
        response.result = result
        return response

    def _get(self, request, response):
        # rclpy answers NOT_SET for an undeclared name rather than failing the whole call.
        response.values = [to_value_msg(self.node._parameters[n].value)
                           if n in self.node._parameters else msg.ParameterValue()
                           for n in request.names]
        return response

    def _incoming(self, parameters) -> list[Parameter]:
        return [Parameter(p.name, from_value_msg(p.value)) for p in parameters]

    def _set(self, request, response):
        response.results = [self.node.set_parameters([p])[0]
                            for p in self._incoming(request.parameters)]
        return response

    def _set_atomically(self, request, response):
        response.result = self.node.set_parameters_atomically(self._incoming(request.parameters))
        return response

    def _describe(self, request, response):
        out = []
        for name in request.names:
            if name in self.node._parameters:
                out.append(to_descriptor_msg(name, self.node._parameters[name].value,
                                             self.node._descriptors[name]))
            else:
                out.append(msg.ParameterDescriptorMsg(name=name))
        response.descriptors = out
        return response

    def _types(self, request, response):
        response.types = [int(parameter_type_of(self.node._parameters[n].value))
                          if n in self.node._parameters else 0 for n in request.names]
        return response


def check_set(node, parameter: Parameter) -> str | None:
    """Why ``parameter`` cannot be set on ``node`` (type, range, read-only), or None if it can."""
    from .parameters import check_value
    if parameter.name not in node._parameters:
        return f"parameter '{parameter.name}' is not declared"
    descriptor = node._descriptors[parameter.name]
    if descriptor.read_only:
        return f"parameter '{parameter.name}' is read-only"
    try:
        check_value(node.get_name(), parameter.name, parameter.value,
                    node._parameters[parameter.name].value, descriptor, "set")
    except ParameterError as exc:
        return str(exc)
    return None
