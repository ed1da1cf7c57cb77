"""Cyclone's per-packet warnings reach stderr at most once a second per kind, counted."""
import subprocess
import sys
import textwrap

from prehensile_push.ros import cyclone_log

LINE = b"1798037475.05 [0] recv: malformed packet received from vendor 1.16 length 100\n"


def test_a_kind_goes_through_once_a_period_and_the_rest_is_counted():
    log = cyclone_log.CycloneStderr.__new__(cyclone_log.CycloneStderr)  # no thread, no pipe
    log.suppressed, log.total_suppressed, log._first_s = {}, 0, {}
    assert log.filter(LINE, 10.0) == LINE
    assert [log.filter(LINE, 10.0 + i * 1e-3) for i in range(1, 500)] == [b""] * 499
    assert log.filter(b"other news\n", 10.6) == b"other news\n"  # other lines pass untouched
    out = log.filter(LINE, 11.0)
    assert b"499 more lines like 'malformed packet received'" in out and out.endswith(LINE)
    assert log.total_suppressed == 499


def test_c_stderr_of_a_process_is_throttled_and_python_stderr_untouched():
    """In a process of its own: C's stderr (Cyclone's) through the filter, fd 2 as it was."""
    script = textwrap.dedent(f"""
        import ctypes, sys, time
        from prehensile_push.ros import cyclone_log
        assert cyclone_log.install({{}}) is not None
        libc = ctypes.CDLL(None)
        libc.fputs.argtypes = (ctypes.c_char_p, ctypes.c_void_p)
        libc.fflush.argtypes = (ctypes.c_void_p,)
        c_stderr = ctypes.c_void_p.in_dll(libc, "stderr").value
        for _ in range(2000):
            libc.fputs({LINE!r}, c_stderr)
            libc.fflush(c_stderr)
        libc.fputs(b"a Cyclone error\\n", c_stderr)
        libc.fflush(c_stderr)
        print("python's own line", file=sys.stderr, flush=True)
        time.sleep(2.5)  # the period ends: the held-back count is told
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=60)
    err = done.stderr.decode()
    assert done.returncode == 0, err
    lines = err.splitlines()
    assert sum("malformed packet received" in line and "more lines" not in line
               for line in lines) == 1, err
    summary = [line for line in lines if "more lines like" in line]
    assert len(summary) == 1 and int(summary[0].split("Cyclone DDS: ")[1].split()[0]) > 100
    assert "a Cyclone error" in err and "python's own line" in err


def test_raw_leaves_stderr_alone():
    import ctypes
    c_stderr = ctypes.c_void_p.in_dll(ctypes.CDLL(None), "stderr")
    before, installed = c_stderr.value, cyclone_log._installed
    assert cyclone_log.install({"PREHENSILE_PUSH_CYCLONE_STDERR": "raw"}) is installed
    assert c_stderr.value == before and cyclone_log._installed is installed
