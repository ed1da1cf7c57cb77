"""rosbag2-compatible MCAP bags: writing, reading, info (transport independent).

Files follow rosbag2's MCAP storage plugin (ROS 2 Jazzy) so ``ros2 bag info/play`` and
Foxglove open them.  Times are ns since the epoch of the message clock.
"""
from .cli import info_main
from .qos import DURATION_INFINITE_NS, QosProfile
from .reader import (BagError, BagInfo, BagMessage, BagTruncatedError, BagTruncatedWarning,
                     TopicInfo, bag_info, read_messages, resolve_mcap)
from .schema import message_definition, type_hash, typestore
from .writer import BagWriteError, BagWriter

__all__ = [
    "BagError", "BagInfo", "BagMessage", "BagTruncatedError", "BagTruncatedWarning",
    "BagWriteError", "BagWriter", "DURATION_INFINITE_NS", "QosProfile", "TopicInfo", "bag_info",
    "info_main",
    "message_definition", "read_messages", "resolve_mcap", "type_hash", "typestore",
]
