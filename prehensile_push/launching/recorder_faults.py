"""The recorder's rows of `prehensile-push faults`: kill -9 it mid-run, and fill its disk.

The recorder is ``prehensile-push bag record -a`` as its own OS process beside the system (as
``ros2 bag record`` in a launch file), on wall-clock log times (``bag record`` without
``--use-sim-time``: what the writer's 1 s flush period is measured in), in a directory of its
own. It is started without ``-o``, so each start writes a new ``rosbag2_<date-time>`` bag there
(rosbag2's naming): the respawned recorder does not collide with the killed one's bag.

- ``bag_recorder``: killed -9 at the trial's moment and respawned. Measured from the bags read
  back after the run: ``data_lost_s`` is the kill's wall time minus the last message the killed
  recorder's bag holds -- what it had received but never put on disk; the writer's promise
  (bags/writer.py) is at most its flush period, 1 s, plus the batch being written;
  ``resume_s`` the kill to the first message in the respawned recorder's bag.
- ``bag_recorder_disk_full``: the recorder writes on a tmpfs of ``DISK_FULL_BYTES`` mounted for
  the trial (root; without, the trial says why and is not run), which the run fills. It must
  stop by itself with a clear message (an ``error:`` line, no traceback), leave a bag that reads
  back, and disturb nothing else; it is not respawned (the disk is still full).
  ``data_lost_s``: the span of the messages it received and could not write (its own error
  message says how many and how long); ``exit_after_last_s`` the last message in its bag to
  the process's exit (which includes its shutdown).

"The system goes on" is the other columns: the rod held, the goal reached, no node exited.
"""
import os
import re
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

from .fault_probe import FaultTrial

RECORDER = "bag_recorder"
DISK_FULL = "bag_recorder_disk_full"
RECORDER_FAULTS = (RECORDER, DISK_FULL)
#: The tmpfs of the full-disk trial: a few seconds of `bag record -a` on the whole system.
DISK_FULL_BYTES = 4 * 1024 * 1024
_LOST = re.compile(r"the last (\d+) message\(s\) received \(([\d.]+) s\) were not written")


def recorder_process(bag_root: Path) -> tuple[str, tuple[str, ...], str]:
    """Return the recorder as a run's extra process (run.py ``RunOptions.extra_processes``)."""
    return (RECORDER, ("bag", "record", "-a"), str(bag_root))


def tmpfs_unavailable() -> str | None:
    """Return why a tmpfs cannot be mounted here, or None."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        return "mounting a small tmpfs needs root"
    return None


@contextmanager
def small_tmpfs(path: Path, size_bytes: int = DISK_FULL_BYTES):
    """Mount a tmpfs of ``size_bytes`` on ``path`` (made if missing); unmount on the way out."""
    path.mkdir(parents=True, exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_bytes}", "tmpfs", str(path)],
                   check=True, capture_output=True, text=True)
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], capture_output=True)


def _read_back(bag: Path) -> dict:
    """Read a bag back whole; return what it holds (wall-clock ns) and how it ended."""
    import warnings
    from prehensile_push.bags import BagError, bag_info, read_messages
    try:
        info = bag_info(bag)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # truncation is reported in the row
            times = [m.log_time_ns for m in read_messages(bag, on_truncated="ignore")]
    except BagError as exc:
        return {"bag": str(bag), "readable": False, "error": str(exc)}
    return {"bag": str(bag), "readable": len(times) == info.message_count,
            "messages": len(times), "truncated": info.truncated,
            "first_ns": min(times) if times else None, "last_ns": max(times) if times else None}


class RecorderTrial(FaultTrial):
    """A fault trial of the recorder: no probe topics; its measures come from the bags."""

    def __init__(self, victim: str, moment: str, rng, bag_root: Path) -> None:
        super().__init__(victim, moment, rng)
        self.bag_root = bag_root
        self.exited_ns: int | None = None
        self.returncode: int | None = None
        self.log_path: Path | None = None

    def attach(self, context) -> None:
        """Nothing to listen to: the recorder publishes nothing."""

    def tick(self, now_s: float, monitor, processes) -> bool:
        self.monitor = monitor
        self.log_path = processes.commands.get(RECORDER, (None, None, None))[2]
        if self.victim == DISK_FULL:  # nothing is killed: the disk fills by itself
            child = processes.children.get(RECORDER)
            if self.exited_ns is None and child is not None and child.poll() is not None:
                self.exited_ns, self.returncode = time.time_ns(), child.returncode
            return False
        return super().tick(now_s, monitor, processes)

    def measures(self) -> dict:
        bags = [_read_back(b) for b in sorted(self.bag_root.glob("rosbag2_*")) if b.is_dir()]
        log = self.log_path.read_text(errors="replace") if self.log_path else ""
        out = {"killed": self.victim == DISK_FULL or self.kill_ns is not None,
               "phase_at_kill": self.phase_at_kill, "kill_sim_s": self.kill_sim_s,
               "hold_ms": {}, "not_held": [], "safe_hold_ms": None, "resume_s": None,
               "data_lost_s": None, "phases_after_kill": self.status_after, "bags": bags,
               "traceback_in_log": "Traceback" in log}
        first = bags[0] if bags else {}
        if self.victim == DISK_FULL:
            errors = [line for line in log.splitlines() if line.startswith("error:")]
            lost = _LOST.search(log)
            out.update({"phase_at_kill": "disk full", "recorder_exit_code": self.returncode,
                        "recorder_error": errors[-1] if errors else None,
                        "unwritten_messages": int(lost.group(1)) if lost else None,
                        "unwritten_s": float(lost.group(2)) if lost else None})
            out["data_lost_s"] = out["unwritten_s"]
            if first.get("last_ns") and self.exited_ns:
                out["exit_after_last_s"] = round((self.exited_ns - first["last_ns"]) * 1e-9, 3)
            return out
        if self.kill_ns is not None and first.get("last_ns"):
            out["data_lost_s"] = round((self.kill_ns - first["last_ns"]) * 1e-9, 3)
        if self.kill_ns is not None and len(bags) > 1 and bags[1].get("first_ns"):
            out["resume_s"] = round((bags[1]["first_ns"] - self.kill_ns) * 1e-9, 3)
        return out
