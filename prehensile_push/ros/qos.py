"""rclpy-shaped QoS profiles, mapped onto DDS policies exactly the way rmw_cyclonedds does.

ROS's defaults are not DDS's: a ROS profile always sets history, depth, reliability and durability,
and leaves deadline, lifespan and liveliness lease at "infinite" with automatic liveliness. Every
policy is set explicitly here so that a plain DDS default never leaks onto the wire.
"""
from dataclasses import dataclass, replace
from enum import IntEnum


class HistoryPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2


class ReliabilityPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2


class DurabilityPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2


@dataclass(frozen=True)
class QoSProfile:
    """The subset of rclpy.qos.QoSProfile our nodes use; same field names and defaults."""

    depth: int = 10
    history: HistoryPolicy = HistoryPolicy.KEEP_LAST
    reliability: ReliabilityPolicy = ReliabilityPolicy.RELIABLE
    durability: DurabilityPolicy = DurabilityPolicy.VOLATILE

    def __post_init__(self) -> None:
        if self.history == HistoryPolicy.KEEP_LAST and self.depth < 1:
            raise ValueError(f"QoS depth must be >= 1 for KEEP_LAST, got {self.depth}")

    def with_(self, **changes) -> "QoSProfile":
        return replace(self, **changes)


#: rclpy.qos.qos_profile_sensor_data: BEST_EFFORT, VOLATILE, KEEP_LAST 5.
qos_profile_sensor_data = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
#: rclpy.qos.qos_profile_system_default as rmw resolves it: RELIABLE, VOLATILE, KEEP_LAST 10.
qos_profile_system_default = QoSProfile(depth=10)
#: A latched topic (e.g. /surface/pose): TRANSIENT_LOCAL so late subscribers get the last value.
qos_profile_latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: What rclpy's TimeSource subscribes to /clock with.
qos_profile_clock = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def as_profile(qos_or_depth: "QoSProfile | int") -> QoSProfile:
    """Return the profile, with rclpy's semantics.

    An integer depth means RELIABLE, VOLATILE, KEEP_LAST depth.
    """
    if isinstance(qos_or_depth, QoSProfile):
        return qos_or_depth
    if isinstance(qos_or_depth, bool) or not isinstance(qos_or_depth, int):
        raise TypeError(f"QoS must be a QoSProfile or an int depth, got {qos_or_depth!r}")
    return QoSProfile(depth=qos_or_depth)


def compatible(offered: QoSProfile, requested: QoSProfile) -> bool:
    """DDS request-vs-offered matching for the two policies that can refuse a match."""
    if requested.reliability == ReliabilityPolicy.RELIABLE and (
        offered.reliability == ReliabilityPolicy.BEST_EFFORT
    ):
        return False
    if requested.durability == DurabilityPolicy.TRANSIENT_LOCAL and (
        offered.durability == DurabilityPolicy.VOLATILE
    ):
        return False
    return True


def to_dds_qos(profile: QoSProfile):
    """Return the cyclonedds Qos that rmw_cyclonedds_cpp would create for this ROS profile."""
    from cyclonedds.qos import Policy, Qos
    from cyclonedds.util import duration

    if profile.history == HistoryPolicy.KEEP_ALL:
        history = Policy.History.KeepAll
    else:
        history = Policy.History.KeepLast(profile.depth)
    if profile.reliability == ReliabilityPolicy.BEST_EFFORT:
        reliability = Policy.Reliability.BestEffort
    else:
        # rmw_cyclonedds uses DDS's default blocking time for reliable writers (100 ms).
        reliability = Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100))
    if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        durability = Policy.Durability.TransientLocal
    else:
        durability = Policy.Durability.Volatile
    return Qos(
        history,
        reliability,
        durability,
        Policy.Deadline(duration(infinite=True)),
        Policy.Lifespan(duration(infinite=True)),
        Policy.Liveliness.Automatic(lease_duration=duration(infinite=True)),
        # Plain CDR (XCDR1), as ROS 2 nodes send it.
        Policy.DataRepresentation(use_cdrv0_representation=True),
        # A transient-local writer must keep as many samples as its history depth for late joiners.
        Policy.DurabilityService(
            cleanup_delay=0,
            history=history,
            max_samples=-1,
            max_instances=-1,
            max_samples_per_instance=-1,
        ),
    )
