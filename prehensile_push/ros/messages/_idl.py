"""The two helpers every message module declares its structs with."""
from dataclasses import field


def dds_name(ros_type: str) -> str:
    """Map 'geometry_msgs/msg/Wrench' to 'geometry_msgs.msg.dds_.Wrench_'.

    cyclonedds writes '.' as '::'.
    """
    package, _, name = ros_type.split("/")
    return f"{package}.msg.dds_.{name}_"


def default_field(factory):
    """Return a dataclass field built by ``factory`` (a nested struct or an empty sequence)."""
    return field(default_factory=factory)
