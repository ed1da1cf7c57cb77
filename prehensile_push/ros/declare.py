"""Declared parameters: one spec per parameter (default, unit, range), declared in one call.

Each node file lists its parameters as ``PARAMS = [Param(...), ...]``; that list is the one
source of their defaults, units and ranges (config/<node>.yaml holds only what a deployment
changes, checked against these lists by test/nodes/test_config_files.py).
"""
from dataclasses import dataclass
from typing import Any

import prehensile_push.ros as ros


@dataclass(frozen=True)
class Param:
    """One declared parameter: default (its type fixes the parameter's type), unit, range."""

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None

    def in_range(self, value: Any) -> bool:
        """Whether ``value`` lies in [low, high] (always true without a range)."""
        if self.low is None or isinstance(value, (bool, str, list)):
            return True
        return self.low <= value <= self.high


def declare(node, specs: list[Param]) -> dict[str, Any]:
    """Declare each parameter with a descriptor (description with units, range); return values.

    Out-of-range or mistyped values raise ParameterError naming node and parameter.
    """
    values = {}
    for spec in specs:
        descriptor = ros.ParameterDescriptor(description=spec.description)
        integer = isinstance(spec.default, int) and not isinstance(spec.default, bool)
        if spec.low is not None and isinstance(spec.default, float):
            descriptor.floating_point_range = [
                ros.FloatingPointRange(from_value=spec.low, to_value=spec.high, step=0.0)]
        elif spec.low is not None and integer:
            descriptor.integer_range = [
                ros.IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
        values[spec.name] = node.declare_parameter(spec.name, spec.default, descriptor).value
    for name in getattr(node, "undeclared_overrides", lambda: [])():
        if name != "use_sim_time":
            node.get_logger().warning(f"parameter '{name}' was given but this node has no such "
                                      "parameter (typo in the params file?)")
    return values
