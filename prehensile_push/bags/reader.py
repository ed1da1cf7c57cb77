"""Read rosbag2 MCAP bags (ours, ``ros2 bag record``'s, rosbags'), tolerating truncation.

A complete file (Footer + summary) is read through its index, messages in log-time order.
A file without a usable summary -- typically a recorder killed mid-run -- is scanned linearly:
every complete record is used, the scan stops at the first incomplete one, and the bag is
reported as truncated (messages then come in file order).  ``metadata.yaml`` is never
required; everything is taken from the MCAP file itself.
"""
from __future__ import annotations

import io
import warnings
import zlib
from pathlib import Path
from typing import Iterable, Iterator

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

from .bag_types import (  # noqa: F401  (re-exported: the reader's API)
    BagError, BagInfo, BagMessage, BagTruncatedError, BagTruncatedWarning, TopicInfo,
)
from .qos import parse_qos_yaml
from .summary import summary_crc_problem

MAGIC = b"\x89MCAP0\r\n"
_FOOTER_LEN = 1 + 8 + 20          # opcode, length, Footer body


def resolve_mcap(path: str | Path) -> Path:
    """Return the .mcap file of a bag given as its directory or as the file itself."""
    p = Path(path)
    if not p.exists():
        raise BagError(f"{p}: no such bag (file or directory not found)")
    if p.is_file():
        return p
    files = []
    meta = p / "metadata.yaml"
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text()) or {}
            rel = info.get("rosbag2_bagfile_information", {}).get("relative_file_paths", [])
            files = [p / Path(r).name for r in rel if (p / Path(r).name).is_file()]
        except (yaml.YAMLError, AttributeError):
            files = []
    files = files or sorted(p.glob("*.mcap"))
    if not files:
        raise BagError(f"{p}: no .mcap file in bag directory")
    if len(files) > 1:
        raise BagError(f"{p}: split bags ({len(files)} .mcap files) are not supported")
    return files[0]


# -- low-level access ---------------------------------------------------------------------------
class _Bag:
    """An opened MCAP file: header checked, summary (if any) loaded, channels known."""

    def __init__(self, path: str | Path) -> None:
        self.path = resolve_mcap(path)
        self.size = self.path.stat().st_size
        if self.size == 0:
            raise BagError(f"{self.path}: file is empty (0 bytes), not an MCAP bag")
        self.file = open(self.path, "rb")
        head = self.file.read(len(MAGIC))
        if head != MAGIC:
            self.file.close()
            raise BagError(f"{self.path}: not an MCAP file (bad magic bytes {head[:8]!r})")
        self.header: Header | None = None
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.metadata: list[Metadata] = []
        self.truncated, self.note = False, ""
        self.summary = self._read_summary()

    def close(self) -> None:
        self.file.close()

    def _read_summary(self):
        """Return the summary if the file ends in a valid Footer + magic and has one, else None."""
        if self.size < len(MAGIC) * 2 + _FOOTER_LEN:
            self.truncated, self.note = True, "no footer (file shorter than an empty MCAP)"
            return None
        self.file.seek(-(len(MAGIC) + _FOOTER_LEN), io.SEEK_END)
        tail = self.file.read()
        if tail[-len(MAGIC):] != MAGIC or tail[0] != Opcode.FOOTER:
            self.truncated, self.note = True, "no footer; the recording was probably interrupted"
            return None
        try:
            self.file.seek(0)
            reader = SeekingReader(self.file, validate_crcs=True)
            summary = reader.get_summary()
        except Exception as exc:  # mcap, struct, ...: a damaged summary (fuzzing)
            self.truncated, self.note = True, f"unreadable summary ({type(exc).__name__}: {exc})"
            return None
        if summary is not None:
            problem = summary_crc_problem(self.file, self.size, tail)
            if problem is not None:  # damaged summary: the data section is scanned instead
                self.truncated, self.note = True, problem
                return None
        try:
            self.header = reader.get_header()
        except Exception:
            # A damaged Header record (it only names the library) must not throw away an intact,
            # CRC-checked summary: a scan would trust the data section's Channel records, which
            # MCAP does not checksum (fuzzing found a topic name changed that way).
            self.header = None
        if summary is None or summary.statistics is None:
            return None                      # valid file written without a summary: scan it
        self.schemas, self.channels = dict(summary.schemas), dict(summary.channels)
        try:
            self.metadata = [m for m in reader.iter_metadata()]
        except Exception:  # damaged metadata records: the messages are still readable
            self.metadata = []
        return summary

    def scan(self) -> Iterator[Message]:
        """All Messages in file order, stopping (and marking truncation) at a cut."""
        f = self.file
        f.seek(len(MAGIC))
        while True:
            pos = f.tell()
            prefix = f.read(9)
            if len(prefix) < 9:
                if not self.truncated:
                    self.truncated, self.note = True, f"ends at byte {pos} without a footer"
                return
            opcode, length = prefix[0], int.from_bytes(prefix[1:], "little")
            body = f.read(length) if length <= self.size else b""
            if len(body) < length:
                self.truncated = True
                self.note = (f"last record (opcode 0x{opcode:02x} at byte {pos}) is cut off "
                             f"after {len(body)} of {length} bytes; messages before it were read")
                return
            stream = ReadDataStream(io.BytesIO(body))
            try:
                if opcode == Opcode.FOOTER:
                    return
                if opcode == Opcode.HEADER:
                    self.header = Header.read(stream)
                elif opcode == Opcode.SCHEMA:
                    self._add(Schema.read(stream))
                elif opcode == Opcode.CHANNEL:
                    self._add(Channel.read(stream))
                elif opcode == Opcode.METADATA:
                    self.metadata.append(Metadata.read(stream))
                elif opcode == Opcode.MESSAGE:
                    yield Message.read(stream, length)
                elif opcode == Opcode.CHUNK:
                    chunk = Chunk.read(stream)
                    if chunk.uncompressed_crc and not chunk.compression and \
                            zlib.crc32(chunk.data) != chunk.uncompressed_crc:
                        self.truncated, self.note = True, f"chunk at byte {pos} fails its CRC"
                        return
                    for rec in breakup_chunk(chunk):
                        if isinstance(rec, Message):
                            yield rec
                        else:
                            self._add(rec)
            except Exception as exc:  # mcap, struct, zlib, lz4, zstd: each its own on bad bytes
                self.truncated = True
                self.note = f"corrupt record at byte {pos} ({type(exc).__name__}: {exc})"
                return

    def _add(self, rec) -> None:
        if isinstance(rec, Schema):
            self.schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            self.channels[rec.id] = rec

    def type_name(self, channel_id: int) -> str:
        ch = self.channels[channel_id]
        schema = self.schemas.get(ch.schema_id)
        return schema.name if schema else ""

    def messages(self, topics: Iterable[str] | None) -> Iterator[BagMessage]:
        wanted = None if topics is None else set(topics)
        source = self._indexed(wanted) if self.summary is not None else self.scan()
        for m in source:
            ch = self.channels.get(m.channel_id)
            if ch is None:  # a damaged record: stop here and say so, as for any other damage
                self.truncated = True
                self.note = (f"message on unknown channel id {m.channel_id} (damaged file); "
                             "messages before it were read")
                return
            if wanted is not None and ch.topic not in wanted:
                continue
            yield BagMessage(ch.topic, self.type_name(ch.id), m.data, m.log_time, m.publish_time)

    def _indexed(self, wanted: set[str] | None) -> Iterator[Message]:
        """All Messages through the index in log-time order, stopping (and saying so) at damage.

        The chunks' CRCs are checked: without that a flipped byte inside a chunk came out as a
        silently changed message (found by test/bags/test_fuzz_bags.py).
        """
        self.file.seek(0)
        reader = SeekingReader(self.file, validate_crcs=True)
        records = reader.iter_messages(topics=wanted, log_time_order=True)
        while True:
            try:
                _schema, _channel, message = next(records)
            except StopIteration:
                return
            except Exception as exc:  # mcap, struct, zlib, lz4, zstd: each its own on bad bytes
                self.truncated = True
                self.note = (f"damaged indexed data ({type(exc).__name__}: {exc}); messages "
                             "before it in log-time order were read")
                return
            yield message

    def rosbag2_metadata(self) -> dict:
        """Return the BagMetadata mapping of the ``rosbag2`` Metadata record ({} if absent)."""
        for m in self.metadata:
            if m.name == "rosbag2" and m.metadata.get("serialized_metadata"):
                try:
                    inner = yaml.safe_load(m.metadata["serialized_metadata"])
                except yaml.YAMLError:
                    continue
                if isinstance(inner, dict):
                    return inner
        return {}

    def ros_distro(self) -> str:
        for m in self.metadata:
            if m.name == "rosbag2" and m.metadata.get("ROS_DISTRO"):
                return m.metadata["ROS_DISTRO"]
        return str(self.rosbag2_metadata().get("ros_distro", ""))


def _fill_from_metadata_record(topics: list[TopicInfo], meta: dict) -> None:
    """Take QoS / type hash from the rosbag2 record where channel metadata lacks them.

    rosbags' writer, for one, leaves the channel's QoS empty and omits the hash.
    """
    by_name = {}
    for t in meta.get("topics_with_message_count") or []:
        tm = t.get("topic_metadata", {}) if isinstance(t, dict) else {}
        by_name[tm.get("name")] = tm
    for t in topics:
        tm = by_name.get(t.name)
        if not tm:
            continue
        if not t.type_hash:
            t.type_hash = str(tm.get("type_description_hash") or "")
        if not t.qos:
            try:
                t.qos = parse_qos_yaml(tm.get("offered_qos_profiles"))
            except (yaml.YAMLError, ValueError, KeyError, TypeError):
                pass


def _topic(bag: _Bag, ch: Channel, count: int) -> TopicInfo:
    try:
        qos = parse_qos_yaml(ch.metadata.get("offered_qos_profiles", ""))
    except (yaml.YAMLError, ValueError, KeyError, TypeError):
        qos = []
    return TopicInfo(ch.topic, bag.type_name(ch.id), count, ch.message_encoding, qos,
                     ch.metadata.get("topic_type_hash", ""))


# -- public API ---------------------------------------------------------------------------------
def bag_info(path: str | Path) -> BagInfo:
    """Summarise a bag (directory or .mcap file); scans the file if it has no summary.

    :raises BagError: missing, empty or non-MCAP file.
    """
    bag = _Bag(path)
    try:
        counts: dict[int, int] = {}
        if bag.summary is not None:
            st = bag.summary.statistics
            counts = dict(st.channel_message_counts)
            start, end, total = st.message_start_time, st.message_end_time, st.message_count
        else:
            start, end, total = None, None, 0
            for m in bag.scan():
                counts[m.channel_id] = counts.get(m.channel_id, 0) + 1
                total += 1
                start = m.log_time if start is None else min(start, m.log_time)
                end = m.log_time if end is None else max(end, m.log_time)
        topics = [_topic(bag, ch, counts.get(cid, 0)) for cid, ch in sorted(bag.channels.items())]
        _fill_from_metadata_record(topics, bag.rosbag2_metadata())
        return BagInfo(bag.path, bag.size, topics, total, start or 0, end or 0, bag.truncated,
                       bag.note, bag.ros_distro(), bag.header.library if bag.header else "")
    finally:
        bag.close()


def read_messages(path: str | Path, topics: Iterable[str] | None = None, *,
                  on_truncated: str = "warn") -> Iterator[BagMessage]:
    """Yield the messages of a bag (directory or .mcap file), optionally only ``topics``.

    Complete bags come in log-time order; a truncated bag yields everything before the cut in
    file order and then, per ``on_truncated``: ``"warn"`` (a :class:`BagTruncatedWarning`),
    ``"raise"`` (:class:`BagTruncatedError`) or ``"ignore"``.

    :raises BagError: missing, empty or non-MCAP file (on the first ``next()``).
    """
    if on_truncated not in ("warn", "raise", "ignore"):
        raise ValueError(f"on_truncated must be 'warn', 'raise' or 'ignore', not {on_truncated!r}")
    bag = _Bag(path)
    try:
        yield from bag.messages(topics)
        if bag.truncated:
            text = f"{bag.path}: file is truncated ({bag.note})"
            if on_truncated == "raise":
                raise BagTruncatedError(text)
            if on_truncated == "warn":
                warnings.warn(text, BagTruncatedWarning, stacklevel=2)
    finally:
        bag.close()


def info_or_report(path) -> "BagInfo | None":
    """Return bag_info for the command-line tools.

    On an unreadable bag, print one ``error:`` line to stderr (no traceback) and return None;
    the caller exits with 2.
    """
    import sys
    try:
        return bag_info(path)
    except BagError as exc:
        print(f"error: {exc}", file=sys.stderr)
    except OSError as exc:
        print(f"error: {path}: {exc.strerror or exc}", file=sys.stderr)
    return None
