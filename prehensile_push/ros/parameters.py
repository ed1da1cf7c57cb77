"""Parameters and ROS command-line arguments, with rclpy's semantics and clearer errors.

Supported: ``--ros-args`` with ``-p name:=value``, ``--params-file FILE`` (``node_name:
ros__parameters:`` blocks, and the ``/**`` wildcard), ``-r from:=to`` remapping, ``__ns:=`` and
``__node:=``. Values are YAML, as in ROS. Types are fixed by the declared default, as rclpy does
without dynamic typing: an override of another type is refused, not coerced.
"""
import fnmatch
from dataclasses import dataclass, field
from enum import IntEnum
from pathlib import Path
from typing import Any

import yaml


class ParameterError(Exception):
    """A parameter, parameter file or argument that cannot be accepted. The message says which.

    Takes rclpy's ParameterException arguments too: ``(message[, parameters])``.
    """

    def __init__(self, message: str, parameters=None) -> None:
        super().__init__(message if parameters is None else f"{message}: {parameters}")


class ParameterType(IntEnum):
    NOT_SET = 0
    BOOL = 1
    INTEGER = 2
    DOUBLE = 3
    STRING = 4
    BYTE_ARRAY = 5
    BOOL_ARRAY = 6
    INTEGER_ARRAY = 7
    DOUBLE_ARRAY = 8
    STRING_ARRAY = 9


def parameter_type_of(value: Any) -> ParameterType:
    """Return the ROS parameter type of a Python value.

    Raises ParameterError for types ROS has not got.
    """
    if value is None:
        return ParameterType.NOT_SET
    if isinstance(value, bool):
        return ParameterType.BOOL
    if isinstance(value, int):
        return ParameterType.INTEGER
    if isinstance(value, float):
        return ParameterType.DOUBLE
    if isinstance(value, str):
        return ParameterType.STRING
    if isinstance(value, (list, tuple)):
        kinds = {parameter_type_of(v) for v in value}
        if not kinds:
            raise ParameterError("an empty list has no parameter type; give at least one element")
        if kinds <= {ParameterType.BOOL}:
            return ParameterType.BOOL_ARRAY
        if kinds <= {ParameterType.INTEGER}:
            return ParameterType.INTEGER_ARRAY
        if (kinds <= {ParameterType.DOUBLE, ParameterType.INTEGER}
                and ParameterType.DOUBLE in kinds):
            return ParameterType.DOUBLE_ARRAY
        if kinds <= {ParameterType.STRING}:
            return ParameterType.STRING_ARRAY
    raise ParameterError(f"unsupported parameter value {value!r} (type {type(value).__name__})")


@dataclass(frozen=True)
class FloatingPointRange:
    from_value: float = 0.0
    to_value: float = 0.0
    step: float = 0.0


@dataclass(frozen=True)
class IntegerRange:
    from_value: int = 0
    to_value: int = 0
    step: int = 0


@dataclass
class ParameterDescriptor:
    """rcl_interfaces/ParameterDescriptor's fields that matter here."""

    name: str = ""
    type: int = 0
    description: str = ""
    additional_constraints: str = ""
    read_only: bool = False
    floating_point_range: list = field(default_factory=list)
    integer_range: list = field(default_factory=list)


@dataclass
class Parameter:
    name: str
    value: Any = None

    @property
    def type_(self) -> ParameterType:
        return parameter_type_of(self.value)


def check_value(node_name: str, name: str, value: Any, default: Any,
                descriptor: ParameterDescriptor, source: str) -> Any:
    """Validate an override against the declared type and range; return the value to use."""
    where = f"node '{node_name}', parameter '{name}'" + (f" (from {source})" if source else "")
    try:
        declared = parameter_type_of(default)
        given = parameter_type_of(value)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
    if declared != ParameterType.NOT_SET and given != declared:
        hint = " (write it with a decimal point, e.g. 5.0)" if (
            declared == ParameterType.DOUBLE and given == ParameterType.INTEGER) else ""
        raise ParameterError(
            f"{where}: expected {declared.name}, got {given.name} {value!r}{hint}")
    if descriptor.floating_point_range and isinstance(value, float):
        rng = descriptor.floating_point_range[0]
        if not (rng.from_value <= value <= rng.to_value) or value != value:
            raise ParameterError(
                f"{where}: {value!r} is outside its range [{rng.from_value}, {rng.to_value}]"
                + (f" — {descriptor.description}" if descriptor.description else ""))
    if descriptor.integer_range and isinstance(value, int) and not isinstance(value, bool):
        rng = descriptor.integer_range[0]
        if not (rng.from_value <= value <= rng.to_value):
            raise ParameterError(
                f"{where}: {value!r} is outside its range [{rng.from_value}, {rng.to_value}]")
    return value


@dataclass
class RosArguments:
    """What ``--ros-args`` carried for one node (or globally, from ``init(args=...)``)."""

    # name -> (value, source)
    parameter_overrides: dict[str, tuple[Any, str]] = field(default_factory=dict)
    params_files: list[Path] = field(default_factory=list)
    remappings: list[tuple[str, str]] = field(default_factory=list)
    namespace: str | None = None
    node_name: str | None = None

    def merged_with(self, other: "RosArguments") -> "RosArguments":
        """Return self's settings, overridden by other's (node arguments beat global ones)."""
        return RosArguments(
            parameter_overrides={**self.parameter_overrides, **other.parameter_overrides},
            params_files=[*self.params_files, *other.params_files],
            remappings=[*other.remappings, *self.remappings],
            namespace=other.namespace or self.namespace,
            node_name=other.node_name or self.node_name,
        )


def _numeric(value: Any) -> Any:
    """Read numbers as rcl does.

    rcl's YAML parser reads '1e-06' as a double where PyYAML (YAML 1.1) sees a string.
    """
    if isinstance(value, str):
        for cast in (int, float):
            try:
                return cast(value)
            except ValueError:
                pass
        return value
    if isinstance(value, list):
        return [_numeric(v) for v in value]
    if isinstance(value, dict):
        return {k: _numeric(v) for k, v in value.items()}
    return value


def _quoted(text: str) -> bool:
    text = text.strip()
    return len(text) >= 2 and text[0] == text[-1] and text[0] in "'\""


def value_from_text(text: str) -> Any:
    """Return a parameter value given as text (``-p name:=TEXT``), read as rcl reads it.

    YAML, with unquoted numbers as numbers ('1e-8' a double, which PyYAML alone reads as a
    string); a quoted value stays a string. Raises ParameterError on invalid YAML.
    """
    try:
        parsed = yaml.safe_load(text) if text != "" else ""
    except yaml.YAMLError as exc:
        raise ParameterError(f"not a valid YAML value ({exc})") from None
    return parsed if _quoted(text) else _numeric(parsed)


def _split_assignment(text: str, flag: str) -> tuple[str, str]:
    if ":=" not in text:
        raise ParameterError(f"'{flag} {text}': expected NAME:=VALUE")
    name, value = text.split(":=", 1)
    if not name:
        raise ParameterError(f"'{flag} {text}': empty name")
    return name, value


def parse_ros_arguments(argv: list[str]) -> tuple[RosArguments, list[str]]:
    """Split argv into ROS arguments (after ``--ros-args``, until ``--``) and the rest."""
    ros = RosArguments()
    rest: list[str] = []
    i, in_ros = 0, False
    while i < len(argv):
        arg = argv[i]
        if arg == "--ros-args":
            in_ros = True
        elif in_ros and arg == "--":
            in_ros = False
        elif not in_ros:
            rest.append(arg)
        elif arg in ("-p", "--param", "-r", "--remap", "--params-file"):
            if i + 1 >= len(argv):
                raise ParameterError(f"'{arg}' needs an argument")
            value = argv[i + 1]
            i += 1
            if arg in ("-p", "--param"):
                name, text = _split_assignment(value, arg)
                try:
                    parsed = value_from_text(text)
                except ParameterError as exc:
                    raise ParameterError(f"-p {value}: {exc}") from None
                ros.parameter_overrides[name] = (parsed, f"-p {value}")
            elif arg == "--params-file":
                ros.params_files.append(Path(value))
            else:
                src, dst = _split_assignment(value, arg)
                if src == "__ns":
                    ros.namespace = dst if dst.startswith("/") else "/" + dst
                elif src == "__node" or src == "__name":
                    ros.node_name = dst
                else:
                    ros.remappings.append((src, dst))
        elif arg in ("--log-level", "--enclave"):
            i += 1  # accepted for compatibility; our logger takes the level from the environment
        elif arg.startswith("--disable") or arg.startswith("--enable"):
            pass
        else:
            raise ParameterError(f"unknown ROS argument '{arg}'")
        i += 1
    return ros, rest


def _flatten(prefix: str, values: dict, out: dict) -> None:
    for key, value in values.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            _flatten(name, value, out)
        else:
            out[name] = value


def _numeric_unquoted(values: dict) -> dict:
    # Quoting is lost once PyYAML has parsed the file; strings that read as numbers are numbers,
    # as rcl's parser has them (a string parameter that looks numeric must be declared as such).
    return {k: (_numeric_unquoted(v) if isinstance(v, dict) else _numeric(v))
            for k, v in values.items()}


def load_params_file(path: Path, node_name: str, namespace: str) -> dict[str, tuple[Any, str]]:
    """Parameters for one node from a ROS 2 params file; later, more specific blocks win."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ParameterError(f"params file {path}: cannot read it ({exc.strerror})") from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ParameterError(f"params file {path}: not valid YAML ({exc})") from None
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ParameterError(f"params file {path}: top level must be a mapping of node names")
    fq_name = (namespace.rstrip("/") + "/" + node_name) if namespace else "/" + node_name
    found: dict[str, tuple[Any, str]] = {}
    # Wildcards first, so that a block naming the node exactly overrides them.
    keys = sorted(document, key=lambda k: ("*" not in str(k), len(str(k))), reverse=False)
    for key in keys:
        block = document[key]
        pattern = str(key)
        candidates = {fq_name, node_name, fq_name.lstrip("/")}
        regex_pattern = pattern.replace("/**", "*").replace("**", "*")
        if not any(fnmatch.fnmatchcase(c, regex_pattern) for c in candidates) and pattern != "/**":
            continue
        if not isinstance(block, dict) or "ros__parameters" not in block:
            raise ParameterError(
                f"params file {path}: block '{key}' must contain 'ros__parameters:'")
        params = block["ros__parameters"]
        if params is None:
            continue
        if not isinstance(params, dict):
            raise ParameterError(f"params file {path}: '{key}.ros__parameters' must be a mapping")
        flat: dict[str, Any] = {}
        _flatten("", _numeric_unquoted(params), flat)
        for name, value in flat.items():
            found[name] = (value, f"params file {path}")
    return found
