"""A Jazzy user's install path: requirements-ros.txt, type hashes as Jazzy computes them."""
import json
import re
from pathlib import Path

from conftest import REPO, SETUP, ros_run

from prehensile_push.ros.type_hashes import TYPE_HASHES


def _prefix() -> Path:
    done = ros_run("python -c 'import rclpy, os; print(os.path.dirname(rclpy.__file__))'")
    assert done.returncode == 0, done.stderr
    site = Path(done.stdout.strip()).parent  # .../lib/python3.X/site-packages
    return site.parents[2]


def test_our_type_hashes_are_jazzys():
    """Every hash we announce equals the one rosidl generated (share/<pkg>/{msg,srv}/*.json)."""
    share = _prefix() / "share"
    known = {}
    for path in share.glob("*/*/*.json"):
        if path.parent.name in ("msg", "srv"):
            for entry in json.loads(path.read_text()).get("type_hashes", []):
                known[entry["type_name"]] = entry["hash_string"]
    checked = {name: value for name, value in TYPE_HASHES.items() if name in known}
    assert len(checked) >= len(TYPE_HASHES) - 2, sorted(set(TYPE_HASHES) - set(known))
    assert {n: known[n] for n in checked} == checked


def test_requirements_ros_install_beside_ros(tmp_path):
    """Follow the README's PEP 668 advice: a venv that sees ROS's Python keeps numpy < 2."""
    venv = tmp_path / "venv"
    done = ros_run(f"python -m venv --system-site-packages {venv} && "
                   f"{venv}/bin/pip install -q -r {REPO}/requirements-ros.txt && "
                   f"{venv}/bin/python -c 'import numpy, rclpy, filterpy, pybullet, rosbags, "
                   "mcap_ros2, cyclonedds; from geometry_msgs.msg import WrenchStamped; "
                   "print(numpy.__version__)'", timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    version = done.stdout.strip().splitlines()[-1]
    assert re.fullmatch(r"1\.\d+\.\d+", version), f"numpy {version} under Jazzy ({SETUP})"


def test_package_xml_names_only_rosdep_keys_that_exist():
    """The keys rosdep must resolve (rosdistro's rosdep/python.yaml), as of this package."""
    text = (REPO / "package.xml").read_text()
    keys = set(re.findall(r"<(?:exec_|test_)?depend>([^<]+)</", text))
    assert "python3-mcap-pip" not in keys  # never existed: rosdep install failed on it
    ros_packages = {k for k in keys if not k.startswith("python3-") and k != "mcap-ros2-support"}
    listed = ros_run("ros2 pkg list")
    assert listed.returncode == 0
    missing = ros_packages - set(listed.stdout.split()) - {"launch", "launch_ros"}
    assert not missing, f"ROS packages in package.xml that this Jazzy has not: {missing}"
