"""sim_bridge: the PyBullet stand-in for the robot, on the package's topic contract.

    out  /clock                          rosgraph_msgs/Clock         1 kHz   sim time
         /wrist_ft/wrench_raw            geometry_msgs/WrenchStamped 1 kHz   ATI Mini45, frame l_force_torque_link
         /fingertips/{left,right}/wrench geometry_msgs/WrenchStamped 100 Hz  Optoforce, tip frames
         /gripper/joint_states, /joint_states  sensor_msgs/JointState 100 Hz
         /arm/pose                       geometry_msgs/PoseStamped   100 Hz  gripping point, world
         /surface/pose                   geometry_msgs/PoseStamped   latched the calibrated surface frame
         /sim/object_state_true          geometry_msgs/PoseStamped   100 Hz  ground truth (grasp_task convention;
                                                                             from the contact point while in contact)
         /sim/rod_axis_true              geometry_msgs/PoseStamped   100 Hz  the rod axis angle (orientation about ẑ)
         /sim/contact_force_true         geometry_msgs/WrenchStamped 100 Hz  table force on the rod, task frame
         /sim/object_dropped             std_msgs/Bool               100 Hz
    in   /arm/pose_command               geometry_msgs/PoseStamped   the gripping point's target, world
         /gripper/force_command          std_msgs/Float64            grip force [N]

The physics steps 1 ms per call of a 1 kHz timer on the node's (wall) clock: over DDS that paces
it to real time (the achieved real-time factor is logged); in the lockstep backend the clock is
virtual and the run goes as fast as the CPU allows. Ground truth is for tests and plots only.
"""
import math
import sys
import time
from pathlib import Path

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import contact_vector_from_state
from prehensile_push.interfaces import quat_from_yaw_about_z
from prehensile_push.ros.convert import all_finite, pose_arrays, set_pose
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import ERROR, OK, NodeDiagnostics
from prehensile_push.paths import scenario_file
from prehensile_push.ros.runner import run_node
from prehensile_push.scenarios import ScenarioError, load_scenario, parse_scenario

DEFAULT_SCENARIO = {"name": "default", "object": {"length_m": 0.30, "material": "wood"},
                    "initial": {"l_m": 0.16, "theta_deg": 0.0}, "primitive": "none"}

PARAMS = [
    Param("scenario", "", "scenario file or name in config/scenarios ('' = a wood rod held above the table)", live=False),
    Param("gui", False, "open the PyBullet window (needs a display)", live=False),
    Param("camera_dir", "", "if set, save PNG frames here (start, every camera_period_s, end)", live=False),
    Param("camera_period_s", 5.0, "period of saved camera frames [s]", 0.1, 3600.0, live=False),
    Param("seed", -1, "noise seed (-1: the scenario's)", -1, 2**31 - 1, live=False),
    Param("ati_noise_scale", 1.0, "ATI Mini45 white noise, × its published resolution (1σ)", 0.0, 100.0, live=False),
    Param("ati_drift_force_n", 0.005, "ATI slow drift, stationary σ of the force [N]", 0.0, 10.0, live=False),
    Param("ati_drift_torque_nm", 0.0002, "ATI slow drift, stationary σ of the torque [N·m]", 0.0, 1.0, live=False),
    Param("ati_drift_tau_s", 60.0, "ATI drift correlation time [s]", 0.1, 1e5, live=False),
]


class SetpointInterpolator:
    """Linear interpolation of pose commands between their arrivals, as a real-time Cartesian
    controller does with set points that come slower than it runs (100 Hz → 1 kHz).

    Measured in this simulator: feeding the 100 Hz steps straight to the 1 kHz arm shook the
    gripper so hard that the wrist sensor saw inertial forces of 10–80 N (std) against 0.1–0.8 N
    with interpolation — far above the 0.75 N the pivoting primitives regulate. The cost is one
    command period of delay (10 ms at 100 Hz)."""

    def __init__(self, min_period_s: float = 0.001, max_period_s: float = 0.05) -> None:
        self.min_period_s, self.max_period_s = min_period_s, max_period_s
        self.start = self.goal = None
        self.t0 = self.last_arrival = None
        self.period_s = 0.01

    def command(self, now_s: float, position: np.ndarray, quat: np.ndarray) -> None:
        current = self.sample(now_s)
        if self.last_arrival is not None:
            gap = now_s - self.last_arrival
            if gap > 0:  # arrival period, smoothed; bounded so a stall doesn't freeze the arm
                self.period_s = min(self.max_period_s, max(self.min_period_s, 0.8 * self.period_s + 0.2 * gap))
        self.last_arrival = now_s
        self.start = current if current is not None else (position, quat)
        if np.dot(self.start[1], quat) < 0.0:
            quat = -quat
        self.goal, self.t0 = (position, quat), now_s

    def sample(self, now_s: float):
        if self.goal is None:
            return None
        a = min(1.0, max(0.0, (now_s - self.t0) / self.period_s))
        position = self.start[0] + a * (self.goal[0] - self.start[0])
        quat = self.start[1] + a * (self.goal[1] - self.start[1])
        return position, quat / np.linalg.norm(quat)


def _wrench(message, force, torque) -> None:
    w = message.wrench
    w.force.x, w.force.y, w.force.z = (float(v) for v in force)
    w.torque.x, w.torque.y, w.torque.z = (float(v) for v in torque)


class SimBridgeNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("sim_bridge", **kwargs)
        self.p = declare(self, PARAMS)
        if self.get_clock().ros_time_is_active:
            raise ros.ParameterError("node 'sim_bridge', parameter 'use_sim_time': the bridge is the "
                                     "clock source and cannot itself use sim time")
        from .scenario_world import world_config
        from .world import SimWorld
        try:
            if self.p["scenario"]:
                self.scenario = load_scenario(scenario_file(self.p["scenario"]))
            else:
                self.scenario = parse_scenario(DEFAULT_SCENARIO, "default scenario")
        except ScenarioError as exc:
            raise ros.ParameterError(f"node 'sim_bridge', parameter 'scenario': {exc}") from None
        config = world_config(self.scenario)
        if self.p["seed"] >= 0:
            config.seed = self.p["seed"]
        ati = config.ati
        ati.noise_force_n = tuple(v * self.p["ati_noise_scale"] for v in ati.noise_force_n)
        ati.noise_torque_nm = tuple(v * self.p["ati_noise_scale"] for v in ati.noise_torque_nm)
        ati.drift_sigma_force_n = self.p["ati_drift_force_n"]
        ati.drift_sigma_torque_nm = self.p["ati_drift_torque_nm"]
        ati.drift_tau_s = self.p["ati_drift_tau_s"]
        self.world = SimWorld(config, gui=self.p["gui"])
        self.step_count = 0
        self.clock_msg = ros.ClockMsg()
        self.raw_msg = ros.WrenchStamped()
        self.raw_msg.header.frame_id = "l_force_torque_link"
        self.pub = {
            "clock": self.create_publisher(ros.ClockMsg, "/clock", 10),
            "raw": self.create_publisher(ros.WrenchStamped, "/wrist_ft/wrench_raw", ros.QoSProfile(
                depth=20, reliability=ros.ReliabilityPolicy.BEST_EFFORT)),
            "left": self.create_publisher(ros.WrenchStamped, "/fingertips/left/wrench", ros.qos_profile_sensor_data),
            "right": self.create_publisher(ros.WrenchStamped, "/fingertips/right/wrench", ros.qos_profile_sensor_data),
            "gripper_joints": self.create_publisher(ros.JointState, "/gripper/joint_states", 10),
            "joints": self.create_publisher(ros.JointState, "/joint_states", 10),
            "pose": self.create_publisher(ros.PoseStamped, "/arm/pose", 10),
            "surface": self.create_publisher(ros.PoseStamped, "/surface/pose", ros.qos_profile_latched),
            "truth": self.create_publisher(ros.PoseStamped, "/sim/object_state_true", 10),
            "axis": self.create_publisher(ros.PoseStamped, "/sim/rod_axis_true", 10),
            "contact": self.create_publisher(ros.WrenchStamped, "/sim/contact_force_true", 10),
            "dropped": self.create_publisher(ros.Bool, "/sim/object_dropped", 10),
        }
        self.create_subscription(ros.PoseStamped, "/arm/pose_command", self.on_pose_command, 10)
        self.create_subscription(ros.Float64, "/gripper/force_command", self.on_grip_command, 10)
        self.bad_commands = 0
        self.max_catch_up = 10
        self.setpoint = SetpointInterpolator()
        self.wall_start = time.monotonic()
        self.next_rtf_report = 5.0
        self.next_camera = 0.0
        self.camera_dir = Path(self.p["camera_dir"]) if self.p["camera_dir"] else None
        self._publish_surface()
        self.get_logger().info(
            f"scenario '{self.scenario.name}': {self.scenario.material.preset or 'custom'} rod "
            f"{self.scenario.length_m * 100:.0f} cm at l = {self.scenario.initial_l_m * 100:.1f} cm, "
            f"θ = {math.degrees(self.scenario.initial_theta_rad):.1f}°, table μ = {self.scenario.surface_mu}")
        self.create_timer(self.world.dt_s, self.on_timer)
        self.diagnostics = NodeDiagnostics(self, {"physics step": 1.0 / self.world.dt_s})
        self.diagnostics.set_state(OK, "simulating")
        self.clock_start_ns: int | None = None

    # -- commands ----------------------------------------------------------------------------
    def on_pose_command(self, message) -> None:
        position, quat = pose_arrays(message.pose)
        if not all_finite(position, quat) or np.linalg.norm(quat) < 0.5:
            self.bad_commands += 1
            self.get_logger().warning("ignored a non-finite pose command", throttle_duration_sec=1.0)
            return
        self.setpoint.command(self.world.time_s, position, quat / np.linalg.norm(quat))

    def on_grip_command(self, message) -> None:
        if not math.isfinite(message.data):
            self.bad_commands += 1
            self.get_logger().warning("ignored a non-finite grip command", throttle_duration_sec=1.0)
            return
        self.world.command_grip_force(float(message.data))

    # -- 1 kHz -------------------------------------------------------------------------------
    def _stamp(self):
        return ros.Time(nanoseconds=int(round(self.world.time_s * 1e9))).to_msg()

    def _publish_surface(self) -> None:
        message = ros.PoseStamped()
        message.header.stamp, message.header.frame_id = self._stamp(), "world"
        set_pose(message.pose, *self.world.surface_pose())
        self.pub["surface"].publish(message)

    def on_timer(self) -> None:
        """Step the physics until sim time has caught up with the node's clock.

        Over DDS the clock is wall time and a 1 kHz Python timer is late now and then (sleep
        granularity, the other processes); without catching up, sim time would fall behind wall
        time. At most ``max_catch_up`` steps per call, so an overloaded machine slows the
        simulation (the real-time factor in the log drops) instead of freezing it. In lockstep the
        clock is virtual and this is always exactly one step."""
        now = self.get_clock().now().nanoseconds
        if self.clock_start_ns is None:
            self.clock_start_ns = now - int(self.world.dt_s * 1e9)
        due = int((now - self.clock_start_ns) // int(self.world.dt_s * 1e9))
        for _ in range(max(1, min(due - self.step_count, self.max_catch_up))):
            self.step()
        if due - self.step_count > self.max_catch_up:  # hopelessly behind: stop trying to catch up
            self.clock_start_ns = now - int(self.step_count * self.world.dt_s * 1e9)

    def step(self) -> None:
        world = self.world
        target = self.setpoint.sample(world.time_s)
        if target is not None:
            world.command_pose(*target)
        world.step()
        self.step_count += 1
        self.diagnostics.count("physics step")
        stamp = self._stamp()
        force, torque = world.wrist_wrench_raw()
        self.raw_msg.header.stamp = stamp
        _wrench(self.raw_msg, force, torque)
        self.pub["raw"].publish(self.raw_msg)
        if self.step_count % 10 == 0:
            self._publish_100hz(stamp)
        self.clock_msg.clock = stamp
        self.pub["clock"].publish(self.clock_msg)  # after the data of this instant
        self._housekeeping()

    def _publish_100hz(self, stamp) -> None:
        world = self.world
        pose = ros.PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "world"
        set_pose(pose.pose, *world.gripping_point_pose())
        self.pub["pose"].publish(pose)
        for side, force in zip(("left", "right"), world.fingertip_forces()):
            message = ros.WrenchStamped()
            message.header.stamp, message.header.frame_id = stamp, f"l_gripper_{side[0]}_finger_tip"
            _wrench(message, force, np.zeros(3))
            self.pub[side].publish(message)
        for key, (names, position, velocity, effort) in (
                ("joints", world.arm_joint_states()), ("gripper_joints", world.gripper_joint_states())):
            js = ros.JointState(name=list(names), position=[float(v) for v in position],
                                velocity=[float(v) for v in velocity], effort=[float(v) for v in effort])
            js.header.stamp = stamp
            self.pub[key].publish(js)
        truth = world.ground_truth()
        for key, angle, length in (("truth", truth.theta_rad, truth.l_m),
                                   ("axis", truth.axis_theta_rad, truth.l_m)):
            message = ros.PoseStamped()
            message.header.stamp, message.header.frame_id = stamp, "grasp_task"
            message.pose.position.x, message.pose.position.y = contact_vector_from_state(
                length, angle)
            (message.pose.orientation.x, message.pose.orientation.y, message.pose.orientation.z,
             message.pose.orientation.w) = quat_from_yaw_about_z(angle)
            self.pub[key].publish(message)
        contact = ros.WrenchStamped()
        contact.header.stamp, contact.header.frame_id = stamp, "surface_task"
        _wrench(contact, truth.contact_force, np.zeros(3))
        self.pub["contact"].publish(contact)
        self.pub["dropped"].publish(ros.Bool(data=bool(truth.object_dropped)))
        if truth.object_dropped and self.diagnostics.level != ERROR:
            self.diagnostics.set_state(ERROR, "the rod was dropped")

    def _housekeeping(self) -> None:
        sim_s = self.world.time_s
        if sim_s >= self.next_rtf_report:
            wall = time.monotonic() - self.wall_start
            self.get_logger().info(f"sim {sim_s:.1f} s, real-time factor {sim_s / max(wall, 1e-9):.2f}")
            self.next_rtf_report += 5.0
        if self.camera_dir is not None and sim_s >= self.next_camera:
            self.save_frame(f"t{sim_s:06.2f}")
            self.next_camera += self.p["camera_period_s"]

    def save_frame(self, label: str) -> None:
        if self.camera_dir is None:
            return
        self.camera_dir.mkdir(parents=True, exist_ok=True)
        self.world.save_camera_png(str(self.camera_dir / f"{label}.png"))

    def destroy_node(self) -> None:
        try:
            self.save_frame("final")
            self.world.close()
        finally:
            super().destroy_node()


def main(args: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if args is None else args)
    if "--gui" in argv:  # `prehensile-push run sim_bridge --gui` as a shorthand for -p gui:=true
        argv.remove("--gui")
        argv += ["--ros-args", "-p", "gui:=true"]
    return run_node(SimBridgeNode, argv)


if __name__ == "__main__":
    sys.exit(main())
