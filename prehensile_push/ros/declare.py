"""Declared parameters: one spec per parameter (default, unit, range), declared in one call.

Each node file lists its parameters as ``PARAMS = [Param(...), ...]``; that list is the one
source of their defaults, units and ranges (config/<node>.yaml holds only what a deployment
changes, checked against these lists by test/nodes/test_config_files.py).

Live updates (``ros2 param set``): a parameter marked ``live`` takes effect at once — the node
reads it from its values dict at every use, or rebuilds what depends on it in its
``on_change`` hook. One that is not live (a rate, a filter built at start-up, the scenario) is
refused with the reason, never accepted and silently ignored. A restarted node comes back with
its files' values: a set is not written back.
"""
from dataclasses import dataclass
from typing import Any, Callable

import prehensile_push.ros as ros


@dataclass(frozen=True)
class Param:
    """One declared parameter: default (its type fixes the parameter's type), unit, range."""

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    live: bool = True  # a running node takes a new value (False: read once at start-up)

    def in_range(self, value: Any) -> bool:
        """Whether ``value`` lies in [low, high] (always true without a range)."""
        if self.low is None or isinstance(value, (bool, str, list)):
            return True
        return self.low <= value <= self.high


def declare(node, specs: list[Param],
            on_change: Callable[[dict[str, Any]], str | None] | None = None) -> dict[str, Any]:
    """Declare each parameter with a descriptor (description with units, range); return values.

    Out-of-range or mistyped values raise ParameterError naming node and parameter. The returned
    dict is kept current by live updates; ``on_change(new_values)`` is called before a live set
    is accepted and may refuse it by returning the reason.
    """
    values = {}
    for spec in specs:
        descriptor = ros.ParameterDescriptor(
            description=spec.description + ("" if spec.live else " (read at start-up)"))
        integer = isinstance(spec.default, int) and not isinstance(spec.default, bool)
        if spec.low is not None and isinstance(spec.default, float):
            descriptor.floating_point_range = [
                ros.FloatingPointRange(from_value=spec.low, to_value=spec.high, step=0.0)]
        elif spec.low is not None and integer:
            descriptor.integer_range = [
                ros.IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
        values[spec.name] = node.declare_parameter(spec.name, spec.default, descriptor).value
    node.add_on_set_parameters_callback(_live_updates(node, specs, values, on_change))
    for name in getattr(node, "undeclared_overrides", lambda: [])():
        if name != "use_sim_time":
            node.get_logger().warning(f"parameter '{name}' was given but this node has no such "
                                      "parameter (typo in the params file?)")
    return values


def _live_updates(node, specs: list[Param], values: dict[str, Any],
                  on_change: Callable[[dict[str, Any]], str | None] | None) -> Callable:
    by_name = {spec.name: spec for spec in specs}

    def on_set(parameters) -> "ros.SetParametersResult":
        new = {}
        for parameter in parameters:
            spec = by_name.get(parameter.name)
            if spec is None:
                continue  # not ours (rclpy's use_sim_time): its owner decides
            if not spec.live:
                return _refused(node, f"'{parameter.name}' is read at start-up; restart the node "
                                      "to change it (set it in its params file)")
            if not spec.in_range(parameter.value):
                return _refused(node, f"'{parameter.name}' = {parameter.value!r} is outside "
                                      f"[{spec.low}, {spec.high}]")
            new[parameter.name] = parameter.value
        if on_change is not None:
            reason = on_change({**values, **new})
            if reason:
                return _refused(node, reason)
        for name, value in new.items():
            node.get_logger().info(f"parameter '{name}': {values[name]!r} -> {value!r}")
            values[name] = value
        return ros.SetParametersResult(successful=True)
    return on_set


def _refused(node, reason: str) -> "ros.SetParametersResult":
    diagnostics = getattr(node, "diagnostics", None)
    if diagnostics is not None:
        diagnostics.reject("parameter set")
    node.get_logger().warning(f"parameter set refused: {reason}")
    return ros.SetParametersResult(successful=False, reason=reason)
