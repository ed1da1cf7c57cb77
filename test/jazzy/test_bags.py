"""rosbag2 and our bags: ros2 bag info/play read ours; our replay reads what ros2 records."""
import json
import re
import time

from conftest import REPO, ros_popen, ros_run, stop

PP = f"{REPO}/.venv/bin/prehensile-push"


def _our_bag(tmp_path, domain):
    bag = tmp_path / "ours"
    done = ros_run(f"{PP} launch --scenario p1_to_minus45 --backend inproc --record {bag}",
                   timeout=300, ROS_DOMAIN_ID=domain)
    assert done.returncode in (0, 1), done.stdout[-2000:] + done.stderr[-2000:]
    return bag


def test_ros2_bag_info_and_play_read_our_mcap(tmp_path, domain):
    bag = _our_bag(tmp_path, domain)
    info = ros_run(f"ros2 bag info {bag}", timeout=60)
    assert info.returncode == 0, info.stderr
    assert "Storage id:        mcap" in info.stdout
    count = int(re.search(r"/wrist_ft/wrench_raw \| Type: geometry_msgs/msg/WrenchStamped \| "
                          r"Count: (\d+)", info.stdout).group(1))
    assert count > 5000
    # ros2 bag play onto DDS; our DDS layer listens (a bag recorded by us, played by rosbag2)
    echo = ros_popen(f"{PP} bag record -o {tmp_path / 'heard'} /object/state /task/status",
                     tmp_path / "record.log", ROS_DOMAIN_ID=domain)
    time.sleep(3.0)
    play = ros_run(f"ros2 bag play {bag} --rate 4 --topics /object/state /task/status",
                   timeout=120, ROS_DOMAIN_ID=domain)
    time.sleep(1.0)
    stop(echo)
    assert play.returncode == 0, play.stderr[-2000:]
    heard = ros_run(f"{PP} bag info {tmp_path / 'heard'}", timeout=60)
    found = re.search(r"Topic: /object/state \| Type: \S+ \| Count: (\d+)", heard.stdout)
    assert found and int(found.group(1)) > 100, \
        heard.stdout + (tmp_path / "record.log").read_text()[-2000:]


def test_our_replay_of_a_bag_ros2_recorded(tmp_path, domain):
    """ros2 bag record (MCAP) of our DDS system, then our offline replay of the estimator on it."""
    recorded = tmp_path / "by_rosbag2"
    topics = ("/clock /wrist_ft/wrench /arm/pose /surface/pose /task/status /object/state "
              "/sim/object_state_true")
    rec = ros_popen(f"ros2 bag record -s mcap -o {recorded} {topics}", tmp_path / "rec.log",
                    ROS_DOMAIN_ID=domain)
    time.sleep(3.0)
    run = ros_run(f"{PP} launch --scenario p1_to_minus45 --backend dds --results "
                  f"{tmp_path / 'run.json'}", timeout=300, ROS_DOMAIN_ID=domain)
    stop(rec)
    assert run.returncode in (0, 1), run.stdout[-2000:]  # 1: outside the thesis's tolerances
    replayed = ros_run(f"{PP} replay {recorded} --node state_estimator -q -o {tmp_path / 'out'}",
                       timeout=300)
    assert replayed.returncode == 0, replayed.stdout[-2000:] + replayed.stderr[-2000:]
    text = replayed.stdout + replayed.stderr
    assert "estimates" in text, text[-2000:]
    print(text[-1500:])
    assert json.loads((tmp_path / "run.json").read_text())["reason"] == "goal reached"
