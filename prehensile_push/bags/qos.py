"""QoS profiles as rosbag2 stores them (``offered_qos_profiles``, metadata version 9).

rosbag2 (Iron and later, so Jazzy) serialises each offered profile as a YAML mapping with the
policy names as lower-case rmw strings (``rmw_qos_*_policy_to_str``) and durations as
``{sec, nsec}``; "infinite" is ``RMW_DURATION_INFINITE`` = {sec: 9223372036, nsec: 854775807}.
Bags of metadata version <= 8 used the rmw enum integers instead; :func:`parse_qos_yaml`
reads both.
"""
from __future__ import annotations

from dataclasses import dataclass

import yaml

#: rmw's RMW_DURATION_INFINITE in nanoseconds (INT64_MAX).
DURATION_INFINITE_NS = 2**63 - 1

_HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
_RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
_DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
_LIVELINESS = ("system_default", "automatic", "", "manual_by_topic", "unknown", "best_available")


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile of a topic.

    Durations are in nanoseconds; :data:`DURATION_INFINITE_NS` means infinite, 0 unspecified.
    The defaults are rclcpp's default profile (reliable, volatile, keep_last 10).
    """

    reliability: str = "reliable"
    durability: str = "volatile"
    history: str = "keep_last"
    depth: int = 10
    deadline_ns: int = DURATION_INFINITE_NS
    lifespan_ns: int = DURATION_INFINITE_NS
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int = DURATION_INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for name, allowed in (("reliability", _RELIABILITY), ("durability", _DURABILITY),
                              ("history", _HISTORY), ("liveliness", _LIVELINESS)):
            if getattr(self, name) not in allowed or not getattr(self, name):
                raise ValueError(f"QoS {name} {getattr(self, name)!r} not one of {allowed}")
        if self.depth < 0:
            raise ValueError(f"QoS depth must be >= 0, got {self.depth}")

    def to_dict(self) -> dict:
        """Return the rosbag2 v9 mapping, keys in rosbag2's order."""
        return {
            "history": self.history,
            "depth": self.depth,
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": _dur(self.deadline_ns),
            "lifespan": _dur(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": _dur(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "QosProfile":
        """Parse a rosbag2 mapping, v9 (strings) or <= v8 (rmw enum integers)."""
        return cls(
            history=_policy(d.get("history", "unknown"), _HISTORY),
            depth=int(d.get("depth", 0)),
            reliability=_policy(d.get("reliability", "unknown"), _RELIABILITY),
            durability=_policy(d.get("durability", "unknown"), _DURABILITY),
            deadline_ns=_ns(d.get("deadline")),
            lifespan_ns=_ns(d.get("lifespan")),
            liveliness=_policy(d.get("liveliness", "unknown"), _LIVELINESS),
            liveliness_lease_duration_ns=_ns(d.get("liveliness_lease_duration")),
            avoid_ros_namespace_conventions=bool(d.get("avoid_ros_namespace_conventions", False)),
        )

    def short(self) -> str:
        """Compact form for `bag info`, e.g. ``reliable/volatile/keep_last(10)``."""
        hist = f"{self.history}({self.depth})" if self.history == "keep_last" else self.history
        return f"{self.reliability}/{self.durability}/{hist}"


def _dur(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _ns(d: dict | None) -> int:
    if not d:
        return 0
    return min(int(d["sec"]) * 1_000_000_000 + int(d["nsec"]), DURATION_INFINITE_NS)


def _policy(value, allowed: tuple[str, ...]) -> str:
    """Map an rmw enum integer (metadata <= v8; index into ``allowed``) or string to a string."""
    if isinstance(value, int):
        return allowed[value] if 0 <= value < len(allowed) and allowed[value] else "unknown"
    value = str(value).lower()
    return value if value in allowed else "unknown"


def dump_qos_yaml(profiles: list[QosProfile]) -> str:
    """Channel-metadata string: a YAML sequence of mappings (like yaml-cpp's YAML::Dump)."""
    if not profiles:
        return ""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False,
                          default_flow_style=False)


def parse_qos_yaml(text: str | list | None) -> list[QosProfile]:
    """Parse ``offered_qos_profiles`` (a YAML string, or an already-loaded list)."""
    if not text:
        return []
    items = yaml.safe_load(text) if isinstance(text, str) else text
    if not isinstance(items, list):
        return []
    return [QosProfile.from_dict(item) for item in items if isinstance(item, dict)]
