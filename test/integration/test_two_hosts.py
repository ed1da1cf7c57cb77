"""The system split over two hosts made of network namespaces (``launch --netns``).

The bridge and the F/T compensator run in ``robot-*``, the other nodes and the monitor in
``pc-*``; every message between them crosses the veth link. Once per discovery mode: SUBNET
(multicast on the link) and static peers (unicast only, ROS 2's LOCALHOST + ROS_STATIC_PEERS).
About a minute each, so under ``make test-two-hosts`` only (marker ``two_hosts``, left out of
``make test`` by setup.cfg). Needs root; skipped, saying why, where namespaces cannot be made.
"""
import os
import random
import subprocess

import pytest

from .bounds import assert_within_bounds

from prehensile_push.launching import netns
from prehensile_push.launching.run import RunOptions, run_dds
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario

pytestmark = [pytest.mark.two_hosts, pytest.mark.slow]


def _namespaces() -> set[str]:
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    return {line.split()[0] for line in listed.splitlines() if line.strip()}


@pytest.fixture
def hosts_possible():
    """Skip, printing why, unless this machine lets us make a network namespace."""
    reason = netns.unavailable()
    if reason is None:
        probe = f"probe-{os.getpid()}"
        made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
        if made.returncode != 0:
            reason = f"`ip netns add` failed: {made.stderr.strip()}"
        else:
            subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    if reason:
        print(f"SKIPPED two hosts: {reason}")
        pytest.skip(reason)


@pytest.mark.parametrize("discovery", [
    {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"},
    {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
     "ROS_STATIC_PEERS": f"{netns.ADDRESSES['robot']};{netns.ADDRESSES['pc']}"},
], ids=["subnet_multicast", "static_peers"])
def test_p1_across_two_hosts(hosts_possible, monkeypatch, tmp_path, discovery):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.Random(os.getpid()).randint(100, 200)))
    monkeypatch.delenv("CYCLONEDDS_URI", raising=False)
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    for name, value in discovery.items():
        monkeypatch.setenv(name, value)
    path = scenario_file("p1_to_minus45")
    result, _monitor = run_dds(load_scenario(path), str(path),
                               RunOptions(log_dir=str(tmp_path / "logs"), netns=True))
    logs = tmp_path / "logs"
    assert not result["nodes_exited"], {p.name: p.read_text()[-2000:] for p in logs.iterdir()}
    assert result["phase"] == "done" and result["reason"] == "goal reached", result["reason"]
    assert not result["object_dropped"]
    assert_within_bounds("p1_to_minus45", result)
    hosts = result["hosts"]
    robot, pc = hosts["sim_bridge"], hosts["run_monitor"]
    assert robot.startswith("robot-") and pc.startswith("pc-") and robot != pc
    assert {hosts[node] for node in netns.ROBOT_NODES} == {robot}
    assert {h for node, h in hosts.items() if node not in netns.ROBOT_NODES} == {pc}
    assert len(hosts) == 7  # six nodes and the monitor
    # the monitor on the pc saw every node's output across the link, at its rate
    assert result["loop_rate_hz"]["sim_bridge"] == pytest.approx(1000.0, rel=0.05)
    assert result["loop_rate_hz"]["admittance_controller"] == pytest.approx(100.0, rel=0.05)
    # removed afterwards: neither namespace is left behind
    assert not {robot, pc} & _namespaces()


def test_settings_that_stay_on_one_host_are_refused(hosts_possible, monkeypatch, tmp_path):
    """LOCALHOST without static peers could never cross the link: an error, nothing left over.

    The error comes once the namespaces exist, so this is also their removal on an error.
    """
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    path = scenario_file("p1_to_minus45")
    with pytest.raises(ValueError, match="ROS_STATIC_PEERS"):
        run_dds(load_scenario(path), str(path),
                RunOptions(log_dir=str(tmp_path / "logs"), netns=True))
    ours = f"-{os.getpid()}-"  # netns.two_hosts's names: side-pid-run
    assert not [name for name in _namespaces() if ours in name]
