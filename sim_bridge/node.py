"""sim_bridge: the PyBullet stand-in for the robot, on the package's topic contract.

Topic names are relative (the node's namespace, or ``<arm>/…`` for each of ``arms``: one world
per arm, see arm_channel.py); ``/clock`` is global. Per arm:

    out  /clock                          rosgraph_msgs/Clock         1 kHz   sim time
         /wrist_ft/wrench_raw            geometry_msgs/WrenchStamped 1 kHz
             ATI Mini45, frame l_force_torque_link
         /fingertips/{left,right}/wrench geometry_msgs/WrenchStamped 100 Hz  Optoforce, tip frames
         /gripper/joint_states, /joint_states  sensor_msgs/JointState 100 Hz
             (the fingers only; the arm and the fingers, for robot_state_publisher)
         /arm/pose                       geometry_msgs/PoseStamped   100 Hz  gripping point, world
         /surface/pose                   geometry_msgs/PoseStamped   latched
             the calibrated surface frame
         /sim/object_state_true          geometry_msgs/PoseStamped   100 Hz
             ground truth (grasp_task convention; from the contact point while in contact)
         /sim/rod_axis_true              geometry_msgs/PoseStamped   100 Hz
             the rod axis angle (orientation about ẑ)
         /sim/contact_force_true         geometry_msgs/WrenchStamped 100 Hz
             table force on the rod, task frame
         /sim/object_dropped             std_msgs/Bool               100 Hz
         /sim/surface_pose_true          geometry_msgs/PoseStamped   latched
             the true surface (scoring only)
         /robot_description, /tf, /tf_static, /markers   for RViz/Foxglove (viz_outputs.py)
    in   /arm/pose_command               geometry_msgs/PoseStamped
             the gripping point's target, world
         /gripper/force_command          std_msgs/Float64            grip force [N]

The robot side's own command timeouts (as a gripper driver and a Cartesian controller keep):
no grip command for ``grip_timeout_s`` → grip ``max(last, safe_grip_force_n)``; no pose command
for ``pose_timeout_s`` → the arm holds its last target (arm_channel.CommandWatch).

Also ``/diagnostics`` (1 Hz). The physics steps 1 ms per call of a 1 kHz timer on the node's
(wall) clock: over DDS that paces it to real time (the achieved real-time factor is logged); in
the lockstep backend the clock is virtual and the run goes as fast as the CPU allows. Ground truth
is for tests and plots only.
"""
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import prehensile_push.ros as ros
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import ERROR, OK, NodeDiagnostics
from prehensile_push.paths import scenario_file
from prehensile_push.ros.runner import run_node
from prehensile_push.scenarios import ScenarioError, load_scenario, parse_scenario

from .arm_channel import ArmChannel
from .config import AtiConfig

DEFAULT_SCENARIO = {"name": "default", "object": {"length_m": 0.30, "material": "wood"},
                    "initial": {"l_m": 0.16, "theta_deg": 0.0}, "primitive": "none"}

PARAMS = [
    Param("scenario", "",
          "scenario file or name in config/scenarios ('' = a wood rod held above the table)",
          live=False),
    Param("gui", False, "open the PyBullet window (needs a display)", live=False),
    Param("camera_dir", "",
          "if set, save PNG frames here (start, every camera_period_s, end)", live=False),
    Param("camera_period_s", 5.0, "period of saved camera frames [s]", 0.1, 3600.0, live=False),
    Param("seed", -1, "noise seed (-1: the scenario's)", -1, 2**31 - 1, live=False),
    Param("ati_noise_scale", 1.0, "ATI Mini45 white noise, × its published resolution (1σ)",
          0.0, 100.0, live=False),
    # the simulator's own defaults (sim_bridge/config.py AtiConfig; sources in the README)
    Param("ati_drift_force_n", 0.05, "ATI slow drift, stationary σ of the force [N]", 0.0, 10.0,
          live=False),
    Param("ati_drift_torque_nm", 0.002, "ATI slow drift, stationary σ of the torque [N·m]", 0.0,
          1.0, live=False),
    Param("ati_drift_tau_s", 60.0, "ATI drift correlation time [s]", 0.1, 1e5, live=False),
    Param("grip_friction_scale", 1.0,
          "× the material's fingertip friction (μ_g and the torsional μ_t): "
          "a trial's friction draw (prehensile-push evaluate)", 0.1, 10.0, live=False),
    Param("grip_timeout_s", 0.08, "no grip command for this long (wall clock and sim time) → "
          "the safe grip (0: off) [s]", 0.0, 10.0),
    Param("safe_grip_force_n", 120.0, "the grip [N] on a silent grip-command stream (at least the "
          "last command; default: the pivots' N_max, the rigid grasp)", 0.5, 200.0),
    Param("pose_timeout_s", 0.05, "no pose command for this long (wall clock and sim time) → "
          "hold the last target, reported (0: off) [s]", 0.0, 10.0),
    Param("arms", "", "comma-separated arm namespaces, each its own world and topics under "
          "<arm>/… (e.g. 'left_arm,right_arm'; '' = one arm in the node's namespace)",
          live=False),
    Param("viz_rate_hz", 10.0, "rate of /tf (links, truth frames) and the markers, in sim time "
          "[Hz] (0: off; the URDF and /tf_static are published at start either way)", 0.0,
          100.0, live=False),
    Param("clock_rate_hz", 1000.0, "rate of /clock in sim time [Hz]: every physics step at "
          "1000 (the 1 kHz wrench's own stamps are its time either way); lower wakes every "
          "sim-time node less often (Gazebo's gazebo_ros_init publishes 10 Hz by default), but "
          "a sim-time timer fires only on a /clock sample, so keep it a multiple of the nodes' "
          "timer rates (100 Hz)", 10.0, 1000.0, live=False),
    Param("publish_link_tf", True, "publish the links' /tf from the joint states (set false "
          "where robot_state_publisher runs on /robot_description and /joint_states)",
          live=False),
]


class SimBridgeNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("sim_bridge", **kwargs)
        self.p = declare(self, PARAMS)
        if self.get_clock().ros_time_is_active:
            raise ros.ParameterError("node 'sim_bridge', parameter 'use_sim_time': the bridge is "
                                     "the clock source and cannot itself use sim time")
        from .scenario_world import world_config
        from .world import SimWorld
        try:
            if self.p["scenario"]:
                self.scenario = load_scenario(scenario_file(self.p["scenario"]))
            else:
                self.scenario = parse_scenario(DEFAULT_SCENARIO, "default scenario")
        except ScenarioError as exc:
            raise ros.ParameterError(f"node 'sim_bridge', parameter 'scenario': {exc}") from None
        ati = AtiConfig(drift_sigma_force_n=self.p["ati_drift_force_n"],
                        drift_sigma_torque_nm=self.p["ati_drift_torque_nm"],
                        drift_tau_s=self.p["ati_drift_tau_s"])
        ati.noise_force_n = tuple(v * self.p["ati_noise_scale"] for v in ati.noise_force_n)
        ati.noise_torque_nm = tuple(v * self.p["ati_noise_scale"] for v in ati.noise_torque_nm)
        config = world_config(self.scenario, ati)  # the scenario's `sensor:` overrides these
        if self.p["grip_friction_scale"] != 1.0:
            from .config import MATERIALS
            base, k = config.material_preset(), self.p["grip_friction_scale"]
            config.material = f"{config.material}*{k:g}"
            MATERIALS[config.material] = replace(base, tip_mu_g=base.tip_mu_g * k,
                                                 torsion_coeff=base.torsion_coeff * k)
        if self.p["seed"] >= 0:
            config.seed = self.p["seed"]
        arms = [a.strip() for a in self.p["arms"].split(",") if a.strip()] or [""]
        if len(set(arms)) != len(arms) or any(not a.replace("_", "").isalnum()
                                              for a in arms if a):
            raise ros.ParameterError(f"node 'sim_bridge', parameter 'arms': {self.p['arms']!r} "
                                     "must be distinct names of letters, digits and '_'")
        self.arms = []
        from .scenario_world import ProgressTriggers
        # per arm: the perturbations started by progress (scenario at_progress)
        self.triggers = []
        for index, arm in enumerate(arms):
            arm_config = config if index == 0 else replace(config, seed=config.seed + index)
            world = SimWorld(arm_config, gui=self.p["gui"] and index == 0)
            self.arms.append(ArmChannel(self, world, arm))
            self.triggers.append(ProgressTriggers(self.scenario))
        self.world = self.arms[0].world  # the first arm's world: camera, clock, GUI
        self.step_count = 0
        self.clock_msg = ros.ClockMsg()
        self.clock_pub = self.create_publisher(ros.ClockMsg, "/clock", 10)
        self.clock_every = max(1, round(1.0 / (self.p["clock_rate_hz"] * self.world.dt_s)))
        self.max_catch_up = 10
        self.wall_start = time.monotonic()
        self.next_rtf_report = 5.0
        self.next_camera = 0.0
        self.camera_dir = Path(self.p["camera_dir"]) if self.p["camera_dir"] else None
        from .viz_outputs import BridgeViz
        self.viz = BridgeViz(self, self.arms, self.p["publish_link_tf"])
        # in physics steps; 0: off
        self.viz_every = (max(1, round(1.0 / (self.p["viz_rate_hz"] * self.world.dt_s)))
                          if self.p["viz_rate_hz"] > 0.0 else 0)
        self._publish_surface()
        self.viz.publish_latched(self._stamp())
        self.get_logger().info(
            f"scenario '{self.scenario.name}': {self.scenario.material.preset or 'custom'} rod "
            f"{self.scenario.length_m * 100:.0f} cm at "
            f"l = {self.scenario.initial_l_m * 100:.1f} cm, "
            f"θ = {math.degrees(self.scenario.initial_theta_rad):.1f}°, "
            f"table μ = {self.scenario.surface_mu}")
        self.create_timer(self.world.dt_s, self.on_timer)
        self.diagnostics = NodeDiagnostics(self, {"physics step": 1.0 / self.world.dt_s})
        self.diagnostics.set_state(OK, "simulating")
        self.clock_start_ns: int | None = None

    # -- 1 kHz -------------------------------------------------------------------------------
    def _stamp(self):
        return self._stamp_at(self.world.time_s)

    @staticmethod
    def _stamp_at(time_s: float):
        return ros.Time(nanoseconds=int(round(time_s * 1e9))).to_msg()

    def _publish_surface(self) -> None:
        for arm in self.arms:
            arm.publish_surface(self._stamp())

    def on_timer(self) -> None:
        """Step the physics until sim time has caught up with the node's clock.

        Over DDS the clock is wall time and a 1 kHz Python timer is late now and then (sleep
        granularity, the other processes); without catching up, sim time would fall behind wall
        time. At most ``max_catch_up`` steps per call, so an overloaded machine slows the
        simulation (the real-time factor in the log drops) instead of freezing it. In lockstep the
        clock is virtual and this is always exactly one step.
        """
        now = self.get_clock().now().nanoseconds
        if self.clock_start_ns is None:
            self.clock_start_ns = now - int(self.world.dt_s * 1e9)
        due = int((now - self.clock_start_ns) // int(self.world.dt_s * 1e9))
        for _ in range(max(1, min(due - self.step_count, self.max_catch_up))):
            self.step()
        # hopelessly behind: stop trying to catch up
        if due - self.step_count > self.max_catch_up:
            self.clock_start_ns = now - int(self.step_count * self.world.dt_s * 1e9)

    def step(self) -> None:
        for arm in self.arms:
            arm.step(self._stamp_at)
        self.step_count += 1
        self.diagnostics.count("physics step")
        stamp = self._stamp()
        if self.step_count % 10 == 0:
            self._progress_triggers()
            dropped = [arm.arm or "the" for arm in self.arms if arm.publish_100hz(stamp)]
            if dropped and self.diagnostics.level != ERROR:
                self.diagnostics.set_state(ERROR, f"{', '.join(dropped)} rod was dropped")
        if self.viz_every and self.step_count % self.viz_every == 0:
            self.viz.publish(stamp)
        if self.step_count % self.clock_every == 0:
            self.clock_msg.clock = stamp
            self.clock_pub.publish(self.clock_msg)  # after the data of this instant
        self._housekeeping()

    def _progress_triggers(self) -> None:
        for arm, triggers in zip(self.arms, self.triggers):
            if triggers.pending:
                for index, t, progress in triggers.update(arm.world, arm.world.ground_truth()):
                    self.get_logger().info(
                        f"{arm.arm or 'the'} rod: perturbation {index} started at "
                        f"t = {t:.2f} s, progress {progress:.2f}")

    def _housekeeping(self) -> None:
        sim_s = self.world.time_s
        if sim_s >= self.next_rtf_report:
            wall = time.monotonic() - self.wall_start
            self.get_logger().info(
                f"sim {sim_s:.1f} s, real-time factor {sim_s / max(wall, 1e-9):.2f}")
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
            for arm in self.arms:
                arm.world.close()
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
