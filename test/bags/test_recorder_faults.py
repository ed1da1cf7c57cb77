"""The recorder under faults (issue 15 item 3): a full disk, kill -9, a bag cut at its tail.

- a full disk stops the writer cleanly: the bag keeps every chunk written before, reads back,
  and the error says what was kept and what was lost (a simulated ENOSPC everywhere; a real
  small tmpfs as root);
- ``bag record`` on a full tmpfs exits 1 with one clear ``error:`` line and no traceback, and
  the player feeding it is not disturbed (root);
- ``bag record`` killed -9 over DDS: its bag reads back with at most the writer's flush period
  (1 s) lost before the kill;
- a bag cut at its tail plays (``bag play``) up to the cut.
"""
from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from prehensile_push.bags import (BagWriteError, BagWriter, QosProfile, bag_info,
                                  read_messages, typestore)
from prehensile_push.launching.recorder_faults import small_tmpfs, tmpfs_unavailable

from bag_runs import random_domain

CLI = [sys.executable, "-m", "prehensile_push.cli"]
FLOAT64 = "std_msgs/msg/Float64"


def _cdr(value: float) -> bytes:
    ts = typestore()
    return bytes(ts.serialize_cdr(ts.types[FLOAT64](data=value), FLOAT64))


def _values(bag) -> list[float]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return [typestore().deserialize_cdr(m.cdr, m.type_name).data
                for m in read_messages(bag, on_truncated="ignore")]


class _FullAfter:
    """A raw file that takes ``room`` bytes, then fails as a full disk does (part, then ENOSPC)."""

    def __init__(self, raw, room: int) -> None:
        self.raw, self.room = raw, room

    def write(self, data) -> int:
        if self.room <= 0:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        part = bytes(data[:self.room])
        self.room -= len(part)
        return self.raw.write(part)

    def __getattr__(self, name):
        return getattr(self.raw, name)


def _fill(writer: BagWriter, limit: int = 100_000) -> tuple[int, BagWriteError]:
    """Write Float64 0, 1, 2, ... every 1 ms of log time until the writer fails.

    Returns how many it took (the last one, whose chunk failed, included) and the error.
    """
    for i in range(limit):
        try:
            writer.write("/x", _cdr(float(i)), log_time_ns=1_000_000_000 + i * 1_000_000)
        except BagWriteError as exc:
            return i + 1, exc
    raise AssertionError("the disk never filled")


def test_full_disk_stops_the_writer_and_keeps_what_was_written(tmp_path):
    errors = []
    w = BagWriter(tmp_path / "full", flush_period_s=None, chunk_size=4096, reserve_bytes=0,
                  on_error=errors.append)
    w.add_topic("/x", FLOAT64, QosProfile())
    w._file = _FullAfter(w._file, room=30_000)  # about 7 chunks fit, the 8th is cut
    written, error = _fill(w)
    assert error.errno == errno.ENOSPC and errors == [error]  # reported once
    text = str(error)
    assert "No space left on device" in text and "(readable)" in text
    kept = w.message_count
    assert 0 < kept < written and f"keeps the {kept} message(s)" in text
    assert f"the last {written - kept} message(s) received" in text
    with pytest.raises(BagWriteError):  # and stays stopped
        w.write("/x", _cdr(-1.0), log_time_ns=5)
    w.close()  # the summary does not fit either: the file is cut back to its last chunk
    info = bag_info(w.bag_dir)
    assert info.truncated and info.message_count == kept
    assert _values(w.bag_dir) == [float(i) for i in range(kept)]
    assert (w.bag_dir / "metadata.yaml").is_file()
    assert not (w.bag_dir / "metadata.yaml.tmp").exists()


@pytest.mark.parametrize("reserve_bytes", [64 * 1024, 0])
def test_a_small_tmpfs_fills_and_the_bag_reads_back(tmp_path, reserve_bytes):
    """On a real 512 KiB tmpfs: with the reserve the bag ends complete; without, cut back."""
    if tmpfs_unavailable():
        pytest.skip(tmpfs_unavailable())
    with small_tmpfs(tmp_path / "disk", 512 * 1024) as disk:
        errors = []
        w = BagWriter(disk / "bag", flush_period_s=None, chunk_size=16 * 1024,
                      reserve_bytes=reserve_bytes, on_error=errors.append)
        w.add_topic("/x", FLOAT64, QosProfile())
        written, error = _fill(w)
        w.close()
        kept = w.message_count
        assert error.errno == errno.ENOSPC and len(errors) == 1
        assert 0 < kept < written
        info = bag_info(disk / "bag")
        assert info.message_count == kept
        if reserve_bytes:
            assert not info.truncated, info.truncation_note  # footer and summary fitted
        assert _values(disk / "bag") == [float(i) for i in range(kept)]


# -- over DDS -------------------------------------------------------------------------------
@pytest.fixture
def dds_env():
    env = dict(os.environ, ROS_DOMAIN_ID=str(random_domain()), PYTHONUNBUFFERED="1",
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("CYCLONEDDS_URI", None)
    env.pop("PREHENSILE_PUSH_BACKEND", None)
    return env


def _start(env, log: Path, *argv) -> subprocess.Popen:
    return subprocess.Popen([*CLI, *argv], env=env, stdout=open(log, "w"),
                            stderr=subprocess.STDOUT)


def _wait_for(proc, log: Path, text: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while text not in log.read_text():
        assert proc.poll() is None, log.read_text()
        assert time.monotonic() < deadline, f"never said {text!r}:\n{log.read_text()}"
        time.sleep(0.05)


def test_bag_record_on_a_full_disk_stops_with_a_clear_message(tmp_path, dds_env, rosbags_bag):
    if tmpfs_unavailable():
        pytest.skip(tmpfs_unavailable())
    # 448 KiB, 256 of them the reserve: about 3 s of the 1 kHz /clock and the wrench
    with small_tmpfs(tmp_path / "disk", 448 * 1024) as disk:
        log = tmp_path / "recorder.log"
        recorder = _start(dds_env, log, "bag", "record", "/clock", "/wrist_ft/wrench", "-o",
                          str(disk / "rec"))
        try:
            _wait_for(recorder, log, "recording 2 topic(s)")
            play = subprocess.run([*CLI, "bag", "play", str(rosbags_bag[0]), "--delay", "1.0"],
                                  env=dds_env, capture_output=True, text=True, timeout=120)
            code = recorder.wait(timeout=30)  # it stopped by itself, mid-play
        finally:
            if recorder.poll() is None:
                recorder.kill()
        out = log.read_text()
        assert play.returncode == 0 and "Traceback" not in play.stderr, play.stderr
        assert code == 1, out
        assert "Traceback" not in out and "Exception in thread" not in out, out
        (line,) = [x for x in out.splitlines() if x.startswith("error: ")]
        assert "recording stopped" in line and "No space left on device" in line, line
        info = bag_info(disk / "rec")
        assert info.message_count > 500 and not info.truncated, str(info)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # complete: no truncation warning
            assert sum(1 for _ in read_messages(disk / "rec")) == info.message_count


def test_killed_recorder_over_dds_loses_at_most_its_flush_period(tmp_path, dds_env,
                                                                 rosbags_bag):
    out = tmp_path / "rec"
    log = tmp_path / "recorder.log"
    recorder = _start(dds_env, log, "bag", "record", "/clock", "/wrist_ft/wrench", "-o",
                      str(out))
    player = None
    try:
        _wait_for(recorder, log, "recording 2 topic(s)")
        player = subprocess.Popen([*CLI, "bag", "play", str(rosbags_bag[0]), "--delay", "1.0"],
                                  env=dds_env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while _on_disk(out) < 2000:  # about a second of the 2 kHz stream is in the bag
            assert time.monotonic() < deadline and player.poll() is None, log.read_text()
            time.sleep(0.1)
        time.sleep(0.6)  # into the next flush period
        killed_ns = time.time_ns()
        os.kill(recorder.pid, signal.SIGKILL)
        recorder.wait()
        assert player.wait(timeout=60) == 0, player.stderr.read()
    finally:
        for proc in (recorder, player):
            if proc is not None and proc.poll() is None:
                proc.kill()
    info = bag_info(out)
    assert info.message_count > 1000, str(info)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        last_ns = max(m.log_time_ns for m in read_messages(out))  # it reads, to the cut
    lost_s = (killed_ns - last_ns) * 1e-9
    print(f"killed recorder: {info.message_count} messages kept, {lost_s:.3f} s lost "
          f"(load {os.getloadavg()[0]:.1f})")
    # the promise: at most the 1 s flush period (wall) before the kill; a loaded machine may
    # start the flusher late by a scheduling slice, so 0.5 s of slack
    assert 0.0 <= lost_s <= 1.5


def _on_disk(bag: Path) -> int:
    try:
        return bag_info(bag).message_count
    except Exception:  # not made yet, or a record half written right now
        return 0


def test_a_bag_cut_at_its_tail_plays_up_to_the_cut(tmp_path, dds_env, short_run):
    from mcap.reader import make_reader
    full = next(short_run[0].glob("*.mcap"))
    with open(full, "rb") as f:
        chunks = sorted(make_reader(f).get_summary().chunk_indexes,
                        key=lambda c: c.chunk_start_offset)
    middle = chunks[(len(chunks) - 1) // 2]  # (the last chunk may hold a few /clock samples only)
    cut = tmp_path / "cut" / "cut_0.mcap"
    cut.parent.mkdir()
    cut.write_bytes(full.read_bytes()[:middle.chunk_start_offset + middle.chunk_length // 2])
    topics = ["/task/status", "/object/state"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        before_cut = [m for m in read_messages(cut, topics=topics)]
    assert 0 < len(before_cut) < sum(1 for _ in read_messages(full, topics=topics))
    log = tmp_path / "recorder.log"
    out = tmp_path / "played"
    recorder = _start(dds_env, log, "bag", "record", *topics, "-o", str(out))
    try:
        _wait_for(recorder, log, "recording 2 topic(s)")
        play = subprocess.run([*CLI, "bag", "play", str(cut), "--topics", *topics, "--rate",
                               "4", "--delay", "1.0"], env=dds_env, capture_output=True,
                              text=True, timeout=120)
        time.sleep(0.5)
        recorder.send_signal(signal.SIGINT)
        assert recorder.wait(timeout=30) == 0, log.read_text()
    finally:
        if recorder.poll() is None:
            recorder.kill()
    assert play.returncode == 0, play.stderr
    assert "file is truncated" in play.stderr and "before the cut" in play.stderr
    assert f"played {len(before_cut)} message(s)" in play.stderr, play.stderr
    # (DDS pads a sample to 4 bytes: compare without the trailing padding)
    got = [m.cdr.rstrip(b"\x00") for m in read_messages(out)]
    # nothing from after the cut; (the recorder subscribes best effort, as rosbag2 does for
    # volatile topics, so a loaded machine may drop a few)
    assert set(got) <= {m.cdr.rstrip(b"\x00") for m in before_cut}
    assert len(got) >= 0.9 * len(before_cut), (len(got), len(before_cut))
