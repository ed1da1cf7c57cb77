"""open_loop_baseline (100 Hz): the open-loop baseline of `prehensile-push evaluate` (issue 10).

Replaces the estimator, planner, grasp and admittance controllers; the bridge and the F/T
compensator are unchanged. The path is computed once, before anything moves, from the nominal
start (parameters ``nominal_l_m``, ``nominal_theta_deg``: the scenario's, not a trial's draw) and
the goal, by core.open_loop; the grip is held at the primitive's N_min. No force feedback and no
estimate: the compensated wrench is only the sign that the compensator's start-up calibration has
finished (it publishes nothing before), its values are not read.

    in   /task/goal            geometry_msgs/PoseStamped   latched goal (interfaces.encode_goal)
         /arm/pose             geometry_msgs/PoseStamped   gripping point, world (the start g₀)
         /surface/pose         geometry_msgs/PoseStamped   latched surface frame
         /wrist_ft/wrench      geometry_msgs/WrenchStamped calibration finished (not read)
    out  /arm/pose_command     geometry_msgs/PoseStamped   the planned path, world
         /gripper/force_command std_msgs/Float64           N_min
         /task/status          std_msgs/String (latched)   waiting | executing | done | failed
"""

import math
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core.open_loop import plan_open_loop
from prehensile_push.interfaces import WRENCH_QOS, TaskStatus, decode_goal
from prehensile_push.nodes.task_geometry import TaskGeometry
from prehensile_push.ros.convert import pose_arrays, set_pose
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.runner import run_node

PARAMS = [
    Param("rate_hz", 100.0, "command rate [Hz]", 1.0, 1000.0, live=False),
    Param("primitive", "P1", "S | P1 | P2 | P1+2: whose hand map, speeds and N_min", live=False),
    Param(
        "nominal_l_m",
        0.156,
        "nominal start l₀ the path is planned from [m]",
        0.01,
        1.0,
        live=False,
    ),
    Param(
        "nominal_theta_deg",
        0.0,
        "nominal start θ₀ the path is planned from [deg]",
        -85.0,
        85.0,
        live=False,
    ),
]


class OpenLoopBaselineNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("open_loop_baseline", **kwargs)
        self.p = declare(self, PARAMS)
        if self.p["primitive"] not in ("S", "P1", "P2", "P1+2"):
            raise ros.ParameterError(
                f"node 'open_loop_baseline', parameter 'primitive': "
                f"'{self.p['primitive']}' is not one of S, P1, P2, P1+2"
            )
        self.geometry = TaskGeometry(on_error=self.get_logger().error)
        self.goal = None
        self.start_pose = None  # the first /arm/pose: g₀ and the orientation held throughout
        self.calibrated = False
        self.plan = None
        self.t0_ns = None
        self.phase = None
        self.command = ros.PoseStamped()
        self.command.header.frame_id = "world"
        self.pose_pub = self.create_publisher(ros.PoseStamped, "arm/pose_command", 10)
        self.grip_pub = self.create_publisher(ros.Float64, "gripper/force_command", 10)
        self.status_pub = self.create_publisher(ros.String, "task/status", ros.qos_profile_latched)
        self.create_subscription(
            ros.PoseStamped, "task/goal", self.on_goal, ros.qos_profile_latched
        )
        self.create_subscription(ros.PoseStamped, "arm/pose", self.on_arm_pose, 10)
        self.create_subscription(
            ros.PoseStamped, "surface/pose", self.geometry.on_surface, ros.qos_profile_latched
        )
        self.create_subscription(ros.WrenchStamped, "wrist_ft/wrench", self.on_wrench,
                                 WRENCH_QOS)
        self.create_timer(1.0 / self.p["rate_hz"], self.step)
        self._status("waiting", "")

    def _status(self, phase: str, reason: str) -> None:
        if phase == self.phase:
            return
        self.phase = phase
        status = TaskStatus(
            phase=phase,
            primitive=self.p["primitive"],
            reason=reason,
            plan=(self.p["primitive"],),
            step=0,
        )
        self.status_pub.publish(ros.String(data=status.encode()))
        if phase in ("done", "failed"):
            (self.get_logger().info if phase == "done" else self.get_logger().error)(
                f"task {phase}: {reason}"
            )

    def on_goal(self, message) -> None:
        self.goal = decode_goal(message)

    def on_arm_pose(self, message) -> None:
        if self.start_pose is None:
            self.start_pose = pose_arrays(message.pose)
        self.geometry.on_arm_pose(message)

    def on_wrench(self, _message) -> None:
        self.calibrated = True

    def step(self) -> None:
        if self.phase == "done":
            # keep the command streams alive at the end (the robot side times out on silence)
            self.pose_pub.publish(self.command)
            self.grip_pub.publish(ros.Float64(data=float(self.plan.grip_n)))
            return
        if self.phase == "failed":
            return
        if self.plan is None:
            if not (
                self.calibrated
                and self.geometry.ready
                and self.goal is not None
                and self.start_pose is not None
            ):
                return
            start_t = self.geometry.frame.point_to_task(self.start_pose[0])
            try:
                self.plan = plan_open_loop(
                    self.p["primitive"],
                    (float(start_t[0]), float(start_t[1])),
                    self.p["nominal_l_m"],
                    math.radians(self.p["nominal_theta_deg"]),
                    self.goal[0],
                    self.goal[1],
                )
            except ValueError as exc:
                return self._status("failed", str(exc))
            self.z_t = float(start_t[2])
            self.t0_ns = self.get_clock().now().nanoseconds
            self.get_logger().info(
                f"open-loop path of {len(self.plan.times_s)} points over "
                f"{self.plan.end_s:.1f} s, grip {self.plan.grip_n:.1f} N"
            )
            self._status("executing", "open loop")
        t = (self.get_clock().now().nanoseconds - self.t0_ns) * 1e-9
        xy = self.plan.at(t)
        self.command.header.stamp = self.get_clock().now().to_msg()
        set_pose(
            self.command.pose,
            self.geometry.frame.point_to_world(np.array([xy[0], xy[1], self.z_t])),
            self.start_pose[1],
        )
        self.pose_pub.publish(self.command)
        self.grip_pub.publish(ros.Float64(data=float(self.plan.grip_n)))
        if t >= self.plan.end_s:
            self._status("done", "open-loop path completed")


def main(args: list[str] | None = None) -> int:
    return run_node(OpenLoopBaselineNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
