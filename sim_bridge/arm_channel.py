"""One simulated arm's topics: its world's sensors out, its commands in (per-arm room).

The bridge runs one channel per arm in ``arms`` (one by default, in the node's own namespace).
Each channel has its own PyBullet world (an independent physics client: the arms share the
table's pose and the clock, not contacts), its own topics under ``<arm>/…`` and frame ids
prefixed ``<namespace>/<arm>/``, and its own set-point interpolation. ``/clock`` is the
bridge's, published once per step after every arm's data of that instant.
"""
import math

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import (
    contact_vector_from_state, quat_from_axis_angle, quat_multiply, quat_to_matrix,
)
from prehensile_push.interfaces import quat_from_yaw_about_z
from prehensile_push.ros.convert import all_finite, pose_arrays, set_pose
from prehensile_push.ros.input_guard import guarded_subscription, pose_in_range

from .setpoints import SetpointInterpolator

#: Sensor data (best effort) as a real driver offers it; depth matches the 1 kHz consumers.
RAW_QOS = ros.QoSProfile(depth=20, reliability=ros.ReliabilityPolicy.BEST_EFFORT)


def _wrench(message, force, torque) -> None:
    w = message.wrench
    w.force.x, w.force.y, w.force.z = (float(v) for v in force)
    w.torque.x, w.torque.y, w.torque.z = (float(v) for v in torque)


def _grip_in_range(message) -> str | None:
    """Return why a grip command is refused: non-finite, negative or past any gripper.

    The gripper clamps what passes to its own range.
    """
    if not 0.0 <= message.data <= 1e4:  # NaN fails too
        return "grip command non-finite, negative or beyond 1e4 N"
    return None


#: Suffixes of a robot-side hold's onset keys in /diagnostics ("<arm>: safe grip" + suffix):
#: the bridge's clock (wall time over DDS) and the world's time; `prehensile-push faults` reads
#: them (launching/fault_probe.py)
ONSET_SUFFIX = " since [ns]"
SIM_ONSET_SUFFIX = " since, sim [ns]"


class CommandWatch:
    """The robot side's own timeouts on its command streams (wall clock: the bridge's clock).

    A dead grasp controller's last grip command may be its N_min; a driver must not keep
    squeezing that little on its own. After ``grip_timeout_s`` without a grip command the grip
    goes to ``max(last command, safe_grip_force_n)`` until commands come again (a real gripper
    driver needs the same timeout). After ``pose_timeout_s`` without a pose command the arm holds
    the last target (the interpolation has reached it by then, setpoints.py): reported, not
    moved. Both are off before the first command, and with a timeout of 0.

    A stream is silent when the timeout has passed on the wall clock *and* in sim time: on a
    machine that runs the system slower than real time (rclpy here: 0.24×) the 50 Hz grip
    commands arrive 80 ms of wall time apart while on time in sim time, and a wall-clock test
    alone held the grip at the safe force through every pivot (measured, test/jazzy/test_launch).
    A dead controller is silent on both clocks, a stopped world on neither: its step is stopped.
    """

    def __init__(self, node, sim_time_s) -> None:
        self.node = node
        self.sim_time_s = sim_time_s  # the world's time [s]
        self.grip_ns: int | None = None
        self.pose_ns: int | None = None
        self.grip_sim_s = 0.0
        self.pose_sim_s = 0.0
        self.last_grip_n = 0.0
        self.grip_fallback = False
        self.pose_silent = False

    def grip_arrived(self, grip_n: float) -> None:
        self.grip_ns, self.last_grip_n = self.node.get_clock().now().nanoseconds, grip_n
        self.grip_sim_s = self.sim_time_s()
        if self.grip_fallback:
            self.grip_fallback = False
            self.node.get_logger().info(f"grip commands back ({grip_n:.1f} N)")

    def pose_arrived(self) -> None:
        self.pose_ns = self.node.get_clock().now().nanoseconds
        self.pose_sim_s = self.sim_time_s()
        self.pose_silent = False

    def _silent(self, arrived_ns: int, arrived_sim_s: float, now_ns: int,
                timeout_s: float) -> bool:
        return ((now_ns - arrived_ns) * 1e-9 > timeout_s
                and self.sim_time_s() - arrived_sim_s > timeout_s)

    def _report(self, what: str, arm: str, now_ns: int) -> None:
        """Put a hold's onset in /diagnostics, on the bridge's clock and the world's.

        ``<what> since [ns]``: the bridge's clock (wall time over DDS); ``<what> since, sim
        [ns]``: the world's time, what the simulated rod moves in.
        """
        diagnostics = getattr(self.node, "diagnostics", None)
        if diagnostics is not None:
            diagnostics.values[f"{arm or 'arm'}: {what}{ONSET_SUFFIX}"] = now_ns
            diagnostics.values[f"{arm or 'arm'}: {what}{SIM_ONSET_SUFFIX}"] = \
                round(self.sim_time_s() * 1e9)

    def check(self, arm: str) -> float | None:
        """Return the safe grip [N] to command now, once, when the grip stream went silent."""
        p = self.node.p
        now = self.node.get_clock().now().nanoseconds
        if self.pose_ns is not None and not self.pose_silent and p["pose_timeout_s"] > 0 \
                and self._silent(self.pose_ns, self.pose_sim_s, now, p["pose_timeout_s"]):
            self.pose_silent = True
            self._report("pose hold", arm, now)
            self.node.get_logger().info(f"{arm or 'the'} arm: no pose command for "
                                        f"{p['pose_timeout_s']:g} s: holding the last target")
        if self.grip_ns is None or self.grip_fallback or p["grip_timeout_s"] <= 0 \
                or not self._silent(self.grip_ns, self.grip_sim_s, now, p["grip_timeout_s"]):
            return None
        self.grip_fallback = True
        safe_n = max(self.last_grip_n, p["safe_grip_force_n"])
        self._report("safe grip", arm, now)
        self.node.get_logger().warning(
            f"{arm or 'the'} gripper: no grip command for {p['grip_timeout_s']:g} s (last "
            f"{self.last_grip_n:.1f} N): safe grip {safe_n:.1f} N until commands return")
        return safe_n


class ArmChannel:
    """The topics of one simulated arm and the world behind them."""

    def __init__(self, node, world, arm: str = "") -> None:
        self.node, self.world, self.arm = node, world, arm
        namespace = node.get_namespace().strip("/")
        self.frame_prefix = "/".join(part for part in (namespace, arm) if part)
        self.bad_commands = 0
        self.setpoint = SetpointInterpolator()
        self.command_watch = CommandWatch(node, lambda: self.world.time_s)
        self.raw_msg = ros.WrenchStamped()
        self.raw_msg.header.frame_id = self.frame("l_force_torque_link")
        topic = self.topic
        self.pub = {
            "raw": node.create_publisher(ros.WrenchStamped, topic("wrist_ft/wrench_raw"), RAW_QOS),
            "left": node.create_publisher(ros.WrenchStamped, topic("fingertips/left/wrench"),
                                          ros.qos_profile_sensor_data),
            "right": node.create_publisher(ros.WrenchStamped, topic("fingertips/right/wrench"),
                                           ros.qos_profile_sensor_data),
            "gripper_joints": node.create_publisher(ros.JointState, topic("gripper/joint_states"),
                                                    10),
            "joints": node.create_publisher(ros.JointState, topic("joint_states"), 10),
            "pose": node.create_publisher(ros.PoseStamped, topic("arm/pose"), 10),
            "surface": node.create_publisher(ros.PoseStamped, topic("surface/pose"),
                                             ros.qos_profile_latched),
            "truth": node.create_publisher(ros.PoseStamped, topic("sim/object_state_true"), 10),
            "axis": node.create_publisher(ros.PoseStamped, topic("sim/rod_axis_true"), 10),
            "surface_true": node.create_publisher(ros.PoseStamped, topic("sim/surface_pose_true"),
                                                  ros.qos_profile_latched),
            "contact": node.create_publisher(ros.WrenchStamped, topic("sim/contact_force_true"),
                                             10),
            "dropped": node.create_publisher(ros.Bool, topic("sim/object_dropped"), 10),
        }
        # behind input guards (ros/input_guard.py): stamps are judged in the world's time,
        # which the commands carry; twice the nominal 100 / 50 Hz, the rest is a flood
        world_ns = lambda: int(round(self.world.time_s * 1e9))  # noqa: E731
        guarded_subscription(node, ros.PoseStamped, topic("arm/pose_command"),
                             self.on_pose_command, 10, frame_ids=("world",), max_rate_hz=200.0,
                             check=pose_in_range, now_ns=world_ns)
        guarded_subscription(node, ros.Float64, topic("gripper/force_command"),
                             self.on_grip_command, 10, max_rate_hz=100.0, stamped=False,
                             check=_grip_in_range)

    def topic(self, name: str) -> str:
        """Relative topic of this arm (``<arm>/name``; ``name`` for the node's own arm)."""
        return f"{self.arm}/{name}" if self.arm else name

    def frame(self, name: str) -> str:
        """Frame id of this arm (``world`` is shared)."""
        if name == "world" or not self.frame_prefix:
            return name
        return f"{self.frame_prefix}/{name}"

    # -- commands ----------------------------------------------------------------------------
    def on_pose_command(self, message) -> None:
        position, quat = pose_arrays(message.pose)
        if not all_finite(position, quat) or np.linalg.norm(quat) < 0.5:
            self.bad_commands += 1
            self.node.get_logger().warning("ignored a non-finite pose command",
                                           throttle_duration_sec=1.0)
            return
        self.setpoint.command(self.world.time_s, position, quat / np.linalg.norm(quat))
        self.command_watch.pose_arrived()

    def on_grip_command(self, message) -> None:
        if not math.isfinite(message.data):
            self.bad_commands += 1
            self.node.get_logger().warning("ignored a non-finite grip command",
                                           throttle_duration_sec=1.0)
            return
        self.world.command_grip_force(float(message.data))
        self.command_watch.grip_arrived(float(message.data))

    # -- publishing --------------------------------------------------------------------------
    def published_surface_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the surface pose as the robot's calibration has it.

        The truth, off by the world's calibration error (the scenario's
        ``surface.calibration_error``, or drawn): height along the normal, tilt about the
        surface's y axis (turning the normal inside the task plane).
        """
        position, quat = self.world.surface_pose()
        height_m, tilt_rad = self.world.surface_calibration_error
        rotation = quat_to_matrix(quat)
        position = position + height_m * rotation[:, 2]
        quat = quat_multiply(quat, quat_from_axis_angle(np.array([0.0, 1.0, 0.0]), tilt_rad))
        return position, quat

    def publish_surface(self, stamp) -> None:
        if self.world.cfg.table.known:  # else the surface_estimator finds it by touch
            message = ros.PoseStamped()
            message.header.stamp, message.header.frame_id = stamp, "world"
            set_pose(message.pose, *self.published_surface_pose())
            self.pub["surface"].publish(message)
        true = ros.PoseStamped()  # for scoring: the calibration error (launching/results.py)
        true.header.stamp, true.header.frame_id = stamp, "world"
        set_pose(true.pose, *self.world.surface_pose())
        self.pub["surface_true"].publish(true)

    def step(self, stamp_of) -> None:
        """Advance this arm's world by one physics step and publish the 1 kHz wrench."""
        world = self.world
        safe_grip_n = self.command_watch.check(self.arm)
        if safe_grip_n is not None:
            world.command_grip_force(safe_grip_n)
        target = self.setpoint.sample(world.time_s)
        if target is not None:
            world.command_pose(*target)
        world.step()
        force, torque = world.wrist_wrench_raw()
        self.raw_msg.header.stamp = stamp_of(world.time_s)
        _wrench(self.raw_msg, force, torque)
        self.pub["raw"].publish(self.raw_msg)

    def publish_100hz(self, stamp) -> bool:
        """Publish the 100 Hz topics; return whether the rod is dropped."""
        world = self.world
        pose = ros.PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "world"
        set_pose(pose.pose, *world.gripping_point_pose())
        self.pub["pose"].publish(pose)
        for side, force in zip(("left", "right"), world.fingertip_forces()):
            message = ros.WrenchStamped()
            message.header.stamp = stamp
            message.header.frame_id = self.frame(f"l_gripper_{side[0]}_tip_frame")  # URDF link
            _wrench(message, force, np.zeros(3))
            self.pub[side].publish(message)
        arm_joints, finger_joints = world.arm_joint_states(), world.gripper_joint_states()
        # /joint_states carries every joint (robot_state_publisher reads only it)
        every_joint = tuple(list(a) + list(f) for a, f in zip(arm_joints, finger_joints))
        for key, (names, position, velocity, effort) in (
                ("joints", every_joint), ("gripper_joints", finger_joints)):
            js = ros.JointState(name=list(names), position=[float(v) for v in position],
                                velocity=[float(v) for v in velocity],
                                effort=[float(v) for v in effort])
            js.header.stamp = stamp
            self.pub[key].publish(js)
        truth = world.ground_truth()
        for key, angle, length in (("truth", truth.theta_rad, truth.l_m),
                                   ("axis", truth.axis_theta_rad, truth.l_m)):
            message = ros.PoseStamped()
            message.header.stamp, message.header.frame_id = stamp, self.frame("grasp_task")
            message.pose.position.x, message.pose.position.y = contact_vector_from_state(
                length, angle)
            (message.pose.orientation.x, message.pose.orientation.y, message.pose.orientation.z,
             message.pose.orientation.w) = quat_from_yaw_about_z(angle)
            self.pub[key].publish(message)
        contact = ros.WrenchStamped()
        contact.header.stamp, contact.header.frame_id = stamp, self.frame("surface_task")
        _wrench(contact, truth.contact_force, np.zeros(3))
        self.pub["contact"].publish(contact)
        self.pub["dropped"].publish(ros.Bool(data=bool(truth.object_dropped)))
        return bool(truth.object_dropped)
