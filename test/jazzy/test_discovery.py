"""ROS_AUTOMATIC_DISCOVERY_RANGE / ROS_STATIC_PEERS: ours and real rmw_cyclonedds_cpp agree."""
import json
import subprocess

import pytest

from conftest import REPO, ros_env, ros_run

PEER = REPO / "test" / "jazzy" / "discovery_peer.py"
UNSET = None


def _pair(tmp_path, domain, ours_env: dict, rclpy_env: dict, seconds: float = 8.0):
    ours_log = tmp_path / "ours.log"
    ours = subprocess.Popen([str(REPO / ".venv/bin/python"), str(PEER), "ours", str(seconds)],
                            stdout=open(ours_log, "w"), stderr=subprocess.STDOUT,
                            env=_env(ros_env(ROS_DOMAIN_ID=domain), ours_env))
    # the variables set or unset inside the ROS shell, exactly as given
    exports = " ".join(f"unset {k};" if v is UNSET else f"export {k}='{v}';"
                       for k, v in rclpy_env.items())
    theirs = ros_run(f"{exports} python {PEER} rclpy {seconds}", timeout=60, ROS_DOMAIN_ID=domain)
    ours.wait(timeout=60)
    heard_by_ours = json.loads(ours_log.read_text().strip().splitlines()[-1])["heard"]
    heard_by_rclpy = json.loads(theirs.stdout.strip().splitlines()[-1])["heard"]
    return heard_by_ours, heard_by_rclpy


def _env(base: dict, settings: dict) -> dict:
    env = dict(base)
    for key, value in settings.items():
        if value is UNSET:
            env.pop(key, None)
        else:
            env[key] = value
    return env


R = "ROS_AUTOMATIC_DISCOVERY_RANGE"


@pytest.mark.parametrize("ours, theirs, connected", [
    ({R: "LOCALHOST"}, {R: "LOCALHOST"}, True),
    ({R: "SUBNET"}, {R: "SUBNET"}, True),
    ({R: "LOCALHOST", "ROS_STATIC_PEERS": "127.0.0.1"},
     {R: "LOCALHOST", "ROS_STATIC_PEERS": "127.0.0.1"}, True),
    ({R: "OFF"}, {R: "LOCALHOST"}, False),
    # unset: ours means LOCALHOST, ROS's SUBNET (README). Whether those two meet depends on the
    # machine's interfaces (seen both ways here), so it is not a supported pairing: not tested.
    ({R: UNSET}, {R: "LOCALHOST"}, True),
], ids=["localhost", "subnet", "static-peers", "off", "unset-vs-localhost"])
def test_discovery_ranges_match_rmw(tmp_path, domain, ours, theirs, connected):
    heard_by_ours, heard_by_rclpy = _pair(tmp_path, domain, ours, theirs,
                                          seconds=8.0 if connected else 5.0)
    if connected:
        assert heard_by_ours >= 3 and heard_by_rclpy >= 3, (heard_by_ours, heard_by_rclpy)
    else:
        assert heard_by_ours == 0 and heard_by_rclpy == 0, (heard_by_ours, heard_by_rclpy)
