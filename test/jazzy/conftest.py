"""Tests on real ROS 2 Jazzy (``make test-jazzy``): skipped, with the reason, where none is found.

``ROS_SETUP`` names the setup script to source (default: the source build's
``/opt/ros-jazzy-src/env.bash``, else ``/opt/ros/jazzy/setup.bash``). Every ROS command runs in
``bash -c "source $ROS_SETUP && …"``, as a user's shell would; the tests never import rclpy
into the pytest process (which runs on our own layer, test/conftest.py).
"""
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CANDIDATES = ("/opt/ros-jazzy-src/env.bash", "/opt/ros/jazzy/setup.bash")


def ros_setup() -> str | None:
    explicit = os.environ.get("ROS_SETUP")
    if explicit:
        return explicit if Path(explicit).is_file() else None
    return next((c for c in CANDIDATES if Path(c).is_file()), None)


SETUP = ros_setup()
SKIP_REASON = (f"no ROS 2 Jazzy found (ROS_SETUP={os.environ.get('ROS_SETUP', '')!r}; looked for "
               f"{', '.join(CANDIDATES)}); build it with shared/tools/ros2-jazzy/build.sh")


def pytest_collection_modifyitems(config, items):
    if SETUP is None:
        print(f"\ntest/jazzy skipped: {SKIP_REASON}", file=sys.stderr)
        for item in items:
            item.add_marker(pytest.mark.skip(reason=SKIP_REASON))


def ros_env(**extra) -> dict:
    """Environment for a ROS shell: ours minus our venv, a domain of the test's own."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PREHENSILE_PUSH_BACKEND", "CYCLONEDDS_URI")}
    venv_bin = str(Path(sys.executable).parent)
    paths = env.get("PATH", "").split(os.pathsep)
    env["PATH"] = os.pathsep.join(p for p in paths if p != venv_bin)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.update({k: str(v) for k, v in extra.items()})
    return env


def ros_run(command: str, timeout: float = 120.0, **env) -> subprocess.CompletedProcess:
    """Run ``command`` in a sourced ROS 2 shell; return the completed process (text output)."""
    return subprocess.run(["bash", "-c", f"source {SETUP} >/dev/null && {command}"],
                          capture_output=True, text=True, timeout=timeout, env=ros_env(**env))


def ros_popen(command: str, log: Path, **env) -> subprocess.Popen:
    """Start ``command`` in a sourced ROS 2 shell in its own process group, output to ``log``."""
    return subprocess.Popen(["bash", "-c", f"source {SETUP} >/dev/null && exec {command}"],
                            stdout=open(log, "w"), stderr=subprocess.STDOUT, env=ros_env(**env),
                            start_new_session=True)


def stop(proc: subprocess.Popen, timeout: float = 15.0) -> None:
    """Ctrl-C the process group, as a terminal would; kill it if it does not stop."""
    import signal
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.fixture
def domain() -> int:
    """Draw a ROS_DOMAIN_ID of this test's own (parallel runs must not cross-talk)."""
    return random.Random(os.getpid() * 31 + id(object())).randint(20, 99)


@pytest.fixture(scope="session")
def workspace(tmp_path_factory) -> Path:
    """Build a colcon workspace with this checkout in src/, once (``colcon build``)."""
    ws = tmp_path_factory.mktemp("ros2_ws")
    src = ws / "src" / "prehensile_push"
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        if (REPO / name).is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, src / name)
    done = ros_run(f"cd {ws} && colcon build --packages-select prehensile_push", timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    return ws


@pytest.fixture(scope="session")
def overlay(workspace) -> str:
    """Give the shell prefix that sources the built workspace on top of ROS."""
    return f"source {workspace}/install/setup.bash &&"
