"""``prehensile-push bag render``: a synthetic bag to GIF, and the errors it gives."""
from __future__ import annotations

import math
import shutil

import pytest
from PIL import Image

from prehensile_push.bags import BagWriter, QosProfile
from prehensile_push.bags.cli import bag_main
from prehensile_push.bags.render import RenderError, frame_times, render
from prehensile_push.interfaces import TaskStatus, quat_from_yaw_about_z
from prehensile_push.ros import messages as ros  # our classes: .serialize() gives the CDR

RATE_HZ = 100
DURATION_S = 1.0
#: The PR2 tool frame pointing down: x (fingers) → −z, y (grasp axis) → world y, in the table.
TOOL_DOWN = (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4))


def _stamped(message, t_ns: int):
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    return message


def _pose(xyz, quat, t_ns: int) -> "ros.PoseStamped":
    m = _stamped(ros.PoseStamped(), t_ns)
    m.pose.position.x, m.pose.position.y, m.pose.position.z = xyz
    q = m.pose.orientation
    q.x, q.y, q.z, q.w = quat
    return m


def write_run_bag(bag_dir, topics: set[str] | None = None) -> None:
    """A 1 s pivot (θ from 0 to −0.3 rad at l = 0.15 m) with every topic the view draws."""
    n = int(DURATION_S * RATE_HZ) + 1
    with BagWriter(bag_dir, flush_period_s=None) as writer:
        def put(topic: str, message, t_ns: int) -> None:
            if topics is not None and topic not in topics:
                return
            writer.add_topic(topic, ros.ros_type_name(type(message)), QosProfile())
            writer.write(topic, message.serialize(), t_ns)

        put("/sim/surface_pose_true", _pose((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), 0), 0)
        status = TaskStatus(phase="executing", primitive="P1").encode()
        put("/task/status", ros.String(data=status), 0)
        for i in range(n):
            t_ns = i * 1_000_000_000 // RATE_HZ
            theta = -0.3 * i / (n - 1)
            r = (0.15 * math.sin(theta), -0.15 * math.cos(theta), 0.0)
            put("/arm/pose", _pose((0.0, 0.0, -r[1]), TOOL_DOWN, t_ns), t_ns)
            truth = _pose(r, quat_from_yaw_about_z(theta), t_ns)
            put("/sim/object_state_true", truth, t_ns)
            put("/sim/rod_axis_true", truth, t_ns)
            est = _stamped(ros.PoseWithCovarianceStamped(), t_ns)
            est.pose.pose.position.x, est.pose.pose.position.y = r[0] + 0.003, r[1]
            covariance = [0.0] * 36
            covariance[0], covariance[35] = 1e-5, 0.002
            est.pose.covariance = covariance
            put("/object/state", est, t_ns)
            wrench = _stamped(ros.WrenchStamped(), t_ns)
            wrench.wrench.force.x, wrench.wrench.force.y = 0.1, 0.7
            put("/object/contact_wrench", wrench, t_ns)
            desired = _stamped(ros.WrenchStamped(), t_ns)
            desired.wrench.force.y = 0.75
            put("/planner/wrench_desired", desired, t_ns)
            put("/gripper/force_command", ros.Float64(data=30.0 - 10.0 * i / n), t_ns)


def test_render_gif_has_one_frame_per_frame_time(tmp_path):
    bag = tmp_path / "run"
    write_run_bag(bag)
    out = tmp_path / "run.gif"
    fps = 10.0
    frames = render(bag, out, fps=fps, progress=False)
    expected = len(frame_times(DURATION_S, fps, 1.0))
    assert frames == expected == 11
    with Image.open(out) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == expected   # the clock changes every frame: none merged
        assert gif.info["duration"] == pytest.approx(1000 / fps, abs=10)


def test_speed_gives_fewer_frames(tmp_path):
    bag = tmp_path / "run"
    write_run_bag(bag)
    assert render(bag, tmp_path / "fast.gif", fps=10.0, speed=2.0, progress=False) == 6


def test_bag_without_the_view_topics_fails_clearly(tmp_path, capsys):
    bag = tmp_path / "grip_only"
    write_run_bag(bag, topics={"/gripper/force_command", "/task/status"})
    with pytest.raises(RenderError, match=r"no messages on /arm/pose, /sim/surface_pose_true "
                                          r"or /surface/pose, /sim/object_state_true or "
                                          r"/object/state"):
        render(bag, tmp_path / "x.gif", progress=False)
    assert bag_main(["render", str(bag), "-o", str(tmp_path / "x.gif"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "cannot render" in err and "Traceback" not in err
    assert not (tmp_path / "x.gif").exists()


def test_output_format_errors(tmp_path, monkeypatch):
    bag = tmp_path / "run"
    write_run_bag(bag, topics={"/arm/pose", "/sim/surface_pose_true", "/object/state"})
    with pytest.raises(RenderError, match=r"\.gif or \.mp4"):
        render(bag, tmp_path / "run.avi", progress=False)
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(RenderError, match="ffmpeg"):
        render(bag, tmp_path / "run.mp4", progress=False)


def test_cli_renders_an_estimate_only_bag(tmp_path, capsys):
    """A real robot's bag has no /sim/* topics: the view draws the estimate alone."""
    bag = tmp_path / "robot"
    write_run_bag(bag, topics={"/arm/pose", "/sim/surface_pose_true", "/object/state"})
    out = tmp_path / "robot.gif"
    assert bag_main(["render", str(bag), "-o", str(out), "--fps", "5", "-q"]) == 0
    assert "6 frames" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert gif.n_frames == 6
