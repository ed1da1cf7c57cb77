"""BagWriter: rosbag2-compatible MCAP bags (one ``<bag>_0.mcap`` plus ``metadata.yaml``).

Layout, as rosbag2's MCAP storage plugin writes it: Header (profile ``ros2``); Schema and
Channel records (schema ``pkg/msg/Type``, encoding ``ros2msg``; channel encoding ``cdr``,
metadata ``offered_qos_profiles`` + ``topic_type_hash``); uncompressed Chunks of Messages, each
followed by its MessageIndex records; the ``rosbag2`` Metadata record; DataEnd; a summary with
Schemas, Channels, Statistics, ChunkIndexes, MetadataIndex and SummaryOffsets; Footer.

Durability: a chunk is closed and flushed to the OS when it reaches ``chunk_size`` bytes and,
from a background thread, once its first message is half of ``flush_period_s`` old (wall time;
the thread looks every quarter period), so a message waits at most about three quarters of the
period: a recorder killed mid-run leaves a file readable up to its last chunk (the reader
reports it as truncated) and loses at most ``flush_period_s`` before the kill, with a quarter
period to spare for a loaded machine's scheduling (a fixed 1 s tick lost 1.12 s at load 15-21,
`prehensile-push faults`).  ``metadata.yaml`` is written at open, refreshed with the flushes
(at most once per period) and rewritten at close.  All methods are thread-safe.

A full disk (or any other write error) stops the writer cleanly: a chunk is not started on a
disk with less than ``reserve_bytes`` free beyond it (so the summary still fits and the bag
ends complete), and a write that fails anyway is cut back to the last whole record.  Either
way the bag holds every chunk written before, the pending chunk is reported lost (how many
messages, how many seconds), ``write`` raises :class:`BagWriteError` and ``on_error`` is
called once, from whichever thread hit the error.
"""
from __future__ import annotations

import datetime
import errno
import os
import threading
import time
import zlib
from pathlib import Path
from typing import Callable

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Header, Message, MessageIndex,
                          Metadata, MetadataIndex, Schema, Statistics)

from . import metadata as md
from .qos import QosProfile, dump_qos_yaml
from .schema import message_definition, type_hash
from .summary import summary_section

MAGIC = b"\x89MCAP0\r\n"
LIBRARY = "prehensile_push bags (rosbag2_storage_mcap layout, rosbag2 jazzy)"
#: mcap C++ McapWriterOptions::chunkSize default, which rosbag2 keeps: 768 KiB.
DEFAULT_CHUNK_SIZE = 768 * 1024
#: Free space kept on the bag's disk for the summary written at close (schemas, channels,
#: chunk indexes: tens of kB for the package's contract) and the metadata.yaml refreshes.
DEFAULT_RESERVE_BYTES = 256 * 1024


class BagWriteError(OSError):
    """Writing the bag failed (a full disk, an I/O error): the writer has stopped.

    The message says what is on disk (messages, up to which log time) and what was lost.
    ``errno`` is the cause's (``ENOSPC`` for a full disk).
    """

    def __str__(self) -> str:
        return self.strerror  # the whole message; errno stays an attribute


def _stamp(ns: int) -> str:
    """Return a log time as people read it: wall-clock times as UTC, sim times in seconds."""
    if ns >= 10**18:  # after 2001 on the epoch: a wall clock
        return datetime.datetime.fromtimestamp(ns * 1e-9, datetime.timezone.utc).strftime(
            "%Y-%m-%d %H:%M:%S.%f")[:-3] + " UTC"
    return f"{ns * 1e-9:.3f} s"


class BagWriter:
    """Write CDR messages into a new rosbag2 MCAP bag directory.

    >>> with BagWriter(Path("run1")) as w:
    ...     w.add_topic("/ft", "geometry_msgs/msg/WrenchStamped", QosProfile())
    ...     w.write("/ft", cdr_bytes, log_time_ns=t_ns)

    :param bag_dir: directory to create (must not exist, or be empty); the file inside is
        ``<bag_dir.name>_0.mcap`` as rosbag2 names it.
    :param flush_period_s: wall-time bound (s) on how long a written message may stay
        buffered in memory (see the module doc); ``None`` or 0 disables the background
        flusher (size-only chunks).
    :param chunk_size: uncompressed chunk size (bytes) at which a chunk is closed.
    :param reserve_bytes: free bytes to leave on the bag's file system (see the module doc).
    :param on_error: called once with the :class:`BagWriteError` when writing stops.
    """

    def __init__(self, bag_dir: Path, *, flush_period_s: float | None = 1.0,
                 chunk_size: int = DEFAULT_CHUNK_SIZE,
                 reserve_bytes: int = DEFAULT_RESERVE_BYTES,
                 on_error: "Callable[[BagWriteError], None] | None" = None) -> None:
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
            raise FileExistsError(f"bag output {self.bag_dir} already exists and is not empty")
        self.bag_dir.mkdir(parents=True, exist_ok=True)
        self.path = self.bag_dir / f"{self.bag_dir.name}_0.mcap"
        self._chunk_size = chunk_size
        self._period = flush_period_s or 0.0
        self._lock = threading.RLock()
        self._reserve = reserve_bytes
        self._on_error = on_error
        self.failure: BagWriteError | None = None
        # unbuffered: every record written is in the OS at once, and a failed write leaves
        # no stale buffer behind; each write is a whole chunk or a few records (_emit)
        self._file = open(self.path, "xb", buffering=0)
        self._good_end = 0                      # file size up to the last whole record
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
        self._emit(MAGIC + self._out.end())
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
            if self.failure is not None:
                raise self.failure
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
            try:
                self._emit(self._out.end())     # outside chunks: readable before any message
            except OSError as exc:
                error = self._fail(exc)
                self._report(error)
                raise error from exc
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
        error = None
        with self._lock:
            self._check_open()
            if self.failure is not None:
                raise self.failure
            try:
                cid, rec = self._topics[topic]
            except KeyError:
                raise KeyError(f"topic {topic} was not added (call add_topic first)") from None
            self._seq[cid] += 1
            msg = Message(channel_id=cid, sequence=self._seq[cid], log_time=log_time_ns,
                          publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
                          data=bytes(cdr))
            if not self._index:
                self._pending_since = time.monotonic()  # the flusher's clock for this chunk
            self._index.setdefault(cid, []).append((log_time_ns, self._chunk.count))
            msg.write(self._chunk)
            self._chunk_start = min(self._chunk_start, log_time_ns)
            self._chunk_end = max(self._chunk_end, log_time_ns)
            rec.count += 1
            s = self._summary
            s.start_ns = log_time_ns if s.start_ns is None else min(s.start_ns, log_time_ns)
            s.end_ns = log_time_ns if s.end_ns is None else max(s.end_ns, log_time_ns)
            if self._chunk.count >= self._chunk_size:
                error = self._flush_or_fail()
        if error is not None:
            self._report(error)
            raise error

    def flush(self) -> None:
        """Close the pending chunk (if any) and hand it to the OS now.

        A write error stops the writer (``failure``, ``on_error``) and is not raised here, so
        the background flusher ends quietly; ``write`` raises it.
        """
        with self._lock:
            error = None if self._closed or self.failure else self._flush_or_fail()
        if error is not None:
            self._report(error)

    def close(self) -> None:
        """Write the last chunk, the rosbag2 metadata record, the summary and metadata.yaml."""
        with self._lock:
            if self._closed:
                return
            self._stop.set()
            error = None
            if self.failure is None:
                error = self._flush_or_fail()
            try:
                self._finish()          # after a failure too: the lost chunk made some room
            except OSError:
                self._cut_back()        # the summary did not fit: truncated, still readable
            self._file.close()
            try:
                self._write_metadata_yaml()
            except OSError:
                pass                    # the last refresh's metadata.yaml stays
            self._closed = True
        if error is not None:
            self._report(error)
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
        self._pending_since: float | None = None   # monotonic s of its first message
        self._index: dict[int, list[tuple[int, int]]] = {}
        self._chunk_start, self._chunk_end = 2**64 - 1, 0

    def _flush_loop(self) -> None:
        while not self._stop.wait(self._period / 4):
            since = self._pending_since
            if since is not None and time.monotonic() - since >= self._period / 2:
                self.flush()
            if self.failure is not None:
                return

    def _emit(self, data: bytes) -> None:
        """Write ``data`` whole (a raw file may take part of it), then move the good end."""
        view = memoryview(data)
        while view:
            written = self._file.write(view)
            view = view[written or 0:]
        self._good_end += len(data)

    def _flush_or_fail(self) -> "BagWriteError | None":
        try:
            self._flush_chunk()
        except OSError as exc:
            return self._fail(exc)
        return None

    def _fail(self, exc: OSError) -> BagWriteError:
        """Stop writing: cut the file back to its last whole record; describe what was lost.

        The pending chunk's messages leave the counts, so the summary and metadata.yaml
        written at close describe what is on disk.
        """
        lost = {cid: len(records) for cid, records in self._index.items()}
        span_s = (self._chunk_end - self._chunk_start) * 1e-9 if lost else 0.0
        for cid, rec in self._topics.values():
            rec.count -= lost.get(cid, 0)
        s = self._summary
        s.start_ns = min((c.message_start_time for c in self._chunk_indexes), default=None)
        s.end_ns = max((c.message_end_time for c in self._chunk_indexes), default=None)
        self._cut_back()
        self._stop.set()
        (self.bag_dir / "metadata.yaml.tmp").unlink(missing_ok=True)
        cause = exc.strerror or str(exc)
        up_to = "" if s.end_ns is None else f", log times up to {_stamp(s.end_ns)}"
        self.failure = BagWriteError(
            exc.errno or errno.EIO,
            f"writing bag {self.bag_dir} stopped: {cause}; the bag keeps the "
            f"{s.message_count} message(s) written before{up_to} (readable); the last "
            f"{sum(lost.values())} message(s) received ({span_s:.2f} s) were not written")
        self._new_chunk()
        return self.failure

    def _report(self, error: BagWriteError) -> None:
        if self._on_error is not None:
            callback, self._on_error = self._on_error, None   # once
            callback(error)

    def _cut_back(self) -> None:
        try:
            os.ftruncate(self._file.fileno(), self._good_end)
            os.lseek(self._file.fileno(), self._good_end, os.SEEK_SET)
        except OSError:
            pass  # the file keeps a cut record at its end: the reader stops there

    def _check_room(self, size: int) -> None:
        """Raise ENOSPC when writing ``size`` bytes would leave less than the reserve free."""
        if self._reserve <= 0:
            return
        stats = os.statvfs(self.bag_dir)
        free = stats.f_bavail * stats.f_frsize
        if free < size + self._reserve:
            raise OSError(errno.ENOSPC, f"No space left on device ({free} bytes free, "
                          f"{size} to write and {self._reserve} kept for the bag's summary)")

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
            record = self._out.end()
            self._check_room(len(record))
            self._emit(record)
            self._chunk_indexes.append(ChunkIndex(
                message_start_time=self._chunk_start, message_end_time=self._chunk_end,
                chunk_start_offset=start, chunk_length=chunk_len, message_index_offsets=offsets,
                message_index_length=index_len, compression="", compressed_size=len(data),
                uncompressed_size=len(data)))
            self._new_chunk()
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
        self._emit(out.end())

        s = self._summary
        stats = Statistics(
            message_count=s.message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=s.start_ns or 0, message_end_time=s.end_ns or 0,
            channel_message_counts={cid: rec.count for cid, rec in self._topics.values()})
        self._emit(summary_section(f.tell(), [
            (Opcode.SCHEMA, list(self._schemas.values())), (Opcode.CHANNEL, self._channels),
            (Opcode.STATISTICS, [stats]), (Opcode.CHUNK_INDEX, self._chunk_indexes),
            (Opcode.METADATA_INDEX, self._metadata_indexes)]) + MAGIC)
        os.fsync(f.fileno())

    def _write_metadata_yaml(self) -> None:
        """Atomically (re)write metadata.yaml with the counts so far."""
        tmp = self.bag_dir / "metadata.yaml.tmp"
        try:
            tmp.write_text(md.metadata_yaml(self._summary), encoding="utf-8")
            tmp.replace(self.bag_dir / "metadata.yaml")
        except OSError:
            tmp.unlink(missing_ok=True)     # the previous metadata.yaml stays as it was
            raise
        self._last_meta = time.monotonic()
