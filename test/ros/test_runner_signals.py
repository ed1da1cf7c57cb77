"""A node process stops quietly: SIGTERM (ros2 launch's escalation), and Ctrl-C arriving twice."""
import os
import signal
import subprocess
import sys
import time

import pytest


def _start(dds_domain):
    env = dict(os.environ, PREHENSILE_PUSH_BACKEND="dds", ROS_DOMAIN_ID=str(dds_domain))
    command = [sys.executable, "-m", "prehensile_push.cli", "run", "state_estimator"]
    return subprocess.Popen(command,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _wait_started(proc, seconds: float = 3.0) -> None:
    """Past import and construction (the node is spinning), or fail if it exited."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"node exited early: {proc.communicate()}")
        time.sleep(0.1)


@pytest.mark.parametrize("signals", [[signal.SIGTERM], [signal.SIGINT, signal.SIGINT]],
                         ids=["sigterm", "double-sigint"])
def test_node_stops_quietly(dds_domain, signals):
    proc = _start(dds_domain)
    _wait_started(proc)
    for sig in signals:
        proc.send_signal(sig)
        time.sleep(0.05)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, (proc.returncode, err[-2000:])
    assert "Traceback" not in err, err[-3000:]
