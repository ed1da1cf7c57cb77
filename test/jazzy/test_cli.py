"""The real ros2 CLI against our DDS nodes: node list, topic hz/echo, param get/set, services."""
import json
import re
import time

import pytest

from conftest import REPO, ros_popen, ros_run, stop

NODES = {"sim_bridge", "ft_compensator", "state_estimator", "trajectory_planner",
         "grasp_controller", "admittance_controller"}


@pytest.fixture
def our_system(tmp_path, domain):
    """Our launcher over our DDS layer (no rclpy in the nodes), on a long P1 run."""
    scenario = tmp_path / "long_p1.yaml"
    text = (REPO / "config" / "scenarios" / "p1_to_minus60.yaml").read_text()
    scenario.write_text(re.sub(r"(?m)^timeout_s:.*$", "timeout_s: 200", text))
    log = tmp_path / "launch.log"
    proc = ros_popen(f"{REPO}/.venv/bin/prehensile-push launch --scenario {scenario} "
                     f"--backend dds --linger 120 --results {tmp_path / 'run.json'}", log,
                     ROS_DOMAIN_ID=domain)
    env = {"ROS_DOMAIN_ID": domain}
    deadline = time.monotonic() + 60.0
    names = set()
    while time.monotonic() < deadline and not NODES <= names:
        listed = ros_run("ros2 node list --no-daemon", timeout=30, **env)
        names = {n.strip().lstrip("/") for n in listed.stdout.split()}
        time.sleep(1.0)
    yield env, names, log
    stop(proc)


def _ros2(command: str, env: dict, tries: int = 5):
    """A ros2 command without the daemon: its fresh node may not have discovered ours yet."""
    for _ in range(tries):
        timeout = " --timeout 10" if command.startswith(("param get", "param set")) else ""
        done = ros_run(f"ros2 {command} --no-daemon{timeout}", timeout=60, **env)
        if "Node not found" not in done.stdout + done.stderr:
            return done
        time.sleep(1.0)
    return done


def test_ros2_cli_sees_and_drives_our_dds_nodes(our_system):
    env, names, log = our_system
    assert NODES <= names, (names, log.read_text()[-2000:])
    # a lower limit on the admittance's speed slows the descent of the running pivot
    measured = ros_run(f"python {REPO}/test/jazzy/measure_descent.py 0.002", timeout=200, **env)
    out = json.loads(measured.stdout.strip().splitlines()[-1])
    print(f"descent before {out['before_m_per_s'] * 1000:.1f} mm/s, after a live set to 2 mm/s: "
          f"{out['after_m_per_s'] * 1000:.1f} mm/s")
    assert out["set_ok"], out
    assert out["after_m_per_s"] <= 0.0025 < out["before_m_per_s"], out
    hz = ros_run("timeout -s INT 6 ros2 topic hz /clock --window 500", timeout=30, **env)
    rates = [float(x) for x in re.findall(r"average rate: ([0-9.]+)", hz.stdout)]
    assert rates and rates[-1] > 50.0, hz.stdout + hz.stderr
    print(f"ros2 topic hz /clock over our DDS: {rates[-1]:.0f} Hz (wall clock)")
    assert "Failed to parse type hash" not in hz.stderr, hz.stderr[:500]
    echo = ros_run("ros2 topic echo /object/state --once --no-daemon", timeout=60, **env)
    assert "covariance" in echo.stdout and "frame_id: grasp_task" in echo.stdout, echo.stdout
    info = ros_run("ros2 topic info -v /wrist_ft/wrench --no-daemon", timeout=30, **env)
    assert "RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77" in info.stdout
    refused = _ros2("param set /admittance_controller rate_hz 50.0", env)
    assert "restart" in refused.stdout + refused.stderr, refused.stdout + refused.stderr
    listed = _ros2("param list /trajectory_planner", env)
    assert "tolerance_theta_deg" in listed.stdout
    after = _ros2("param get /admittance_controller max_speed_m_per_s", env)
    assert "0.002" in after.stdout
    trigger = ros_run("ros2 service call /ft_compensator/retare std_srvs/srv/Trigger", timeout=60,
                      **env)
    assert "success=True" in trigger.stdout, trigger.stdout + trigger.stderr
    diagnostics = ros_run("ros2 topic echo /diagnostics --once --no-daemon", timeout=60, **env)
    assert "hardware_id: prehensile_push" in diagnostics.stdout, diagnostics.stdout
