import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

PEER = Path(__file__).with_name("dds_peer.py")


@pytest.fixture
def dds_domain(monkeypatch):
    """Pick a DDS domain of this test's own, on loopback, so parallel runs don't cross-talk."""
    domain = random.Random(os.getpid() * 7919 + id(monkeypatch)).randint(30, 200)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    return domain


@pytest.fixture
def peer(dds_domain):
    """Start dds_peer.py ROLE in another process; yields a starter and reaps them all."""
    procs = []

    def start(role: str, seconds: float) -> subprocess.Popen:
        proc = subprocess.Popen([sys.executable, str(PEER), role, str(seconds)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=dict(os.environ))
        procs.append(proc)
        return proc
    yield start
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
        proc.wait()


@pytest.fixture
def dds_context(dds_domain):
    import prehensile_push.ros as ros
    ctx = ros.init([], backend="dds")
    yield ctx
    ros.shutdown(ctx)
