"""trajectory_planner (100 Hz): the thesis's task plan (4.1) — estimate, run primitives, hold.

    in   /object/state            geometry_msgs/PoseWithCovarianceStamped  the estimate
         /arm/pose, /surface/pose geometry_msgs/PoseStamped
         /task/goal               geometry_msgs/PoseStamped (grasp_task convention, latched):
                                  l_d = |position| (NaN position: l free), θ_d = rotation about ẑ
                                  (NaN quaternion: θ free)
    out  /planner/pose_desired    geometry_msgs/PoseStamped   world: x_d moves along x̂ for P2
         /planner/twist_desired   geometry_msgs/TwistStamped  task frame: (ẋ_d, ẏ_d) [m/s]
         /planner/wrench_desired  geometry_msgs/WrenchStamped task frame: force.y = f_d,y [N]
         /task/status             std_msgs/String, latched: JSON {phase, primitive, step, goal, reason, ...}

Phases: waiting (for inputs and a goal) → estimating (rigid grasp, descend along −ŷ with the
primitive's ẏ_d; the admittance stops at f_d,y; wait until σ < threshold for min_estimation_s)
→ executing (one primitive, or for ``auto`` the core's plan) → done | failed. The planner stops
the motion (ẏ_d = 0: the admittance holds) when the goal is reached, when it is overshot (failed,
with the reason), at the minimum clearance, on a stall (no progress for stall_timeout_s) and on
its own timeout; an unreachable goal is refused with the reason before anything moves.
"""
import math
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import (
    P12Switch, PlanStep, Primitive, ProcessModel, Progress, Unreachable, check_progress, default_params,
    plan_primitives, process_model_for, sideways_velocity,
)
from prehensile_push.interfaces import TaskStatus, decode_goal, decode_object_state
from prehensile_push.nodes.task_geometry import TaskGeometry
from prehensile_push.ros.convert import set_pose
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import ERROR, OK, WARN, NodeDiagnostics
from prehensile_push.ros.runner import run_node

PRIMITIVE_CHOICES = ("S", "P1", "P2", "P1+2", "auto", "none")

PARAMS = [
    Param("rate_hz", 100.0, "planner rate [Hz]", 1.0, 1000.0, live=False),
    Param("primitive", "auto", "S | P1 | P2 | P1+2 | auto (planned from the goal) | none (estimate, then hold)", live=False),
    Param("goal_l_m", math.nan, "goal l_d [m] if no /task/goal is published (NaN: free / wait for the topic)", live=False),
    Param("goal_theta_deg", math.nan, "goal θ_d [deg] if no /task/goal is published (NaN: free / wait for the topic)", live=False),
    Param("estimation_primitive", "P1", "whose f_d,y, ẏ_d are used while estimating when primitive is auto/none", live=False),
    Param("sigma_threshold_m2", 5e-6, "estimation has converged when σ of r̂_x is below this [m²]", 1e-12, 1.0),
    Param("min_estimation_s", 2.0, "estimate at least this long in contact before moving [s]", 0.0, 60.0),
    Param("min_clearance_m", 0.02, "stop (failed) when the gripping point comes this close to the surface [m]", 0.0, 0.5),
    Param("surface_mu", 0.21, "surface friction μ_s used to plan (thesis 5.3.3) [-]", 0.0, 2.0),
    Param("tolerance_l_m", 0.002, "goal reached when |l̂ − l_d| is below this [m]", 1e-5, 0.1),
    Param("tolerance_theta_deg", 1.0, "goal reached when |θ̂ − θ_d| is below this [deg]", 0.01, 30.0),
    Param("stop_tolerance_l_m", 0.0005, "stop S when |l̂ − l_d| is below this [m] (tighter than the goal's tolerance: the estimate has noise)", 1e-6, 0.1),
    Param("stop_tolerance_theta_deg", 0.3, "stop a pivot when |θ̂ − θ_d| is below this [deg]", 0.01, 30.0),
    Param("settle_s", 1.0, "also stop when within the goal's tolerance and the variable has not moved for this long [s]", 0.1, 60.0),
    Param("stall_timeout_s", 8.0, "failed when the primitive's variable has not moved for this long [s]", 0.5, 600.0),
    Param("timeout_s", 120.0, "failed when the task takes longer than this [s]", 1.0, 3600.0),
    Param("estimate_timeout_s", 0.2, "hold when the estimate is older than this [s]", 0.01, 10.0),
]


class TrajectoryPlannerNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("trajectory_planner", **kwargs)
        self.p = declare(self, PARAMS)
        for key in ("primitive", "estimation_primitive"):
            if self.p[key] not in PRIMITIVE_CHOICES or (key == "estimation_primitive" and self.p[key] in ("auto", "none")):
                raise ros.ParameterError(f"node 'trajectory_planner', parameter '{key}': "
                                         f"{self.p[key]!r} is not one of {PRIMITIVE_CHOICES}")
        self.geometry = TaskGeometry()
        self.estimate = None
        self.estimate_ns: int | None = None
        self.goal: tuple[float | None, float | None] | None = None
        self.phase = "waiting"
        self.reason = ""
        self.plan: list[PlanStep] = []
        self.step_index = 0
        self.switch: P12Switch | None = None
        self.start_ns: int | None = None
        self.contact_since_ns: int | None = None
        self.step_start: tuple[float, float] | None = None
        self.progress_ref: tuple[float, int] | None = None
        self.settle_ref: tuple[float, int] | None = None
        self.x_d = self.z_d = None
        self.orientation = None
        self.x_dot_d = 0.0
        self.last_status = ""
        self.process_model = ProcessModel.STATIC
        self.period_s = 1.0 / self.p["rate_hz"]
        self.pose_pub = self.create_publisher(ros.PoseStamped, "planner/pose_desired", 10)
        self.twist_pub = self.create_publisher(ros.TwistStamped, "planner/twist_desired", 10)
        self.wrench_pub = self.create_publisher(ros.WrenchStamped, "planner/wrench_desired", 10)
        self.diagnostics = NodeDiagnostics(self, {"step": self.p["rate_hz"]})
        self.status_pub = self.create_publisher(ros.String, "task/status", ros.qos_profile_latched)
        self.create_subscription(ros.PoseWithCovarianceStamped, "object/state", self.on_estimate, 10)
        self.create_subscription(ros.PoseStamped, "arm/pose", self.geometry.on_arm_pose, 10)
        self.create_subscription(ros.PoseStamped, "surface/pose", self.geometry.on_surface,
                                 ros.qos_profile_latched)
        self.create_subscription(ros.PoseStamped, "task/goal", self.on_goal, ros.qos_profile_latched)
        self.create_timer(self.period_s, self.tick)
        if math.isfinite(self.p["goal_l_m"]) or math.isfinite(self.p["goal_theta_deg"]):
            self.goal = (self.p["goal_l_m"] if math.isfinite(self.p["goal_l_m"]) else None,
                         math.radians(self.p["goal_theta_deg"]) if math.isfinite(self.p["goal_theta_deg"]) else None)
        self._publish_status()

    # -- inputs ------------------------------------------------------------------------------
    def on_estimate(self, message) -> None:
        self.estimate = message
        self.estimate_ns = self.get_clock().now().nanoseconds

    def on_goal(self, message) -> None:
        goal = decode_goal(message)
        if self.phase in ("waiting", "done", "failed"):
            self.goal = goal
            if self.phase != "waiting":  # a new goal after the end: run again from estimation
                self.phase, self.reason, self.plan = "estimating", "", []
            self.get_logger().info(f"goal: l_d = {goal[0]}, θ_d = "
                                   f"{None if goal[1] is None else round(math.degrees(goal[1]), 2)}°")
        else:
            self.get_logger().warning("a goal arrived while a task runs: ignored")

    def _state(self) -> tuple[float, float, float] | None:
        """(l̂ [m], θ̂ [rad], σ [m²]) from the latest estimate, or None."""
        if self.estimate is None:
            return None
        estimate = decode_object_state(self.estimate)
        if not estimate.finite:
            return None
        return estimate.l_m, estimate.theta_rad, float(estimate.variance_m2)

    # -- outputs -----------------------------------------------------------------------------
    def _active_primitive(self) -> Primitive | None:
        if self.phase == "executing" and self.step_index < len(self.plan):
            return self.plan[self.step_index].primitive
        name = self.p["primitive"]
        if name in ("auto", "none"):
            name = self.p["estimation_primitive"]
        return Primitive(name)

    def _publish_status(self, **extra) -> None:
        primitive = self._active_primitive()
        goal = {}
        if self.phase == "executing" and self.step_index < len(self.plan):
            step = self.plan[self.step_index]
            goal = {"goal_l_m": step.l_goal_m, "goal_theta_rad": step.theta_goal_rad,
                    "has_goal": True}
        text = TaskStatus(
            phase=self.phase, primitive=primitive.value if primitive else None,
            reason=self.reason, plan=tuple(s.primitive.value for s in self.plan),
            step=self.step_index, p1_phase=bool(self.switch and self.switch.in_p1),
            model=self.process_model.value, **goal, **extra).encode()
        if text != self.last_status:
            level = {"failed": ERROR, "waiting": WARN}.get(self.phase, OK)
            self.diagnostics.set_state(level, f"{self.phase}" + (f": {self.reason}" if self.reason
                                                                 else ""))
            self.status_pub.publish(ros.String(data=text))
            self.last_status = text
            self.get_logger().info(f"status: {text}")

    def _publish_set_points(self, x_dot_d: float, y_dot_d: float, f_d: float) -> None:
        frame = self.geometry.frame
        stamp = self.get_clock().now().to_msg()
        pose = ros.PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "world"
        gripper_t = self.geometry.gripper_in_task()
        set_pose(pose.pose, frame.point_to_world(np.array([self.x_d, gripper_t[1], self.z_d])),
                 self.orientation)
        twist = ros.TwistStamped()
        twist.header.stamp, twist.header.frame_id = stamp, frame_id(self, "surface_task")
        twist.twist.linear.x, twist.twist.linear.y = float(x_dot_d), float(y_dot_d)
        wrench = ros.WrenchStamped()
        wrench.header.stamp, wrench.header.frame_id = stamp, frame_id(self, "surface_task")
        wrench.wrench.force.y = float(f_d)
        self.pose_pub.publish(pose)
        self.twist_pub.publish(twist)
        self.wrench_pub.publish(wrench)

    def _end(self, phase: str, reason: str) -> None:
        self.phase, self.reason = phase, reason
        self.process_model = ProcessModel.STATIC
        (self.get_logger().info if phase == "done" else self.get_logger().error)(f"task {phase}: {reason}")

    # -- the plan ----------------------------------------------------------------------------
    def _make_plan(self, l_hat: float, theta_hat: float) -> bool:
        l_d, theta_d = self.goal
        l_d = l_hat if l_d is None else l_d
        theta_d = theta_hat if theta_d is None else theta_d
        name = self.p["primitive"]
        tol_l, tol_th = self.p["tolerance_l_m"], math.radians(self.p["tolerance_theta_deg"])
        if name == "none":
            self.plan = []
            return True
        if name == "auto":
            try:
                result = plan_primitives((l_hat, theta_hat), (l_d, theta_d), self.p["surface_mu"],
                                         l_tol_m=tol_l, theta_tol_rad=tol_th,
                                         min_clearance_m=self.p["min_clearance_m"])
            except ValueError as exc:
                result = Unreachable(str(exc))
            if isinstance(result, Unreachable):
                self._end("failed", f"goal unreachable: {result.reason}")
                return False
            self.plan = list(result.steps)
            return True
        primitive = Primitive(name)
        if primitive is Primitive.S and l_d >= l_hat:
            self._end("failed", f"goal unreachable: S only shortens l (l̂ = {l_hat * 100:.1f} cm, "
                                f"l_d = {l_d * 100:.1f} cm)")
            return False
        if primitive is Primitive.P1 and (theta_d * theta_hat <= 0 or abs(theta_d) <= abs(theta_hat)):
            self._end("failed", f"goal unreachable: P1 only increases |θ| on the same side "
                                f"(θ̂ = {math.degrees(theta_hat):.1f}°, θ_d = {math.degrees(theta_d):.1f}°)")
            return False
        if primitive is Primitive.P1_2 and theta_d == 0.0:
            self._end("failed", "goal unreachable: P1+2 needs θ_d ≠ 0")
            return False
        self.plan = [PlanStep(primitive, l_d if primitive is Primitive.S else l_hat,
                              theta_hat if primitive is Primitive.S else theta_d)]
        return True

    def _begin_step(self, l_hat: float, theta_hat: float) -> None:
        step = self.plan[self.step_index]
        self.step_start = (l_hat, theta_hat)
        self.progress_ref = self.settle_ref = None
        self.switch = P12Switch(default_params(step.primitive), step.theta_goal_rad) \
            if step.primitive is Primitive.P1_2 else None

    def _progress(self, step: PlanStep, l_hat: float, theta_hat: float, now: int) -> Progress:
        """REACHED within the stop tolerance, or within the goal's tolerance once the variable has
        settled; OVERSHOOT only when past the goal by more than the goal's tolerance."""
        sliding = step.primitive is Primitive.S
        tolerance = self.p["tolerance_l_m"] if sliding else math.radians(self.p["tolerance_theta_deg"])
        stop = self.p["stop_tolerance_l_m"] if sliding else math.radians(self.p["stop_tolerance_theta_deg"])
        goal, start = (step.l_goal_m, step.theta_goal_rad), self.step_start
        current = (l_hat, theta_hat)
        progress = check_progress(step.primitive, start, goal, current, stop, stop)
        error = abs((l_hat - step.l_goal_m) if sliding else (theta_hat - step.theta_goal_rad))
        if progress is Progress.OVERSHOOT and error <= tolerance:
            return Progress.REACHED
        value = l_hat if sliding else theta_hat
        if self.settle_ref is None or abs(value - self.settle_ref[0]) > 0.1 * tolerance:
            self.settle_ref = (value, now)
        elif error <= tolerance and (now - self.settle_ref[1]) * 1e-9 >= self.p["settle_s"]:
            return Progress.REACHED
        return progress

    # -- 100 Hz ------------------------------------------------------------------------------
    def tick(self) -> None:
        self.diagnostics.count("step")
        now = self.get_clock().now().nanoseconds
        state = self._state()
        fresh = self.estimate_ns is not None and (now - self.estimate_ns) * 1e-9 <= self.p["estimate_timeout_s"]
        if not self.geometry.ready:
            return
        if self.x_d is None:
            gripper_t = self.geometry.gripper_in_task()
            self.x_d, self.z_d = float(gripper_t[0]), float(gripper_t[2])
            self.orientation = pose_arrays_from_geometry(self.geometry)
        if self.phase == "waiting":
            if self.goal is not None or self.p["primitive"] == "none":
                self.goal = self.goal or (None, None)
                self.phase, self.start_ns = "estimating", now
            self._publish_set_points(0.0, 0.0, 0.0)
            return self._publish_status()
        if self.phase in ("done", "failed"):
            self._publish_set_points(0.0, 0.0, 0.0)
            return self._publish_status()
        if self.start_ns is None:
            self.start_ns = now
        if (now - self.start_ns) * 1e-9 > self.p["timeout_s"]:
            self._end("failed", f"timeout after {self.p['timeout_s']:.0f} s")
            return self.tick()
        height = float(self.geometry.gripper_in_task()[1])
        if height < self.p["min_clearance_m"] + 1e-4:
            self._end("failed", f"gripping point reached the minimum clearance "
                                f"({self.p['min_clearance_m'] * 100:.1f} cm above the surface)")
            return self.tick()
        if not fresh or state is None:
            # No estimate: hold still (the grasp controller holds N_max meanwhile).
            self._publish_set_points(0.0, 0.0, 0.0)
            return self._publish_status(waiting_for="estimate")
        l_hat, theta_hat, variance = state
        primitive = self._active_primitive()
        params = default_params(primitive)
        if self.phase == "estimating":
            converged = variance < self.p["sigma_threshold_m2"]
            self.contact_since_ns = (self.contact_since_ns or now) if converged else None
            if converged and (now - self.contact_since_ns) * 1e-9 >= self.p["min_estimation_s"]:
                if self.p["primitive"] == "none":
                    self._end("done", "estimated")
                    return self.tick()
                if not self._make_plan(l_hat, theta_hat):
                    return self.tick()
                if not self.plan:
                    self._end("done", "already at the goal")
                    return self.tick()
                self.phase, self.step_index = "executing", 0
                self._begin_step(l_hat, theta_hat)
                return self.tick()
            self._publish_set_points(0.0, params.y_dot_d_m_per_s, params.f_d_y_n)
            return self._publish_status()
        # executing
        step = self.plan[self.step_index]
        progress = self._progress(step, l_hat, theta_hat, now)
        if progress is Progress.REACHED:
            self.step_index += 1
            if self.step_index >= len(self.plan):
                self._end("done", "goal reached")
            else:
                self._begin_step(l_hat, theta_hat)
            return self.tick()
        if progress is Progress.OVERSHOOT:
            self._end("failed", f"overshoot: {step.primitive.value} passed its goal "
                                f"(l̂ = {l_hat * 100:.2f} cm, θ̂ = {math.degrees(theta_hat):.2f}°)")
            return self.tick()
        moving = l_hat if step.primitive is Primitive.S else theta_hat
        scale = self.p["tolerance_l_m"] if step.primitive is Primitive.S else math.radians(self.p["tolerance_theta_deg"])
        if self.progress_ref is None or abs(moving - self.progress_ref[0]) > 0.5 * scale:
            self.progress_ref = (moving, now)
        elif (now - self.progress_ref[1]) * 1e-9 > self.p["stall_timeout_s"]:
            self._end("failed", f"stalled: {step.primitive.value} made no progress for "
                                f"{self.p['stall_timeout_s']:.0f} s")
            return self.tick()
        x_dot_d = 0.0
        if self.switch is not None:
            x_dot_d = self.switch.update(theta_hat)
        elif step.primitive is Primitive.P2:
            x_dot_d = sideways_velocity(theta_hat, step.theta_goal_rad, params.x_dot_d_m_per_s)
        self.process_model = process_model_for(step.primitive, bool(self.switch and self.switch.in_p1),
                                               theta_hat, self.p["surface_mu"])
        self.x_d += x_dot_d * self.period_s
        self._publish_set_points(x_dot_d, params.y_dot_d_m_per_s, params.f_d_y_n)
        self._publish_status()


def pose_arrays_from_geometry(geometry: TaskGeometry) -> np.ndarray:
    from prehensile_push.core import matrix_to_quat
    return matrix_to_quat(geometry.gripper_rotation_w)


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryPlannerNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
