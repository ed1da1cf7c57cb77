"""rosbag2 ``metadata.yaml`` (version 9, as written by Jazzy) for a single-file MCAP bag.

Key order follows rosbag2_storage's ``YAML::convert<BagMetadata>::encode``.  The same mapping,
without the top-level ``rosbag2_bagfile_information`` key, is the ``serialized_metadata`` of
the MCAP ``rosbag2`` Metadata record (``MCAPStorage::update_metadata``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from .qos import QosProfile

VERSION = 9
ROS_DISTRO = "jazzy"


@dataclass
class TopicRecord:
    """What the writer knows about one topic."""

    name: str
    type_name: str
    qos: list[QosProfile]
    type_hash: str
    serialization_format: str = "cdr"
    count: int = 0


@dataclass
class BagSummary:
    """Totals for ``metadata.yaml``; times in ns since the epoch of the message clock."""

    file_name: str
    topics: list[TopicRecord] = field(default_factory=list)
    start_ns: int | None = None
    end_ns: int | None = None

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self.topics)

    @property
    def duration_ns(self) -> int:
        return 0 if self.start_ns is None else self.end_ns - self.start_ns


def bag_metadata(s: BagSummary) -> dict:
    """Return the BagMetadata mapping (the content under ``rosbag2_bagfile_information``)."""
    start = s.start_ns or 0
    return {
        "version": VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": s.duration_ns},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": s.message_count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.type_name,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": [q.to_dict() for q in t.qos],
                    "type_description_hash": t.type_hash,
                },
                "message_count": t.count,
            }
            for t in s.topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [s.file_name],
        "files": [{
            "path": s.file_name,
            "starting_time": {"nanoseconds_since_epoch": start},
            "duration": {"nanoseconds": s.duration_ns},
            "message_count": s.message_count,
        }],
        "custom_data": None,
        "ros_distro": ROS_DISTRO,
    }


def dump(mapping: dict) -> str:
    """YAML text in block style, keys in insertion order."""
    return yaml.safe_dump(mapping, sort_keys=False, default_flow_style=False)


def metadata_yaml(s: BagSummary) -> str:
    """Full ``metadata.yaml`` text."""
    return dump({"rosbag2_bagfile_information": bag_metadata(s)})
