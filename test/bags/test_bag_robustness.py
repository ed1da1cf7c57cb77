"""Truncated, empty, missing and foreign bags; bags written by rosbags; `bag info` CLI."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from collections import Counter
from pathlib import Path

import pytest
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, \
    QosTime
from rosbags.rosbag2 import StoragePlugin, Writer

from prehensile_push.bags import (BagError, BagTruncatedError, BagTruncatedWarning, BagWriter,
                                  QosProfile, bag_info, info_main, read_messages, typestore)

from bag_samples import TOPICS, sample_stream, write_sample_bag

REPO = Path(__file__).resolve().parents[2]


def _chunk_layout(mcap_file):
    """[(chunk start, chunk end, messages in chunk)] from the complete file's index."""
    with open(mcap_file, "rb") as f:
        summary = make_reader(f).get_summary()
        out = []
        for ci in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            f.seek(ci.chunk_start_offset + 9)
            chunk = Chunk.read(ReadDataStream(f))
            n = sum(isinstance(r, Message) for r in breakup_chunk(chunk))
            out.append((ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length, n))
        return out, summary


def _cut(src: Path, dst: Path, size: int) -> Path:
    dst.write_bytes(src.read_bytes()[:size])
    return dst


def test_truncated_mid_chunk_reads_what_is_there(tmp_path):
    stream = write_sample_bag(tmp_path / "full", chunk_size=2048, flush_period_s=None)
    full = tmp_path / "full" / "full_0.mcap"
    layout, _ = _chunk_layout(full)
    assert len(layout) >= 5
    start, end, _n = layout[3]
    cut = _cut(full, tmp_path / "cut.mcap", (start + end) // 2)      # mid 4th chunk
    k = sum(n for *_x, n in layout[:3])

    info = bag_info(cut)
    assert info.truncated and "cut off" in info.truncation_note
    assert info.message_count == k
    assert "WARNING: file is truncated" in str(info)
    assert sum(t.count for t in info.topics) == k
    assert {t.name for t in info.topics} == set(TOPICS)       # channels precede the data
    assert info.topic("/ft/wrench").qos == [TOPICS["/ft/wrench"][1]]

    with pytest.warns(BagTruncatedWarning, match="truncated"):
        msgs = list(read_messages(cut))
    assert [(m.log_time_ns, m.topic, m.cdr) for m in msgs] == \
        [(ns, t, cdr) for ns, t, _ty, _m, cdr in stream[:k]]
    for m in msgs:                                            # and they decode
        typestore().deserialize_cdr(m.cdr, m.type_name)

    got = []
    with pytest.raises(BagTruncatedError, match="truncated"):
        for m in read_messages(cut, on_truncated="raise"):
            got.append(m)
    assert len(got) == k
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(list(read_messages(cut, on_truncated="ignore"))) == k


def test_truncated_in_summary_keeps_all_messages(tmp_path):
    stream = write_sample_bag(tmp_path / "full", chunk_size=4096, flush_period_s=None)
    full = tmp_path / "full" / "full_0.mcap"
    _layout, _summary = _chunk_layout(full)
    cut = _cut(full, tmp_path / "cut.mcap", full.stat().st_size - 40)    # footer gone
    info = bag_info(cut)
    assert info.truncated and info.message_count == len(stream)
    assert info.ros_distro == "jazzy"          # rosbag2 metadata record is in the data section
    with pytest.warns(BagTruncatedWarning):
        assert len(list(read_messages(cut))) == len(stream)


def test_header_only_file_is_truncated_and_empty(tmp_path):
    write_sample_bag(tmp_path / "full", flush_period_s=None)
    cut = _cut(tmp_path / "full" / "full_0.mcap", tmp_path / "cut.mcap", 40)
    info = bag_info(cut)
    assert info.truncated and info.message_count == 0
    with pytest.warns(BagTruncatedWarning):
        assert list(read_messages(cut)) == []


def test_killed_recorder_leaves_readable_bag(tmp_path):
    """SIGKILL a process writing at 100 Hz: all messages older than one flush period survive."""
    bag = tmp_path / "killed"
    script = textwrap.dedent(f"""
        import sys, time
        sys.path.insert(0, {str(REPO)!r})
        from prehensile_push.bags import BagWriter, QosProfile, typestore
        Float64 = typestore().types["std_msgs/msg/Float64"]
        w = BagWriter(__import__("pathlib").Path({str(bag)!r}), flush_period_s=0.2)
        w.add_topic("/x", "std_msgs/msg/Float64", QosProfile())
        i = 0
        while True:
            cdr = bytes(typestore().serialize_cdr(Float64(data=float(i)), "std_msgs/msg/Float64"))
            w.write("/x", cdr, log_time_ns=1_000_000_000 + i * 10_000_000)
            print(i, flush=True)
            i += 1
            time.sleep(0.01)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 30
        last = -1
        while last < 80 and time.monotonic() < deadline:     # ~0.8 s of data
            last = int(proc.stdout.readline())
        time.sleep(1.0)                                      # 5 flush periods after line 80
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert (bag / "metadata.yaml").is_file()
    info = bag_info(bag)
    assert info.truncated
    assert info.message_count > 80
    with pytest.warns(BagTruncatedWarning):
        values = [typestore().deserialize_cdr(m.cdr, m.type_name).data
                  for m in read_messages(bag)]
    assert values == [float(i) for i in range(len(values))]


def test_flush_period_puts_data_on_disk_without_close(tmp_path):
    w = BagWriter(tmp_path / "open", flush_period_s=0.1)
    try:
        w.add_topic("/s", "std_msgs/msg/String", QosProfile())
        cdr = bytes(typestore().serialize_cdr(typestore().types["std_msgs/msg/String"](data="hi"),
                                              "std_msgs/msg/String"))
        w.write("/s", cdr, log_time_ns=5)
        time.sleep(0.5)
        with pytest.warns(BagTruncatedWarning):
            msgs = list(read_messages(w.path))
        assert [(m.topic, m.cdr, m.log_time_ns) for m in msgs] == [("/s", cdr, 5)]
    finally:
        w.close()
    assert not bag_info(w.bag_dir).truncated


@pytest.mark.parametrize("content, match", [
    (b"", "empty"),
    (b"this is a text file, not a bag\n" * 10, "not an MCAP file"),
    (b"\x89MCA", "not an MCAP file"),
])
def test_bad_files_raise_clear_bag_error(tmp_path, content, match):
    p = tmp_path / "bad.mcap"
    p.write_bytes(content)
    with pytest.raises(BagError, match=match):
        bag_info(p)
    with pytest.raises(BagError, match=match):
        list(read_messages(p))


def test_missing_and_empty_dir(tmp_path):
    with pytest.raises(BagError, match="no such bag"):
        bag_info(tmp_path / "nope")
    (tmp_path / "emptydir").mkdir()
    with pytest.raises(BagError, match="no .mcap file"):
        bag_info(tmp_path / "emptydir")


def test_info_main(tmp_path, capsys):
    write_sample_bag(tmp_path / "ok", flush_period_s=None)
    assert info_main([str(tmp_path / "ok")]) == 0
    out = capsys.readouterr().out
    assert "Topic: /clock | Type: rosgraph_msgs/msg/Clock | Count: 30" in out
    (tmp_path / "junk.mcap").write_text("hello")
    (tmp_path / "empty.mcap").write_bytes(b"")
    for bad in ("junk.mcap", "empty.mcap", "missing"):
        assert info_main([str(tmp_path / bad)]) != 0
        err = capsys.readouterr().err
        assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_reads_bag_written_by_rosbags(tmp_path):
    stream = sample_stream()
    bag = tmp_path / "rb"
    qos = Qos(QosHistory.KEEP_LAST, 7, QosReliability.BEST_EFFORT, QosDurability.VOLATILE,
              QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {t: w.add_connection(t, typ, typestore=typestore(),
                                     offered_qos_profiles=[qos] if t == "/ft/wrench" else [])
                 for t, (typ, *_r) in TOPICS.items()}
        for ns, topic, _typ, _msg, cdr in stream:
            w.write(conns[topic], ns, cdr)
    info = bag_info(bag)
    assert not info.truncated and info.message_count == len(stream)
    for name, (typ, _q, n, _p) in TOPICS.items():
        t = info.topic(name)
        assert (t.type_name, t.count) == (typ, n)
        assert t.type_hash == typestore().hash_rihs01(typ)     # from the rosbag2 record
    assert info.topic("/ft/wrench").qos == [QosProfile("best_effort", "volatile", "keep_last", 7,
                                                       0, 0, "automatic", 0)]
    msgs = list(read_messages(bag))
    assert [(m.log_time_ns, m.topic, m.cdr) for m in msgs] == \
        [(ns, t, cdr) for ns, t, _ty, _m, cdr in stream]
    # also a bare .mcap without metadata.yaml
    (bag / "metadata.yaml").unlink()
    assert Counter(m.topic for m in read_messages(bag)) == {t: v[2] for t, v in TOPICS.items()}


def test_writer_rejects_misuse(tmp_path):
    with BagWriter(tmp_path / "b", flush_period_s=None) as w:
        w.add_topic("/a", "std_msgs/msg/Float64", QosProfile())
        w.add_topic("/a", "std_msgs/msg/Float64", QosProfile())          # idempotent
        with pytest.raises(ValueError, match="already added"):
            w.add_topic("/a", "std_msgs/msg/String", QosProfile())
        with pytest.raises(KeyError, match="not added"):
            w.write("/b", b"\x00\x01\x00\x00", 1)
        with pytest.raises(KeyError, match="unknown message type"):
            w.add_topic("/c", "nope_msgs/msg/Nope", QosProfile())
    with pytest.raises(ValueError, match="closed"):
        w.write("/a", b"", 1)
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / "b")
    with pytest.raises(ValueError, match="reliability"):
        QosProfile("sometimes")
