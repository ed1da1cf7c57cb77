"""BagWriter: rosbag2-compatible MCAP bags (one ``<bag>_0.mcap`` plus ``metadata.yaml``).

Layout, as rosbag2's MCAP storage plugin writes it: Header (profile ``ros2``); Schema and
Channel records (schema ``pkg/msg/Type``, encoding ``ros2msg``; channel encoding ``cdr``,
metadata ``offered_qos_profiles`` + ``topic_type_hash``); uncompressed Chunks of Messages, each
followed by its MessageIndex records; the ``rosbag2`` Metadata record; DataEnd; a summary with
Schemas, Channels, Statistics, ChunkIndexes, MetadataIndex and SummaryOffsets; Footer.

Durability: a chunk is closed and flushed to the OS when it reaches ``chunk_size`` bytes and,
from a background thread, at least every ``flush_period_s`` seconds of wall time, so a
recorder killed mid-run leaves a file readable up to its last chunk (the reader reports it
as truncated).  ``metadata.yaml`` is written at open, refreshed with the flushes (at most once
per period) and rewritten at close.  All methods are thread-safe.
"""
from __future__ import annotations

import os
import threading
import time
import zlib
from pathlib import Path

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Message,
                          MessageIndex, Metadata, MetadataIndex, Schema, Statistics,
                          SummaryOffset)

from . import metadata as md
from .qos import QosProfile, dump_qos_yaml
from .schema import message_definition, type_hash

MAGIC = b"\x89MCAP0\r\n"
LIBRARY = "prehensile_push bags (rosbag2_storage_mcap layout, rosbag2 jazzy)"
#: mcap C++ McapWriterOptions::chunkSize default, which rosbag2 keeps: 768 KiB.
DEFAULT_CHUNK_SIZE = 768 * 1024


class BagWriter:
    """Write CDR messages into a new rosbag2 MCAP bag directory.

    >>> with BagWriter(Path("run1")) as w:
    ...     w.add_topic("/ft", "geometry_msgs/msg/WrenchStamped", QosProfile())
    ...     w.write("/ft", cdr_bytes, log_time_ns=t_ns)

    :param bag_dir: directory to create (must not exist, or be empty); the file inside is
        ``<bag_dir.name>_0.mcap`` as rosbag2 names it.
    :param flush_period_s: wall-time bound (s) on how long a written message may stay
        buffered in memory; ``None`` or 0 disables the background flusher (size-only chunks).
    :param chunk_size: uncompressed chunk size (bytes) at which a chunk is closed.
    """

    def __init__(self, bag_dir: Path, *, flush_period_s: float | None = 1.0,
                 chunk_size: int = DEFAULT_CHUNK_SIZE) -> None:
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
            raise FileExistsError(f"bag output {self.bag_dir} already exists and is not empty")
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.path = self.bag_dir / f"{self.bag_dir.name}_0.mcap"
        self._chunk_size = chunk_size
        self._period = flush_period_s or 0.0
        self._lock = threading.RLock()
        self._file = open(self.path, "xb")
        self._out = RecordBuilder()             # records for the data section, pending write
        self._summary = md.BagSummary(self.path.name)
        self._topics: dict[str, tuple[int, md.TopicRecord]] = {}   # topic -> (channel id, rec)
        self._schemas: dict[str, Schema] = {}   # type name -> schema
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._seq: dict[int, int] = {}
        self._new_chunk()
        self._closed = False
        self._last_meta = 0.0
        Header(profile="ros2", library=LIBRARY).write(self._out)
        self._file.write(MAGIC + self._out.end())
        self._file.flush()
        self._write_metadata_yaml()
        self._stop = threading.Event()
        self._flusher = None
        if self._period > 0:
            self._flusher = threading.Thread(target=self._flush_loop, daemon=True,
                                             name=f"bag-flush-{self.bag_dir.name}")
            self._flusher.start()

    # -- public API ---------------------------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos: QosProfile | list[QosProfile]) -> None:
        """Declare ``topic`` of ``type_name`` ('pkg/msg/Type') with its offered QoS profile(s).

        Adding a known topic again with the same type is a no-op; a different type raises.
        """
        profiles = [qos] if isinstance(qos, QosProfile) else list(qos)
        with self._lock:
            self._check_open()
            if topic in self._topics:
                known = self._topics[topic][1].type_name
                if known != type_name:
                    raise ValueError(f"topic {topic} already added with type {known}")
                return
            rec = md.TopicRecord(topic, type_name, profiles, type_hash(type_name))
            schema = self._schemas.get(type_name)
            if schema is None:
                schema = Schema(id=len(self._schemas) + 1, name=type_name, encoding="ros2msg",
                                data=message_definition(type_name).encode())
                self._schemas[type_name] = schema
                schema.write(self._out)
            channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding="cdr",
                              schema_id=schema.id,
                              metadata={"offered_qos_profiles": dump_qos_yaml(profiles),
                                        "topic_type_hash": rec.type_hash})
            self._channels.append(channel)
            channel.write(self._out)
            self._file.write(self._out.end())   # outside chunks: readable before any message
            self._topics[topic] = (channel.id, rec)
            self._summary.topics.append(rec)
            self._seq[channel.id] = 0

    def write(self, topic: str, cdr: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Append one message, its CDR bytes (with the 4-byte encapsulation header) as received.

        :param log_time_ns: receive time, ns since the epoch of the message clock (sim time in
            simulation); rosbag2 orders playback by it.
        :param publish_time_ns: send time in ns; defaults to ``log_time_ns``.
        """
        if log_time_ns < 0:
            raise ValueError(f"log_time_ns must be >= 0, got {log_time_ns}")
        with self._lock:
            self._check_open()
            try:
                cid, rec = self._topics[topic]
            except KeyError:
                raise KeyError(f"topic {topic} was not added (call add_topic first)") from None
            self._seq[cid] += 1
            msg = Message(channel_id=cid, sequence=self._seq[cid], log_time=log_time_ns,
                          publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
                          data=bytes(cdr))
            self._index.setdefault(cid, []).append((log_time_ns, self._chunk.count))
            msg.write(self._chunk)
            self._chunk_start = min(self._chunk_start, log_time_ns)
            self._chunk_end = max(self._chunk_end, log_time_ns)
            rec.count += 1
            s = self._summary
            s.start_ns = log_time_ns if s.start_ns is None else min(s.start_ns, log_time_ns)
            s.end_ns = log_time_ns if s.end_ns is None else max(s.end_ns, log_time_ns)
            if self._chunk.count >= self._chunk_size:
                self._flush_chunk()

    def flush(self) -> None:
        """Close the pending chunk (if any) and hand it to the OS now."""
        with self._lock:
            if not self._closed:
                self._flush_chunk()

    def close(self) -> None:
        """Write the last chunk, the rosbag2 metadata record, the summary and metadata.yaml."""
        with self._lock:
            if self._closed:
                return
            self._stop.set()
            self._flush_chunk()
            self._finish()
            self._closed = True
        if self._flusher is not None and self._flusher is not threading.current_thread():
            self._flusher.join(timeout=5.0)

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._summary.message_count

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- internals ----------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"bag {self.bag_dir} is closed")

    def _new_chunk(self) -> None:
        self._chunk = RecordBuilder()
        self._index: dict[int, list[tuple[int, int]]] = {}
        self._chunk_start, self._chunk_end = 2**64 - 1, 0

    def _flush_loop(self) -> None:
        while not self._stop.wait(self._period):
            self.flush()

    def _flush_chunk(self) -> None:
        if self._index:
            data = self._chunk.end()
            chunk = Chunk(compression="", data=data, message_start_time=self._chunk_start,
                          message_end_time=self._chunk_end, uncompressed_crc=zlib.crc32(data),
                          uncompressed_size=len(data))
            start = self._file.tell()
            chunk.write(self._out)
            chunk_len = self._out.count
            offsets = {}
            for cid, records in self._index.items():
                offsets[cid] = start + self._out.count
                MessageIndex(channel_id=cid, records=records).write(self._out)
            index_len = self._out.count - chunk_len
            self._file.write(self._out.end())
            self._chunk_indexes.append(ChunkIndex(
                message_start_time=self._chunk_start, message_end_time=self._chunk_end,
                chunk_start_offset=start, chunk_length=chunk_len, message_index_offsets=offsets,
                message_index_length=index_len, compression="", compressed_size=len(data),
                uncompressed_size=len(data)))
            self._new_chunk()
        self._file.flush()
        if time.monotonic() - self._last_meta >= self._period:
            self._write_metadata_yaml()

    def _finish(self) -> None:
        f, out = self._file, self._out
        bag_meta = md.bag_metadata(self._summary)
        meta = Metadata(name="rosbag2", metadata={"serialized_metadata": md.dump(bag_meta),
                                                  "ROS_DISTRO": md.ROS_DISTRO})
        meta_start = f.tell()
        meta.write(out)
        self._metadata_indexes.append(MetadataIndex(offset=meta_start, length=out.count,
                                                    name="rosbag2"))
        DataEnd(data_section_crc=0).write(out)
        f.write(out.end())

        summary_start = f.tell()
        offsets: list[SummaryOffset] = []

        def group(opcode: int, records) -> None:
            begin = out.count
            for r in records:
                r.write(out)
            if out.count > begin:
                offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start
                                             + begin, group_length=out.count - begin))

        s = self._summary
        stats = Statistics(
            message_count=s.message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=s.start_ns or 0, message_end_time=s.end_ns or 0,
            channel_message_counts={cid: rec.count for cid, rec in self._topics.values()})
        group(Opcode.SCHEMA, self._schemas.values())
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [stats])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + out.count
        for o in offsets:
            o.write(out)
        summary = out.end()
        crc = zlib.crc32(summary + bytes([Opcode.FOOTER]) + (20).to_bytes(8, "little")
                         + summary_start.to_bytes(8, "little")
                         + summary_offset_start.to_bytes(8, "little"))
        Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
               summary_crc=crc).write(out)
        f.write(summary + out.end() + MAGIC)
        f.flush()
        os.fsync(f.fileno())
        f.close()
        self._write_metadata_yaml()

    def _write_metadata_yaml(self) -> None:
        """Atomically (re)write metadata.yaml with the counts so far."""
        tmp = self.bag_dir / "metadata.yaml.tmp"
        tmp.write_text(md.metadata_yaml(self._summary), encoding="utf-8")
        tmp.replace(self.bag_dir / "metadata.yaml")
        self._last_meta = time.monotonic()
