"""Cyclone DDS's own warnings on stderr, each kind at most once a second, counted.

Cyclone writes a ``malformed packet received …`` line to the process's stderr for every RTPS
packet it refuses, below our decoders (README "Hostile input"): a peer on the domain made each
node write up to 677 such lines a second (session 24, ``faults --hostile``, malformed:all), a
log flood our guards cannot see and a disk filler for launch's log files. Cyclone's log sink is
a C callback; a Python one (ctypes) would run on Cyclone's receive thread and wait for the GIL
while holding Cyclone's locks, which can deadlock against the executor's calls into Cyclone.
So Cyclone's code is left alone and only where its lines go is changed:

- C's ``stderr`` (the ``FILE *`` a Cyclone domain takes for its log when it is created) becomes
  the write end of a pipe, **non-blocking**, so a Cyclone thread never waits on it: if the
  reader falls behind and the pipe is full, Cyclone's write fails and that line is lost (lines
  of a flood of one kind, which the summary counts only as far as they arrived);
- file descriptor 2 and Python's ``sys.stderr`` stay as they were;
- a daemon thread reads the pipe and passes every line on to fd 2, except Cyclone's repeated
  kinds (:data:`THROTTLED`): the first of each kind in a second goes through, the rest are
  counted and summed up in one line when the second is over.

Must run before the process's first Cyclone domain is created (``dds.configure_network``).
``PREHENSILE_PUSH_CYCLONE_STDERR=raw`` leaves stderr as it is (every line, unthrottled).
"""
import ctypes
import fcntl
import os
import re
import select
import threading
import time

#: Cyclone's per-packet warnings (q_receive.c/ddsi_receive.c), each a kind of its own.
THROTTLED = (re.compile(rb"malformed packet received"),
             re.compile(rb"deserialization .* failed"))
#: A kind's lines go through at most once per this many seconds [s, wall clock].
PERIOD_S = 1.0

_installed: "CycloneStderr | None" = None


class CycloneStderr:
    """The pipe, its reader thread and the counts (module docstring)."""

    def __init__(self, out_fd: int, pipe_read_fd: int) -> None:
        self.out_fd, self.read_fd = out_fd, pipe_read_fd
        self.suppressed: dict[bytes, int] = {}  # kind -> lines held back in this period
        self.total_suppressed = 0
        self._first_s: dict[bytes, float] = {}
        self._thread = threading.Thread(target=self._run, name="cyclone-stderr", daemon=True)
        self._thread.start()

    def _kind(self, line: bytes) -> bytes | None:
        for pattern in THROTTLED:
            if pattern.search(line):
                return pattern.pattern
        return None

    def filter(self, line: bytes, now_s: float) -> bytes:
        """Return what of ``line`` goes out now (b"" when it is held back and counted)."""
        out = b""
        for kind, since in list(self._first_s.items()):
            if now_s - since >= PERIOD_S:
                held = self.suppressed.pop(kind, 0)
                del self._first_s[kind]
                if held:
                    out += (f"[prehensile_push] Cyclone DDS: {held} more lines like "
                            f"'{kind.decode()}' in the last {PERIOD_S:g} s held back (at most "
                            "one a second is shown)\n").encode()
        kind = self._kind(line) if line else None
        if kind is None:
            return out + line
        if kind not in self._first_s:
            self._first_s[kind] = now_s
            return out + line
        self.suppressed[kind] = self.suppressed.get(kind, 0) + 1
        self.total_suppressed += 1
        return out

    def _run(self) -> None:
        pending = b""
        while True:
            # wake at least once a period, so a held-back count is told when a flood stops
            ready, _, _ = select.select([self.read_fd], [], [], PERIOD_S)
            lines = []
            if ready:
                try:
                    chunk = os.read(self.read_fd, 65536)
                except OSError:
                    return
                if not chunk:
                    return
                pending += chunk
                *lines, pending = pending.split(b"\n")
            now = time.monotonic()
            held = self.filter(b"", now)  # a count whose period ended
            out = held + b"".join(self.filter(line + b"\n", now) for line in lines)
            if out:
                try:
                    os.write(self.out_fd, out)
                except OSError:
                    pass  # stderr gone: nothing to tell


def install(environ=None) -> CycloneStderr | None:
    """Throttle Cyclone's repeated warnings on this process's stderr, once (module docstring).

    Returns the installed filter (None where ``PREHENSILE_PUSH_CYCLONE_STDERR=raw``).
    """
    global _installed
    environ = os.environ if environ is None else environ
    if _installed is not None or environ.get("PREHENSILE_PUSH_CYCLONE_STDERR") == "raw":
        return _installed
    read_fd, write_fd = os.pipe()
    fcntl.fcntl(write_fd, fcntl.F_SETFL, fcntl.fcntl(write_fd, fcntl.F_GETFL) | os.O_NONBLOCK)
    libc = ctypes.CDLL(None)
    libc.fdopen.restype = ctypes.c_void_p
    libc.fdopen.argtypes = (ctypes.c_int, ctypes.c_char_p)
    pipe_file = libc.fdopen(write_fd, b"w")
    if not pipe_file:
        os.close(read_fd)
        os.close(write_fd)
        return None
    ctypes.c_void_p.in_dll(libc, "stderr").value = pipe_file
    _installed = CycloneStderr(2, read_fd)
    return _installed
