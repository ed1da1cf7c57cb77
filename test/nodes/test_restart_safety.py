"""What a restarted process finds: the compensator's stored fit, the robot side's timeouts."""
import json
import types

import numpy as np
import pytest

import prehensile_push.ros as ros
from prehensile_push.core import FTCalibration
from prehensile_push.core.ft_calibration import STANDARD_GRAVITY_W
from prehensile_push.nodes.calibration_store import load_calibration, save_calibration
from prehensile_push.nodes.ft_compensator import FtCompensatorNode
from sim_bridge.arm_channel import CommandWatch

FIT = FTCalibration(np.array([0.1, -0.2, 0.3]), np.array([0.01, 0.0, -0.02]), 0.42,
                    np.array([0.0, 0.0, 0.05]), STANDARD_GRAVITY_W)


@pytest.fixture
def inproc():
    context = ros.init([], backend="inproc")
    yield context
    for node in list(context.nodes):
        node.destroy_node()
    ros.shutdown(context)


def test_calibration_file_round_trip_and_damage(tmp_path):
    path = tmp_path / "run" / "fit.json"
    save_calibration(str(path), FIT, "start-up calibration")
    loaded, why = load_calibration(str(path))
    assert why == "" and loaded.mass_kg == pytest.approx(0.42)
    np.testing.assert_allclose(loaded.force_bias_n, FIT.force_bias_n)
    assert not list(path.parent.glob("*.tmp*"))  # written atomically
    data = json.loads(path.read_text())
    data["payload_com_m"] = [0.0, float("nan"), 0.0]
    path.write_text(json.dumps(data))
    assert load_calibration(str(path))[0] is None
    path.write_text(path.read_text()[:20])  # cut mid-write by someone else
    fit, why = load_calibration(str(path))
    assert fit is None and "unreadable" in why
    assert load_calibration(str(tmp_path / "none.json")) == (None, f"no stored calibration at "
                                                                   f"{tmp_path / 'none.json'}")


def _compensator(context, path):
    return FtCompensatorNode(context=context, use_global_arguments=False,
                             cli_args=["--ros-args", "-p", f"calibration_file:={path}"])


def test_a_restarted_compensator_reuses_its_fit_instead_of_turning_the_wrist(inproc, tmp_path):
    path = tmp_path / "fit.json"
    save_calibration(str(path), FIT, "start-up calibration")
    node = _compensator(inproc, path)
    assert node.calibration is not None and not hasattr(node, "calibration_timer")
    np.testing.assert_allclose(node.calibration.torque_bias_nm, FIT.torque_bias_nm)


def test_without_a_fit_it_does_not_turn_the_wrist_while_a_task_runs(inproc, tmp_path):
    node = _compensator(inproc, tmp_path / "missing.json")
    commands = []
    probe = ros.Node("probe", context=inproc, use_global_arguments=False)
    probe.create_subscription(ros.PoseStamped, "arm/pose_command", commands.append, 10)
    status = probe.create_publisher(ros.String, "task/status", ros.qos_profile_latched)
    status.publish(ros.String(data='{"phase": "executing", "primitive": "P1"}'))
    pose = ros.PoseStamped()
    pose.header.frame_id = "world"
    pose.pose.orientation.w = 1.0
    probe.create_publisher(ros.PoseStamped, "arm/pose", 10).publish(pose)
    inproc.spin(timeout_s=0.5)
    assert node.calibration is None and not commands
    assert "not calibrating: the task is executing" in node.diagnostics.message


class _Clock:
    def __init__(self) -> None:
        self.ns = 0

    def now(self):
        return types.SimpleNamespace(nanoseconds=self.ns)


def test_the_robot_side_falls_back_to_a_safe_grip_on_a_silent_grip_stream():
    clock = _Clock()
    logger = types.SimpleNamespace(info=lambda *a, **k: None, warning=lambda *a, **k: None)
    node = types.SimpleNamespace(
        p={"grip_timeout_s": 0.08, "safe_grip_force_n": 120.0, "pose_timeout_s": 0.05},
        get_clock=lambda: clock, get_logger=lambda: logger,
        diagnostics=types.SimpleNamespace(values={}))
    sim = {"s": 0.0}  # the world's time: here as fast as the wall clock
    watch = CommandWatch(node, lambda: sim["s"])
    assert watch.check("") is None  # nothing before the first command
    watch.grip_arrived(5.0)  # a dying grasp controller's last word: N_min
    watch.pose_arrived()
    clock.ns, sim["s"] = 79_000_000, 0.079
    assert watch.check("") is None
    clock.ns = 81_000_000  # past the timeout on the wall clock, not yet in sim time (a world
    assert watch.check("") is None  # slower than real time: the commands are not late)
    sim["s"] = 0.081
    assert watch.check("") == 120.0 and watch.pose_silent
    assert node.diagnostics.values["arm: safe grip since [ns]"] == 81_000_000
    assert watch.check("") is None  # once, until commands return
    watch.grip_arrived(150.0)
    clock.ns, sim["s"] = 200_000_000, 0.2
    assert watch.check("") == 150.0  # never below the last command


def test_the_wrench_filter_follows_a_clock_that_restarted():
    """A new simulated world stamps from 0 again: the filter restarts instead of freezing."""
    from prehensile_push.nodes.task_geometry import FilteredPlanarWrench, TaskGeometry
    geometry = TaskGeometry()
    surface, arm = ros.PoseStamped(), ros.PoseStamped()
    surface.pose.orientation.w = 1.0
    arm.pose.position.z = 0.2
    arm.pose.orientation.w = 1.0  # the grasp axis (tool y) level, parallel to the table
    geometry.on_surface(surface)
    geometry.on_arm_pose(arm)
    assert geometry.ready
    wrench = FilteredPlanarWrench(geometry, 30.0)

    def sample(t_s: float, force_z: float):
        message = ros.WrenchStamped()
        message.header.stamp = ros.Time(seconds=t_s).to_msg()
        message.wrench.force.z = force_z
        wrench.on_wrench(message)
    for i in range(100):
        sample(9.0 + i * 1e-3, 1.0)
    before = wrench.value.copy()
    sample(9.05, 5.0)  # late, out of order: dropped
    np.testing.assert_allclose(wrench.value, before)
    for i in range(100):
        sample(0.001 + i * 1e-3, 0.0)  # the world restarted at 0
    assert wrench.last_ns == ros.Time(seconds=0.1).nanoseconds
    assert np.abs(wrench.value).max() < np.abs(before).max()


def test_no_re_tare_for_a_planner_restarted_mid_task(inproc, tmp_path):
    """A new planner asks for a re-tare as at a start; with the rod on the table it is refused."""
    path = tmp_path / "fit.json"
    save_calibration(str(path), FIT, "start-up calibration")
    node = _compensator(inproc, path)
    probe = ros.Node("probe", context=inproc, use_global_arguments=False)
    status = probe.create_publisher(ros.String, "task/status", ros.qos_profile_latched)
    client = probe.create_client(ros.Trigger, "ft_compensator/retare")

    def retare():
        future = client.call_async(ros.Trigger.Request())
        ros.spin_until_future_complete(probe, future, timeout_sec=1.0)
        return future.result()
    for phase in ("waiting", "estimating", "executing", "waiting"):  # the planner died, restarted
        status.publish(ros.String(data=json.dumps({"phase": phase})))
        inproc.spin(timeout_s=0.05)
    reply = retare()
    assert not reply.success and "interrupted" in reply.message and node.tare is None
    for phase in ("done", "waiting"):  # a task that ended: re-taring before the next is fine
        status.publish(ros.String(data=json.dumps({"phase": phase})))
        inproc.spin(timeout_s=0.05)
    assert retare().success
