"""trajectory_planner (100 Hz): the thesis's task plan (4.1) — estimate, run primitives, hold.

    in   /object/state            geometry_msgs/PoseWithCovarianceStamped  the estimate
         /arm/pose, /surface/pose geometry_msgs/PoseStamped
         /object/contact_wrench   geometry_msgs/WrenchStamped  (f_x, f_y) [N] for the μ_s fit
         /wrist_ft/payload_weight geometry_msgs/WrenchStamped latched: calibrated payload weight
                                  (the rod's, for the gravity-sliding rule)
         /task/goal               geometry_msgs/PoseStamped (grasp_task convention, latched):
                                  l_d = |position| (NaN position: l free), θ_d = rotation about
                                  ẑ (NaN quaternion: θ free)
    out  /planner/pose_desired    geometry_msgs/PoseStamped   world: x_d moves along x̂ for P2
         /planner/twist_desired   geometry_msgs/TwistStamped  task frame: (ẋ_d, ẏ_d) [m/s]
         /planner/wrench_desired  geometry_msgs/WrenchStamped task frame: force.y = f_d,y [N]
         /task/status             std_msgs/String, latched: JSON {phase, primitive, step, goal,
                                  reason, ...}
         /surface/mu_estimate     std_msgs/Float64  μ_s fitted from the tip's slides (NaN until it
                                  has slid; 1 Hz), the value planned with (core OnlineFriction)

The phases, the plan and the stop rules are the core's task plan (core/task_plan.py); this
node feeds it the estimate and the gripping point's height and publishes its set points. The
estimate is also watched on the wall clock (nodes/watchdog.py): when sim time stops with the
bridge, the hold set points (ẏ_d = 0, f_d,y = 0) are sent from a wall-clock timer. An estimate
lost mid-task (a restarted estimator starts from its prior) is not trusted: the task estimates
again before it moves on (``reestimate_after_gap_s``, the reason in /task/status). A sequence
(``auto``, both goals) estimates again after S, the two-level press, before its next step
(``reestimate_after_slide``): the torque bias the slide held is measured again (the state
estimator ties r̂_x to it when the phase goes back to estimating).
"""
import math
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import matrix_to_quat
from prehensile_push.core.friction import OnlineFriction
from prehensile_push.core.gravity_slide import SlideTimeline
from prehensile_push.core.primitives import tip_may_slide
from prehensile_push.core.task_plan import (
    DONE, EXECUTING, FAILED, PRIMITIVE_CHOICES, TaskPlan, TaskPlanParams,
)
from prehensile_push.interfaces import TaskStatus, decode_goal, decode_object_state
from prehensile_push.nodes import inputs
from prehensile_push.nodes.task_geometry import APPROACH_AXIS_IN_TOOL, TaskGeometry
from prehensile_push.nodes.trajectory_planner_params import PARAMS
from prehensile_push.nodes.watchdog import WallWatchdog
from prehensile_push.ros.convert import set_pose
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.declare import declare
from prehensile_push.ros.diagnostics import ERROR, OK, WARN, NodeDiagnostics
from prehensile_push.ros.runner import run_node


class TrajectoryPlannerNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("trajectory_planner", **kwargs)
        self.p = declare(self, PARAMS)
        for key in ("primitive", "estimation_primitive"):
            if self.p[key] not in PRIMITIVE_CHOICES or (key == "estimation_primitive"
                                                        and self.p[key] in ("auto", "none")):
                raise ros.ParameterError(f"node 'trajectory_planner', parameter '{key}': "
                                         f"{self.p[key]!r} is not one of {PRIMITIVE_CHOICES}")
        self.geometry = TaskGeometry(on_error=self.get_logger().error)
        self.estimate = None
        self.estimate_ns: int | None = None
        goal = None
        if math.isfinite(self.p["goal_l_m"]) or math.isfinite(self.p["goal_theta_deg"]):
            goal = (self.p["goal_l_m"] if math.isfinite(self.p["goal_l_m"]) else None,
                    math.radians(self.p["goal_theta_deg"])
                    if math.isfinite(self.p["goal_theta_deg"]) else None)
        self.task = TaskPlan(goal)
        self.friction = OnlineFriction(self.p["surface_mu_prior"])
        # re-tare before contact: None (not asked yet), a (future, asked at [ns]) pair, or True
        self.tare: object = None if self.p["retare_before_contact"] else True
        self.retare_client = self.create_client(ros.Trigger, "ft_compensator/retare")
        self.contact_wrench = None
        self.rod_weight_n: float | None = None
        inputs.payload_weight(self, self.on_payload)
        self.x_d = self.z_d = None
        self.orientation = None
        self.last_status = ""
        self.period_s = 1.0 / self.p["rate_hz"]
        self.pose_pub = self.create_publisher(ros.PoseStamped, "planner/pose_desired", 10)
        self.twist_pub = self.create_publisher(ros.TwistStamped, "planner/twist_desired", 10)
        self.wrench_pub = self.create_publisher(ros.WrenchStamped, "planner/wrench_desired", 10)
        self.diagnostics = NodeDiagnostics(self, {"step": self.p["rate_hz"]})
        self.status_pub = self.create_publisher(ros.String, "task/status", ros.qos_profile_latched)
        self.watchdog = WallWatchdog(self, self._safe_hold, self.period_s, self.diagnostics)
        inputs.object_state(self, self.watchdog.watch("estimate",
                                                      lambda: self.p["watchdog_timeout_s"],
                                                      self.on_estimate))
        inputs.arm_pose(self, self.geometry.on_arm_pose)
        inputs.surface_pose(self, self.geometry.on_surface)
        self.create_subscription(ros.PoseStamped, "task/goal", self.on_goal,
                                 ros.qos_profile_latched)
        inputs.planner_set_point(self, ros.WrenchStamped, "object/contact_wrench",
                                 lambda m: setattr(self, "contact_wrench", m))
        self.mu_pub = self.create_publisher(ros.Float64, "surface/mu_estimate", 10)
        self.create_timer(1.0, self._publish_mu)
        self.create_timer(self.period_s, self.tick)
        self._publish_status()

    @property
    def phase(self) -> str:
        return self.task.phase

    def _plan_params(self) -> TaskPlanParams:
        """Return the task plan's settings from the parameters (current: some are live)."""
        p = self.p
        return TaskPlanParams(
            primitive=p["primitive"], estimation_primitive=p["estimation_primitive"],
            sigma_threshold_m2=p["sigma_threshold_m2"], min_estimation_s=p["min_estimation_s"],
            estimation_low_press_factor=p["estimation_low_press_factor"],
            estimation_press_period_s=p["estimation_press_period_s"],
            min_clearance_m=p["min_clearance_m"], surface_mu=self.friction.mu_for_planning,
            tolerance_l_m=p["tolerance_l_m"],
            tolerance_theta_rad=math.radians(p["tolerance_theta_deg"]),
            stop_tolerance_l_m=p["stop_tolerance_l_m"],
            stop_tolerance_theta_rad=math.radians(p["stop_tolerance_theta_deg"]),
            settle_s=p["settle_s"], stall_timeout_s=p["stall_timeout_s"], timeout_s=p["timeout_s"],
            stop_on_estimate=p["stop_on_estimate"],
            stall_push_after_s=p["stall_push_after_s"], stall_push_factor=p["stall_push_factor"],
            stall_push_max_factor=p["stall_push_max_factor"],
            pivot_reference_l_m=p["pivot_reference_l_m"],
            stall_push_descent_m=p["stall_push_descent_m"],
            cone_margin_rad=math.radians(p["cone_margin_deg"]),
            slide_cone_fraction=p["slide_cone_fraction"],
            gravity_lift_m_per_s=p["gravity_lift_m_per_s"],
            gravity_clearance_m=p["gravity_clearance_m"], rod_weight_n=self.rod_weight_n,
            gravity_slide=SlideTimeline(release_s=p["gravity_slide_release_s"],
                                        rise_m_per_s=p["gravity_slide_rise_m_per_s"]),
            mu_grip_max=p["mu_grip_max"], gripper_floor_n=max(p["gripper_floor_n"], 1e-6),
            reestimate_after_gap_s=p["reestimate_after_gap_s"],
            orientation_tolerance_rad=math.radians(p["orientation_tolerance_deg"]),
            sequence_gravity=p["sequence_gravity"], slide_along_rod=p["slide_along_rod"],
            reestimate_after_slide=p["reestimate_after_slide"],
            l_goal_sigmas=p["l_goal_sigmas"])

    # -- inputs ------------------------------------------------------------------------------
    def on_estimate(self, message) -> None:
        self.estimate = message
        self.estimate_ns = self.get_clock().now().nanoseconds

    def on_payload(self, message) -> None:
        f = message.wrench.force
        rod = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z) - self.p["gripper_mass_kg"] * 9.80665
        self.rod_weight_n = rod if math.isfinite(rod) and rod > 0.0 else None

    def on_goal(self, message) -> None:
        goal = decode_goal(message)
        if self.task.set_goal(goal):
            self.get_logger().info(
                f"goal: l_d = {goal[0]}, θ_d = "
                f"{None if goal[1] is None else round(math.degrees(goal[1]), 2)}°")
        else:  # counted; logged once a second (a peer may send them by the thousand)
            self.diagnostics.reject("task/goal: a goal while a task runs")
            self.get_logger().warning("a goal arrived while a task runs: ignored",
                                      throttle_duration_sec=1.0)

    def _state(self) -> tuple[float, float, float] | None:
        """(l̂ [m], θ̂ [rad], σ [m²]) from the latest estimate, or None."""
        if self.estimate is None:
            return None
        estimate = decode_object_state(self.estimate)
        if not estimate.finite:
            return None
        return estimate.l_m, estimate.theta_rad, float(estimate.variance_m2)

    def _feed_friction(self, fresh: bool) -> None:
        """Feed the contact point along the surface and the contact force to the μ_s fit.

        Only while a primitive runs: while estimating, the estimate converging from its prior
        moves x̂_c by centimetres in about 2 s with the tip stuck, which the fit counted as slip
        at the stuck tip's |f_x|/f_y, inside the cone (measured: a rod at 3° on a 0.21 table
        was then planned as beyond the cone).
        """
        if not fresh or self.estimate is None or self.contact_wrench is None \
                or self.task.phase != EXECUTING:
            self.friction.update(self.period_s, math.nan, math.nan, math.nan)
            return
        estimate = decode_object_state(self.estimate)
        contact_x = float(self.geometry.gripper_in_task()[0]) + estimate.r_x_m
        force = self.contact_wrench.wrench.force
        step = self.task.current_step
        self.friction.update(self.period_s, contact_x, force.x, force.y,
                             tip_may_slide=tip_may_slide(step.primitive if step else None))

    def _publish_mu(self) -> None:
        fit = self.friction.fit
        self.mu_pub.publish(ros.Float64(data=fit.mu_s if fit is not None else math.nan))
        self.diagnostics.values["surface μ_s planned with"] = round(
            self.friction.mu_for_planning, 4)
        self.diagnostics.values["μ_s sliding samples"] = self.friction.sliding_samples

    def _tared(self, now_ns: int) -> bool:
        """Ask the compensator for a re-tare once the goal is known; true when it is done.

        The rod is still above the table then (the task has not started). The compensator
        averages for its calibration_average_s; we wait that long after its reply, plus a margin.
        """
        if self.tare is None:
            self.tare = (self.retare_client.call_async(ros.Trigger.Request()), now_ns, now_ns)
            return False
        future, asked_ns, first_ns = self.tare
        waited_s = (now_ns - asked_ns) * 1e-9
        if future.done() and "interrupted" in future.result().message:
            # this planner was restarted mid-task: no re-tare with the rod on the table
            self.get_logger().warning(f"no re-tare: {future.result().message}")
            self.tare = True
            return True
        if future.done() and not future.result().success and waited_s >= 0.2:
            # not calibrated yet (its start-up calibration runs): ask again
            self.tare = (self.retare_client.call_async(ros.Trigger.Request()), now_ns, first_ns)
            return False
        if future.done() and waited_s >= 0.5:
            self.get_logger().info(f"re-tare before contact: {future.result().message}")
            self.tare = True
            return True
        if (now_ns - first_ns) * 1e-9 > self.p["retare_timeout_s"]:
            self.get_logger().warning("no re-tare reply from ft_compensator/retare: going on "
                                      "with the start-up calibration")
            self.tare = True
            return True
        return False

    # -- outputs -----------------------------------------------------------------------------
    def _publish_status(self, params: TaskPlanParams | None = None, **extra) -> None:
        task = self.task
        primitive = task.active_primitive(params or self._plan_params())
        goal = {}
        step = task.current_step
        if step is not None:
            goal = {"goal_l_m": step.l_goal_m, "goal_theta_rad": step.theta_goal_rad,
                    "has_goal": True}
        text = TaskStatus(
            phase=task.phase, primitive=primitive.value if primitive else None,
            reason=task.reason, plan=tuple(s.primitive.value for s in task.plan),
            step=task.step_index, p1_phase=task.p1_phase,
            model=task.process_model.value, **goal, **extra).encode()
        if text != self.last_status:
            level = {"failed": ERROR, "waiting": WARN}.get(task.phase, OK)
            self.diagnostics.set_state(level, f"{task.phase}" + (f": {task.reason}" if task.reason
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

    # -- 100 Hz ------------------------------------------------------------------------------
    def _safe_hold(self, reason: str) -> None:
        """Send hold set points and the reason: the watchdog, while the tick has stopped."""
        self.watchdog.note_hold(reason)
        if self.geometry.ready and self.x_d is not None:
            self._publish_set_points(0.0, 0.0, 0.0)
        self._publish_status(waiting_for="estimate")

    def tick(self) -> None:
        self.diagnostics.count("step")
        self.watchdog.step_ran()
        now = self.get_clock().now().nanoseconds
        state = self._state()
        fresh = (self.estimate_ns is not None
                 and (now - self.estimate_ns) * 1e-9 <= self.p["estimate_timeout_s"]
                 and self.watchdog.stale_reason() is None)
        if not self.geometry.ready:
            if self.geometry.error is not None:  # a surface the grasp cannot work on: say so
                self._publish_status(waiting_for=f"a task frame ({self.geometry.error})")
            return
        if self.x_d is None:
            gripper_t = self.geometry.gripper_in_task()
            self.x_d, self.z_d = float(gripper_t[0]), float(gripper_t[2])
            self.orientation = matrix_to_quat(self.geometry.gripper_rotation_w)
        self._feed_friction(fresh)
        if (self.tare is not True
                and (self.task.goal is not None or self.p["primitive"] == "none")
                and not self._tared(now)):
            self._publish_set_points(0.0, 0.0, 0.0)
            return self._publish_status(waiting_for="re-tare of the F/T sensor")
        params = self._plan_params()
        before, push_before = self.task.phase, self.task.push_scale
        short_before = self.task.short_grasp_scale
        height = float(self.geometry.gripper_in_task()[1])
        approach_w = self.geometry.gripper_rotation_w @ APPROACH_AXIS_IN_TOOL
        out = self.task.update(now, params, state, fresh, height,
                               self.geometry.frame.gripper_vs_normal_rad(approach_w))
        if self.task.phase != before and self.task.phase in (DONE, FAILED):
            log = self.get_logger().info if self.task.phase == DONE else self.get_logger().error
            log(f"task {self.task.phase}: {self.task.reason}")
        if self.task.push_scale > push_before:
            self.get_logger().warning(
                f"the pivot stalls: pushing harder, f_d,y = {out.f_d_y_n:.2f} N "
                f"(× {self.task.push_scale:.2f})")
            self.diagnostics.values["stall push × f_d,y"] = round(self.task.push_scale, 3)
        if self.task.short_grasp_scale > short_before:
            self.get_logger().info(
                f"P2 in a short grasp: f_d,y = {out.f_d_y_n:.2f} N "
                f"(× {self.task.short_grasp_scale:.2f}, pivot_reference_l_m / l̂)")
            self.diagnostics.values["short-grasp push × f_d,y"] = \
                round(self.task.short_grasp_scale, 3)
        if out.x_dot_d_m_per_s:
            self.x_d += out.x_dot_d_m_per_s * self.period_s
        self._publish_set_points(out.x_dot_d_m_per_s, out.y_dot_d_m_per_s, out.f_d_y_n)
        if out.waiting_for:
            if self.task.phase in ("estimating", "executing"):
                self.watchdog.note_hold(f"waiting for the {out.waiting_for}")
            self._publish_status(params, waiting_for=out.waiting_for)
        else:
            self.watchdog.note_released()
            self._publish_status(params)


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryPlannerNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
