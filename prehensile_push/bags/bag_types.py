"""What the bag reader returns and raises: messages, topics, the bag's summary, its errors.

``str(BagInfo)`` prints what ``ros2 bag info`` prints for the same file.
"""
from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field
from pathlib import Path

from .qos import QosProfile


class BagError(Exception):
    """A bag cannot be read: missing, empty, not MCAP, or unreadable (message says which)."""


class BagTruncatedWarning(UserWarning):
    """The bag file ends early; only the messages before the cut were read."""


class BagTruncatedError(BagError):
    """Raised by :func:`read_messages` with ``on_truncated='raise'`` after the readable part."""


@dataclass(frozen=True)
class BagMessage:
    """One recorded message; times in ns since the epoch of the message clock."""

    topic: str
    type_name: str
    cdr: bytes
    log_time_ns: int
    publish_time_ns: int


@dataclass
class TopicInfo:
    """One topic of a bag."""

    name: str
    type_name: str
    count: int
    serialization_format: str = "cdr"
    qos: list[QosProfile] = field(default_factory=list)
    type_hash: str = ""


@dataclass
class BagInfo:
    """Summary of a bag; times in ns since the epoch, ``duration_ns = end_ns - start_ns``."""

    path: Path                    # the .mcap file
    size_bytes: int
    topics: list[TopicInfo]
    message_count: int
    start_ns: int
    end_ns: int
    truncated: bool = False
    truncation_note: str = ""
    ros_distro: str = ""
    library: str = ""

    @property
    def duration_ns(self) -> int:
        return self.end_ns - self.start_ns

    def topic(self, name: str) -> TopicInfo:
        return next(t for t in self.topics if t.name == name)

    def __str__(self) -> str:
        def stamp(ns: int) -> str:
            t = dt.datetime.fromtimestamp(ns // 1_000_000_000, dt.timezone.utc)
            return (f"{t:%b %d %Y %H:%M:%S}.{ns % 1_000_000_000:09d} "
                    f"({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})")

        pad = " " * 19
        lines = [
            f"Files:             {self.path.name}",
            f"Bag size:          {_human_size(self.size_bytes)}",
            "Storage id:        mcap",
            f"ROS Distro:        {self.ros_distro or 'unknown'}",
            f"Duration:          {self.duration_ns / 1e9:.9f}s",
            f"Start:             {stamp(self.start_ns)}",
            f"End:               {stamp(self.end_ns)}",
            f"Messages:          {self.message_count}",
        ]
        head = "Topic information: "
        for t in self.topics or [None]:
            if t is None:
                lines.append(head)
                break
            qos = ", ".join(q.short() for q in t.qos) or "unknown"
            lines.append(f"{head}Topic: {t.name} | Type: {t.type_name} | Count: {t.count} | "
                         f"Serialization Format: {t.serialization_format} | QoS: {qos}")
            head = pad
        if self.truncated:
            lines.append(f"WARNING: file is truncated: {self.truncation_note}")
        return "\n".join(lines)


def _human_size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError
