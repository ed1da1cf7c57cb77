"""admittance_controller (100 Hz): force control along the surface normal, pose along the surface.

    in   /wrist_ft/wrench        geometry_msgs/WrenchStamped  compensated, sensor frame (1 kHz)
         /arm/pose               geometry_msgs/PoseStamped    gripping point, world
         /surface/pose           geometry_msgs/PoseStamped    latched surface frame (+z = normal)
         /planner/pose_desired   geometry_msgs/PoseStamped    desired gripping-point pose, world
         /planner/twist_desired  geometry_msgs/TwistStamped   (ẋ_d, ẏ_d) in the task frame [m/s]
         /planner/wrench_desired geometry_msgs/WrenchStamped  f_d,y in the task frame [N]
    out  /arm/pose_command       geometry_msgs/PoseStamped    for the arm's Cartesian controller

Along ŷ the core's damping-control admittance (K = 0, D = −f_d,y/ẏ_d) turns the force error
into ẏ_r; along x̂ and ẑ and in orientation the command is the planner's desired pose. Safe holds
(the reference is frozen where it is, never sent below the minimum clearance): a wrench older
than ``wrench_timeout_s`` or NaN, planner set points older than ``planner_timeout_s``, ẏ_d = 0
(the planner's stop). Nothing is commanded before the first complete set of inputs. The wrench
and the set points are also watched on the wall clock (nodes/watchdog.py): when sim time stops
with the bridge, the hold is sent from a wall-clock timer.

/diagnostics carries ``wrench_to_command latency p50/p99/max [ms]``: from the stamp of the newest
wrench sample a command used (the sensor's sample time, kept by ft_compensator) to the command's
publish time, on the node's clock, since the start.
"""
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import AdmittanceController, AdmittanceParams
from prehensile_push.nodes import inputs
from prehensile_push.nodes.task_geometry import (
    MOUNT_PARAMS, FilteredPlanarWrench, TaskGeometry, mount_from,
)
from prehensile_push.nodes.watchdog import WATCHDOG_PARAM, WallWatchdog
from prehensile_push.ros.convert import all_finite, pose_arrays, set_pose
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import OK, WARN, NodeDiagnostics
from prehensile_push.ros.runner import run_node

#: The latency in /diagnostics: the newest wrench sample's stamp to the command's publish time.
WRENCH_TO_COMMAND = "wrench_to_command"

PARAMS = [
    Param("rate_hz", 100.0, "control rate [Hz]", 10.0, 1000.0, live=False),
    Param("filter_gamma_per_s", 30.0,
          "wrench low-pass bandwidth γ [1/s] (thesis 5.1: 3, which lags the force loop into a "
          "limit cycle)", 0.1, 500.0, live=False),
    Param("min_clearance_m", 0.02,
          "the gripping point is never commanded lower than this above the surface [m]",
          0.0, 0.5),
    Param("max_speed_m_per_s", 0.1, "limit on |ẏ_r| [m/s]", 0.001, 1.0),
    Param("virtual_mass_kg", 0.0, "virtual mass M of the admittance (0: pure damping) [kg]",
          0.0, 100.0),
    Param("wrench_timeout_s", 0.05, "hold the pose when the wrench is older than this [s]",
          0.001, 5.0),
    Param("planner_timeout_s", 0.5,
          "hold the pose when the planner's set points are older than this [s]", 0.01, 60.0),
    WATCHDOG_PARAM,
    *MOUNT_PARAMS,
]


class AdmittanceControllerNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("admittance_controller", **kwargs)
        self.p = declare(self, PARAMS)
        self.geometry = TaskGeometry(mount_from(self.get_name(), self.p),
                                     on_error=self.get_logger().error)
        self.wrench = FilteredPlanarWrench(self.geometry, self.p["filter_gamma_per_s"],
                                           components=(1,))
        self.controller: AdmittanceController | None = None
        self.desired_pose = None
        self.desired_twist = None
        self.desired_wrench = None
        self.desired_ns = {"pose": None, "twist": None, "wrench": None}
        self.period_s = 1.0 / self.p["rate_hz"]
        self.hold_reason: str | None = None
        self.last_step_ns: int | None = None
        self.command = ros.PoseStamped()
        self.command.header.frame_id = "world"
        self.pub = self.create_publisher(ros.PoseStamped, "arm/pose_command", 10)
        self.watchdog = WallWatchdog(self, self._hold, self.period_s)
        wrench_in = self.watchdog.watch("wrench", lambda: self.p["watchdog_timeout_s"],
                                        self.wrench.on_wrench)
        inputs.compensated_wrench(self, wrench_in, self.p["sensor_frame_id"])
        inputs.arm_pose(self, self.geometry.on_arm_pose)
        inputs.surface_pose(self, self.geometry.on_surface)
        inputs.planner_set_point(self, ros.PoseStamped, "planner/pose_desired",
                                 lambda m: self._desired("pose", m))
        inputs.planner_set_point(self, ros.TwistStamped, "planner/twist_desired",
                                 lambda m: self._desired("twist", m))
        inputs.planner_set_point(self, ros.WrenchStamped, "planner/wrench_desired",
                                 lambda m: self._desired("wrench", m))
        self.planner_in = self.watchdog.watch("planner set points",
                                              lambda: self.p["planner_timeout_s"])
        self.create_timer(self.period_s, self.step)
        self.diagnostics = NodeDiagnostics(self, {"step": self.p["rate_hz"]})
        self.watchdog.diagnostics = self.diagnostics

    def _desired(self, kind: str, message) -> None:
        setattr(self, f"desired_{kind}", message)
        self.desired_ns[kind] = self.get_clock().now().nanoseconds
        self.planner_in()

    def _hold(self, reason: str) -> None:
        self.watchdog.note_hold(reason)
        if reason != self.hold_reason:
            self.get_logger().warning(f"holding pose: {reason}")
            self.hold_reason = reason
            self.diagnostics.set_state(WARN, f"holding pose: {reason}")
        if self.controller is not None:
            self._publish()

    def _publish(self) -> None:
        """Send the command; its latency counts from the stamp of the newest wrench it used."""
        now = self.get_clock().now()
        self.command.header.stamp = now.to_msg()
        self.pub.publish(self.command)
        self.diagnostics.latency(WRENCH_TO_COMMAND, self.wrench.age_s(now.nanoseconds))

    def step(self) -> None:
        self.diagnostics.count("step")
        self.watchdog.step_ran()
        now = self.get_clock().now().nanoseconds
        if self.last_step_ns is not None and now < self.last_step_ns:
            # the clock source restarted (a new simulated world): start again from where the
            # gripper is, not from a reference of the old time
            self.controller = None
        self.last_step_ns = now
        if not self.geometry.ready or self.desired_pose is None or self.desired_twist is None \
                or self.desired_wrench is None:
            return
        if self.wrench.age_s(now) > self.p["wrench_timeout_s"]:
            return self._hold("wrench is stale or missing")
        if any((now - t) * 1e-9 > self.p["planner_timeout_s"] for t in self.desired_ns.values()):
            return self._hold("planner set points are stale")
        silent = self.watchdog.stale_reason()
        if silent:
            return self._hold(silent)
        frame = self.geometry.frame
        gripper_t = self.geometry.gripper_in_task()
        if self.controller is None:
            start = max(gripper_t[1], self.p["min_clearance_m"])
            self.controller = AdmittanceController(
                AdmittanceParams(mass_kg=self.p["virtual_mass_kg"], damping_ns_per_m=1.0,
                                 y_min_m=self.p["min_clearance_m"],
                                 v_max_m_per_s=self.p["max_speed_m_per_s"]), start)
        position_d, quat_d = pose_arrays(self.desired_pose.pose)
        y_dot_d = self.desired_twist.twist.linear.y
        f_d = self.desired_wrench.wrench.force.y
        if not all_finite(position_d, quat_d, np.array([y_dot_d, f_d])):
            self.diagnostics.reject("non-finite planner set point")
            return self._hold("planner set points are not finite")
        desired_t = frame.point_to_task(position_d)
        f_y = float(self.wrench.value[0])
        hold = y_dot_d == 0.0 or f_d <= 0.0
        if y_dot_d > 0.0:  # lift off the surface (G): follow the planner's rate upwards
            out = self.controller.retreat(self.period_s, y_dot_d, float(desired_t[0]))
            hold = None
        elif not hold:
            self.controller.params = AdmittanceParams.damping_control(
                f_d, min(y_dot_d, -1e-6), y_min_m=self.p["min_clearance_m"],
                v_max_m_per_s=self.p["max_speed_m_per_s"], mass_kg=self.p["virtual_mass_kg"])
        if hold is not None:
            out = self.controller.step(self.period_s, f_y, min(y_dot_d, 0.0),
                                       float(desired_t[0]), hold=hold)
        target_t = np.array([out.x_r_m, out.y_r_m, desired_t[2]])
        if self.hold_reason is not None or self.diagnostics.level != OK:
            self.diagnostics.set_state(OK, "commanding")
        self.hold_reason = None
        self.watchdog.note_released()
        set_pose(self.command.pose, frame.point_to_world(target_t), quat_d)
        self._publish()


def main(args: list[str] | None = None) -> int:
    return run_node(AdmittanceControllerNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
