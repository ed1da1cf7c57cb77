"""grasp_controller (50 Hz): PI on the gripping force, braking the slip (thesis 4.13–4.23).

    in   /wrist_ft/wrench          geometry_msgs/WrenchStamped  compensated, sensor frame (1 kHz)
         /arm/pose, /surface/pose  geometry_msgs/PoseStamped    to express the wrench in the
                                                                task frame
         /object/state             geometry_msgs/PoseWithCovarianceStamped
                                                                the estimate (l̂, θ̂)
         /task/status              std_msgs/String (JSON)       running primitive and its goal
         /planner/twist_desired, /planner/wrench_desired        ẏ_d [m/s], f_d,y [N] of the
                                                                primitive
         /wrist_ft/payload_weight  geometry_msgs/WrenchStamped  latched: the calibrated payload's
                                                                weight (G's static-hold floor)
    out  /gripper/force_command    std_msgs/Float64             grip force N [N]
         /grasp/reference_force    geometry_msgs/WrenchStamped  force.y = f_r,y, force.x =
                                                                filtered f_y, torque.z = N
                                                                (task frame, for plots)

While a primitive runs, the core's GraspController tracks the reference reaction f_r,y of the
exponential height trajectory (β) with its gains from Table 5.1 (per primitive, overridable as
parameters ``<primitive>.k_p`` ...); a P2 that turns |θ| towards 0 lifts the gripping point and
is braked in the rising form (core.primitives.PivotHeightTarget, fixed at the step's start by
θ̂ then). Otherwise — before the task, while estimating, without a fresh
estimate (> ``estimate_timeout_s``) or wrench, or if the planner is silent — it holds N_max: the
rigid grasp. When the task is done it keeps the grip it has. The command never leaves
[N_min, N_max] and the gripper is never told to open. The wrench, the estimate and the planner are
also watched on the wall clock (nodes/watchdog.py): when sim time stops with the bridge, the
hold is sent from a wall-clock timer (and the robot side falls back to a safe grip on a silent
command stream: sim_bridge's ``grip_timeout_s``).


G (gravity pivoting): while the planner's model is ``gravity`` (lifted clear, turning) the core's
GravityBrake sets the grip from θ̂'s rate, never below max(G.n_min_n, G.hold_margin × the static
hold W·|cos θ̂|/(2·G.mu_grip_min)), W the rod's weight measured as the calibrated payload minus
``G.gripper_mass_kg``; when a G task ends (done or failed) the grip goes to N_max: off the
surface only the grip holds the rod against its weight.

GS (gravity sliding): while GS executes the core's SlideGrip keeps the tip's reaction f_y at
``GS.reaction_n`` (the grip carries the rest of the weight and lets the rod slide out as the arm
rises), from the static hold W·|cos θ̂|/(2·G.mu_grip_min), never below GS.n_min_n; when the task
ends the grip goes to N_max, as after G.
"""
import math
import sys

import prehensile_push.ros as ros
from prehensile_push.core import (
    GraspController, PivotHeightTarget, Primitive, default_params,
)
from prehensile_push.core.gravity import (
    STANDARD_GRAVITY_M_S2, GravityBrake, GravityBrakeParams, brake_floor_n,
)
from prehensile_push.core.gravity_slide import SlideGrip, SlideGripParams, slide_start_grip_n
from prehensile_push.interfaces import GraspReference, TaskStatus, decode_object_state
from prehensile_push.nodes import inputs
from prehensile_push.nodes.task_geometry import (
    MOUNT_PARAMS, FilteredPlanarWrench, TaskGeometry, mount_from,
)
from prehensile_push.nodes.watchdog import WATCHDOG_PARAM, WallWatchdog
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import OK, WARN, NodeDiagnostics
from prehensile_push.ros.runner import run_node


def _gain_params() -> list[Param]:
    specs = []
    for primitive in Primitive:
        d = default_params(primitive)
        key = primitive.param_key
        specs += [
            Param(f"{key}.k_p", d.k_p_n_per_n,
                  f"{primitive.value}: proportional gain K_p [N/N]", 0.0, 1e4),
            Param(f"{key}.k_i", d.k_i_per_s, f"{primitive.value}: integral gain K_i [1/s]",
                  0.0, 1e5),
            Param(f"{key}.n_min_n", d.n_min_n, f"{primitive.value}: minimum grip N_min [N]",
                  0.0, 200.0),
            Param(f"{key}.n_max_n", d.n_max_n,
                  f"{primitive.value}: maximum and initial grip N_max [N]", 1.0, 200.0),
            Param(f"{key}.beta_per_s", d.beta_per_s,
                  f"{primitive.value}: height-trajectory decay β [1/s]", 0.01, 20.0),
        ]
    return specs


PARAMS = [
    Param("rate_hz", 50.0, "control rate [Hz]", 1.0, 1000.0, live=False),
    Param("filter_gamma_per_s", 3.0,
          "low-pass bandwidth γ of the normal force (thesis 5.1) [1/s]", 0.1, 500.0, live=False),
    # 80 ms: with the 20 ms step, N_max within 100 ms of the estimate's last sample (issue 15)
    Param("estimate_timeout_s", 0.08, "hold N_max when the estimate is older than this [s]",
          0.01, 10.0),
    Param("wrench_timeout_s", 0.05, "hold N_max when the wrench is older than this [s]",
          0.001, 5.0),
    Param("planner_timeout_s", 0.5,
          "hold N_max when the planner's set points are older than this [s]", 0.05, 60.0),
    WATCHDOG_PARAM,
    *MOUNT_PARAMS,
    *_gain_params(),
    Param("G.gripper_mass_kg", 0.784, "G: the gripper's own mass beyond the F/T sensor (its "
          "URDF: palm, fingers, frames) — subtracted from the calibrated payload to give the "
          "rod's weight [kg]", 0.0, 20.0, live=False),
    Param("G.mu_grip_min", 0.3, "G: the lowest plausible fingertip friction μ_g, for the static "
          "hold W·|cos θ|/(2·μ_g) [-]", 0.01, 3.0),
    Param("G.hold_margin", 3.0, "G: the brake's floor is this × the static hold [-]", 1.0, 100.0),
    Param("GS.reaction_n", SlideGripParams.reaction_n, "GS: the tip's reaction the grip keeps "
          "while the rod slides out [N]", 0.05, 20.0),
    Param("G.rate_max_deg_per_s", 4.0, "G: the turning rate asked for far from the goal [deg/s]",
          0.1, 90.0),
]


def _grip_limits_problem(values: dict) -> str | None:
    for primitive in Primitive:
        key = primitive.param_key
        if values[f"{key}.n_min_n"] >= values[f"{key}.n_max_n"]:
            return f"parameter '{key}.n_min_n': must be below {key}.n_max_n"
    return None


class GraspControllerNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("grasp_controller", **kwargs)
        self.controller: GraspController | None = None
        self.p = declare(self, PARAMS, on_change=self._on_parameters)
        reason = _grip_limits_problem(self.p)
        if reason:
            raise ros.ParameterError(f"node 'grasp_controller', {reason}")
        self.geometry = TaskGeometry(mount_from(self.get_name(), self.p),
                                     on_error=self.get_logger().error)
        self.wrench = FilteredPlanarWrench(self.geometry, self.p["filter_gamma_per_s"],
                                           components=(1,))
        self.estimate = None
        self.estimate_ns: int | None = None
        self.status = TaskStatus()
        self.status_ns: int | None = None
        self.planner_ns: int | None = None
        self.y_dot_d: float | None = None
        self.f_d: float | None = None
        self.controller_key = None
        self.height_target: PivotHeightTarget | None = None  # the running pivot's way
        self.height_target_key = None
        self.brake: GravityBrake | None = None  # the running G turn's
        self.slide: SlideGrip | None = None  # the running GS step's
        self.after_gravity = False  # a G turn has run: at the end the grip holds N_max
        self.payload_weight_n: float | None = None
        self.min_floor_margin: float | None = None
        self.grip_n = float(default_params(Primitive.P1).n_max_n)
        self.period_s = 1.0 / self.p["rate_hz"]
        self.force_pub = self.create_publisher(ros.Float64, "gripper/force_command", 10)
        self.reference_pub = self.create_publisher(ros.WrenchStamped, "grasp/reference_force", 10)
        self.watchdog = WallWatchdog(self, self._safe_hold, self.period_s)
        watch = self.watchdog.watch
        inputs.compensated_wrench(self, watch("wrench", lambda: self.p["watchdog_timeout_s"],
                                              self.wrench.on_wrench), self.p["sensor_frame_id"])
        inputs.arm_pose(self, self.geometry.on_arm_pose)
        inputs.surface_pose(self, self.geometry.on_surface)
        inputs.object_state(self, watch("estimate", lambda: self.p["watchdog_timeout_s"],
                                        self.on_estimate))
        inputs.task_status(self, self.on_status)
        inputs.planner_set_point(self, ros.TwistStamped, "planner/twist_desired",
                                 watch("planner set points", lambda: self.p["planner_timeout_s"],
                                       self.on_twist))
        inputs.planner_set_point(self, ros.WrenchStamped, "planner/wrench_desired",
                                 self.on_wrench_desired)
        inputs.payload_weight(self, self.on_payload)
        self.create_timer(self.period_s, self.step)
        self.diagnostics = NodeDiagnostics(self, {"step": self.p["rate_hz"]})
        self.watchdog.diagnostics = self.diagnostics

    def _on_parameters(self, values: dict) -> str | None:
        """Live gains and limits: refuse N_min ≥ N_max; else the next step uses the new values.

        The running PI is rebuilt at its next step with the grip it has (no jump, no reset
        of the task); its integral restarts from that grip, as at a change of primitive.
        """
        reason = _grip_limits_problem(values)
        if reason:
            return reason
        self.controller_key = None
        return None

    # -- inputs ------------------------------------------------------------------------------
    def on_estimate(self, message) -> None:
        self.estimate = message
        self.estimate_ns = self.get_clock().now().nanoseconds

    def on_status(self, message) -> None:
        self.status = TaskStatus.decode(message.data)
        self.status_ns = self.get_clock().now().nanoseconds

    def on_twist(self, message) -> None:
        self.y_dot_d = message.twist.linear.y
        self.planner_ns = self.get_clock().now().nanoseconds

    def on_wrench_desired(self, message) -> None:
        self.f_d = message.wrench.force.y

    def on_payload(self, message) -> None:
        f = message.wrench.force
        weight = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
        if math.isfinite(weight):
            self.payload_weight_n = weight
        else:
            self.diagnostics.reject("non-finite payload weight")

    def rod_weight_n(self) -> float | None:
        """Return the rod's weight [N]: calibrated payload minus the gripper's (None: unknown).

        Never below 0: a calibration lighter than the gripper reads as an unknown rod.
        """
        if self.payload_weight_n is None:
            return None
        rod = self.payload_weight_n - self.p["G.gripper_mass_kg"] * STANDARD_GRAVITY_M_S2
        return rod if rod > 0.0 else None

    def _gravity_step(self, estimate_theta: float, theta_goal: float, f_y) -> None:
        """G's turn: the brake on θ̂'s rate, floored at the static hold."""
        n_min, n_max = self._limits(Primitive.G)
        if self.brake is None:
            self.after_gravity = True
            self.brake = GravityBrake(GravityBrakeParams(
                rate_max_rad_per_s=math.radians(self.p["G.rate_max_deg_per_s"]),
                n_floor_n=n_min, n_max_n=n_max), self.grip_n)
        floor = brake_floor_n(n_min, self.rod_weight_n(), estimate_theta,
                              self.p["G.mu_grip_min"], self.p["G.hold_margin"])
        out = self.brake.step(self.period_s, estimate_theta, theta_goal, floor)
        self.diagnostics.values["G floor [N]"] = round(floor, 3)
        if self.brake.turned_away:
            self.diagnostics.set_state(WARN, "G: θ̂ turned away from θ_d (a grasp below the "
                                       "rod's centre of mass?): the grip clamped")
        else:
            self.diagnostics.set_state(OK, "G: at θ_d, holding" if out.stopped
                                       else "G: braking the turn under gravity")
        self._publish(out.grip_n, None, f_y)

    def _slide_step(self, f_y: float) -> None:
        """GS: the grip keeps the tip's reaction while the rod slides out of the rising grasp."""
        n_min, n_max = self._limits(Primitive.GS)
        if self.slide is None:
            self.after_gravity = True
            estimate = None if self.estimate is None else decode_object_state(self.estimate)
            theta = estimate.theta_rad if estimate is not None and estimate.finite else 0.0
            params = SlideGripParams(reaction_n=self.p["GS.reaction_n"], n_floor_n=n_min,
                                     n_max_n=n_max)
            self.slide = SlideGrip(params, slide_start_grip_n(
                params, self.rod_weight_n(), theta, self.p["G.mu_grip_min"]))
        # the arm unloads first (ẏ_d < 0: the reaction is the admittance's), then the grip acts
        grip = self.slide.step(self.period_s, f_y,
                               self.y_dot_d is not None and self.y_dot_d >= 0.0)
        self.diagnostics.set_state(OK, "GS: the rod slides out under its weight")
        self._publish(grip, self.slide.params.reaction_n, f_y)

    # -- control -----------------------------------------------------------------------------
    def _limits(self, primitive: Primitive) -> tuple[float, float]:
        key = primitive.param_key
        return self.p[f"{key}.n_min_n"], self.p[f"{key}.n_max_n"]

    def _primitive(self) -> Primitive | None:
        try:
            return Primitive(self.status.primitive)
        except ValueError:
            return None

    def _controller_for(self, primitive: Primitive) -> GraspController:
        key = (primitive, self.f_d, self.y_dot_d, self.status.step)
        if self.controller is None or self.controller_key != key:
            k = primitive.param_key
            from dataclasses import replace
            params = replace(default_params(primitive).grasp_params(),
                             f_d_y_n=self.f_d, y_dot_d_m_per_s=self.y_dot_d,
                             k_p_n_per_n=self.p[f"{k}.k_p"], k_i_per_s=self.p[f"{k}.k_i"],
                             n_min_n=self.p[f"{k}.n_min_n"], n_max_n=self.p[f"{k}.n_max_n"],
                             beta_per_s=self.p[f"{k}.beta_per_s"],
                             n_0_n=min(max(self.grip_n, self.p[f"{k}.n_min_n"]),
                                       self.p[f"{k}.n_max_n"]))
            self.controller, self.controller_key = GraspController(params), key
        return self.controller

    def _height_target_for(self, primitive: Primitive, estimate,
                           theta_goal_rad: float) -> PivotHeightTarget:
        """Return the step's height target, its way (rising or not) fixed by θ̂ at its start."""
        key = (primitive, self.status.step, theta_goal_rad)
        if self.height_target is None or self.height_target_key != key:
            self.height_target = PivotHeightTarget(primitive, estimate.theta_rad,
                                                   theta_goal_rad, estimate.l_m)
            self.height_target_key = key
        return self.height_target

    def _publish(self, grip_n: float, reference_n: float | None, f_y: float | None) -> None:
        self.grip_n = grip_n
        self.force_pub.publish(ros.Float64(data=float(grip_n)))
        reference = GraspReference(reference_n, f_y, grip_n).to_message(
            self.get_clock().now().to_msg())
        reference.header.frame_id = frame_id(self, reference.header.frame_id)
        self.reference_pub.publish(reference)

    def _n_max(self) -> float:
        primitive = self._primitive()
        return (self._limits(primitive)[1] if primitive
                else float(default_params(Primitive.P1).n_max_n))

    def _safe_hold(self, reason: str) -> None:
        """Hold N_max (or the grip a task ended with): the watchdog, while the step has stopped."""
        if self.status.phase in ("done", "failed"):
            grip = self._limits(Primitive.G)[1] if self.after_gravity else self.grip_n
            return self._publish(grip, None, None)
        self.controller = None
        self.watchdog.note_hold(reason)
        self.diagnostics.set_state(WARN, f"holding N_max = {self._n_max():g} N ({reason})")
        self._publish(self._n_max(), None, None)

    def step(self) -> None:
        self.diagnostics.count("step")
        self.watchdog.step_ran()
        now = self.get_clock().now().nanoseconds
        primitive = self._primitive()
        n_max = self._n_max()
        phase = self.status.phase
        f_y = None if self.wrench.value is None else float(self.wrench.value[0])
        fresh = lambda t, limit: t is not None and (now - t) * 1e-9 <= limit  # noqa: E731
        if self.status.model != "gravity":
            self.brake = None  # each turn starts from the rigid grasp
        if phase != "executing" or primitive is not Primitive.GS:
            self.slide = None
        if phase in ("done", "failed"):
            if self.after_gravity:  # after G: off the surface only the grip holds the rod
                return self._publish(self._limits(Primitive.G)[1], None, f_y)
            return self._publish(self.grip_n, None, f_y)  # keep the grip the task ended with
        silent = self.watchdog.stale_reason()
        if (silent is None and phase == "executing" and primitive is Primitive.G
                and self.status.model == "gravity"
                and fresh(self.estimate_ns, self.p["estimate_timeout_s"])
                and self.status.goal_theta_rad is not None):
            estimate = decode_object_state(self.estimate)
            if estimate.finite:
                self.watchdog.note_released()
                return self._gravity_step(estimate.theta_rad, float(self.status.goal_theta_rad),
                                          f_y)
        if (silent is None and phase == "executing" and primitive is Primitive.GS
                and fresh(self.planner_ns, self.p["planner_timeout_s"])
                and self.wrench.age_s(now) <= self.p["wrench_timeout_s"] and f_y is not None):
            self.watchdog.note_released()
            return self._slide_step(f_y)
        runnable = (
            silent is None and phase == "executing" and primitive is not None
            and fresh(self.planner_ns, self.p["planner_timeout_s"])
            and fresh(self.estimate_ns, self.p["estimate_timeout_s"])
            and self.wrench.age_s(now) <= self.p["wrench_timeout_s"]
            and self.f_d is not None and self.f_d > 0
            and self.y_dot_d is not None and self.y_dot_d < 0
            and f_y is not None)
        if not runnable:
            if phase in ("estimating", "executing"):  # the rigid grasp, or an input missing
                self.watchdog.note_hold(silent or f"N_max ({phase})")
            self.controller = None
            self.diagnostics.set_state(OK if phase in ("waiting", "estimating") else WARN,
                                       f"holding N_max = {n_max:g} N "
                                       f"({silent or phase or 'no task'})")
            return self._publish(n_max, None, f_y)
        estimate = decode_object_state(self.estimate)
        l_goal, theta_goal = self.status.goal_l_m, self.status.goal_theta_rad
        if not (math.isfinite(estimate.r_x_m) and math.isfinite(estimate.r_y_m)) \
                or l_goal is None or theta_goal is None:
            self.controller = None
            return self._publish(n_max, None, f_y)
        target, rising = self._height_target_for(primitive, estimate, float(theta_goal)).target(
            estimate.l_m, estimate.theta_rad, float(l_goal), float(theta_goal))
        out = self._controller_for(primitive).step(self.period_s, f_y, estimate.height_m, target,
                                                   rising)
        self.diagnostics.set_state(OK, f"controlling the grip ({primitive.value}"
                                       + (", rising: a pivot towards 0)" if rising else ")"))
        self.watchdog.note_released()
        self._publish(out.grip_force_n, out.reference_force_n, f_y)


def main(args: list[str] | None = None) -> int:
    return run_node(GraspControllerNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
