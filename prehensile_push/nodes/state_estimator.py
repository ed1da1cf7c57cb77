"""state_estimator (100 Hz): Kalman filter on the contact point, giving the rod's l and θ.

    in   /wrist_ft/wrench        geometry_msgs/WrenchStamped  compensated, sensor frame (1 kHz)
         /arm/pose               geometry_msgs/PoseStamped    gripping point, world
         /surface/pose           geometry_msgs/PoseStamped    latched surface frame
         /task/status            std_msgs/String (JSON)       running primitive → process model
         /wrist_ft/payload_weight geometry_msgs/WrenchStamped latched, world: the calibrated
                                  payload's moment about the gripping point (G's k)
    out  /object/state           geometry_msgs/PoseWithCovarianceStamped  frame grasp_task:
             position r = (l̂·sin θ̂, −l̂·cos θ̂, 0) [m], orientation θ̂ about ẑ;
             covariance (6×6, row-major x y z rx ry rz): [0] = σ of r̂_x [m²],
             [35] = var θ̂ [rad²], [5] = [30] = cov(r_x, θ), [7] (y) = 1e-12 (r_y is known)
         /object/contact_wrench  geometry_msgs/WrenchStamped  filtered (f_x, f_y) [N] and τ at the
                                                               gripping point [N·m], task frame
         /tf, markers            its frames and its scene for RViz/Foxglove (estimator_viz.py)

Every wrench sample (1 kHz) goes through the task-frame low-pass (5.1–5.2); the filter runs at
100 Hz on it, with the process model of the running primitive: static while estimating, sliding
for S and P2, pivoting for P1 (core.process_model_for); where the plan goes back to estimating
after a step (a sequence after S) r̂_x is tied again to the torque bias the slide held
(ContactEstimator.tie_bias_after_hold). Below the contact threshold, or with a
NaN or stale wrench (on sim time, or on the wall clock: nodes/watchdog.py), the update is
skipped and the estimate only predicted (its σ grows). A restarted estimator starts from its
prior: the planner does not trust it mid-task (it re-estimates, core/task_plan.py).
While G runs (gravity pivoting, off the surface) the published state comes from
core.off_surface.OffSurfaceTracker: θ from the weight's moment at the wrist from the moment the
rod is in free air (the lifted rod creeps in the grasp), referenced to the last contact
estimate; the rod's weight moment k is measured between touches (a prior, then every round's
pair of contact angles and free-air torques), never given. After a turn the contact wrench has
the free air's taken off (core.free_air.FreeAirReference: the mean over the last 0.4 s of free
air before the touch, frozen once the touch is confirmed; the contact filter waits for that).
"""
import math
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import (
    ContactEstimator, EstimatorParams, Primitive, ProcessModel, process_model_for,
)
from prehensile_push.core.free_air import FreeAirReference
from prehensile_push.core.off_surface import OffSurfaceTracker
from prehensile_push.interfaces import TaskStatus, encode_object_state
from prehensile_push.nodes import inputs
from prehensile_push.nodes.estimator_viz import EstimatorViz
from prehensile_push.nodes.task_geometry import (
    MOUNT_PARAMS, FilteredPlanarWrench, TaskGeometry, mount_from,
)
from prehensile_push.nodes.watchdog import WATCHDOG_PARAM, WallWatchdog
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import OK, WARN, NodeDiagnostics
from prehensile_push.ros.runner import run_node

_DEFAULTS = EstimatorParams()
PARAMS = [
    Param("rate_hz", 100.0, "filter rate [Hz]", 1.0, 1000.0, live=False),
    Param("filter_gamma_per_s", 30.0,
          "wrench low-pass bandwidth γ [1/s] (thesis 5.1: 3, which lags a pivoting rod by "
          "degrees)", 0.1, 500.0, live=False),
    Param("measurement_variance_m2", _DEFAULTS.w_m2,
          "w: variance of z = r_x at the reference force [m²]", 1e-12, 1.0, live=False),
    Param("process_noise_static_m2_per_s", _DEFAULTS.q_static_m2_per_s,
          "q with the static model [m²/s]", 0.0, 1.0, live=False),
    Param("process_noise_sliding_m2_per_s", _DEFAULTS.q_sliding_m2_per_s,
          "q with the sliding model (S, P2) [m²/s]", 0.0, 1.0, live=False),
    Param("process_noise_pivoting_m2_per_s", _DEFAULTS.q_pivoting_m2_per_s,
          "q with the pivoting model (P1) [m²/s]: the model's measured error, l shrinking "
          "≈ 2 mm over a pivot (core/estimator.py)", 0.0, 1.0, live=False),
    Param("pivot_misfit_gate", _DEFAULTS.misfit_gate,
          "above this low-passed ν²/S the pivot model takes the sliding model's q, for "
          "pivot_misfit_hold_s after (a push the model cannot follow; core/estimator.py)",
          0.01, 1e6, live=False),
    Param("pivot_misfit_hold_s", _DEFAULTS.misfit_hold_s,
          "how long the pivot keeps the looser q after the misfit [s]", 0.0, 60.0, live=False),
    Param("initial_variance_m2", _DEFAULTS.sigma0_m2, "σ₀ [m²]", 1e-12, 10.0, live=False),
    Param("initial_r_x_m", 0.0, "initial guess r̂_x₀ [m]", -1.0, 1.0, live=False),
    Param("initial_r_x_random_m", 0.0,
          "if > 0: r̂_x₀ drawn uniformly in ±this (thesis: ±0.16 m) [m]", 0.0, 1.0, live=False),
    Param("seed", 0, "seed of the random initial guess", 0, 2**31 - 1, live=False),
    Param("contact_threshold_n", _DEFAULTS.contact_threshold_n,
          "no update below this normal force [N]", 0.001, 100.0, live=False),
    Param("bias_sigma0_nm", 0.002, "the wrench drift's torque bias β as a second state: its "
          "prior σ after each restart [N·m] (0 and bias_process_noise 0: the thesis's scalar "
          "filter; core/estimator.py)", 0.0, 1.0, live=False),
    Param("bias_process_noise_nm2_per_s", 3e-6, "β's random-walk intensity [(N·m)²/s] (the "
          "ATI drift's 2σ²/τ through the lever arms)", 0.0, 1.0, live=False),
    Param("wrench_timeout_s", 0.05, "skip updates when the wrench is older than this [s]",
          0.001, 5.0),
    Param("gravity_k_prior_nm", 0.010, "G: the rod's weight moment W·d assumed for the first "
          "turn, before the touch after it measures it (0: use the start-up calibration's "
          "payload moment, which the wrist calibration's error swamps here) [N·m]; low on "
          "purpose: the first turn then stops short", 0.0, 10.0, live=False),
    Param("gravity_torque_sigma_nm", 2e-4, "G: σ of the filtered wrist torque off the surface, "
          "for θ̂'s variance [N·m]", 0.0, 1.0, live=False),
    Param("gravity_k_prior_sigma_nm", 0.010, "G: σ of the k prior, its weight against the "
          "rounds' measurements of k [N·m]", 1e-5, 10.0, live=False),
    Param("gravity_torque_drift_nm2_per_s", 1.3e-7, "G: growth of the wrist torque's drift "
          "variance over a round, which weights each round's k (the Mini45's: 2σ²/τ, σ 2 mN·m, "
          "τ 60 s) [N²·m²/s]", 0.0, 1.0, live=False),
    Param("gravity_free_air_delay_s", 0.4, "G: after the lift starts, read θ from the weight "
          "this much later (the contact's torque out of the wrench filter) [s]", 0.01, 10.0,
          live=False),
    Param("gravity_reference_span_s", 0.4, "G: the free-air wrench taken off in contact after "
          "a turn is the mean over this long, until the touch [s]", 0.01, 10.0, live=False),
    Param("gravity_reference_guard_s", 0.1, "G: ... ending this long before the touch is seen "
          "(the contact's first rise kept out) [s]", 0.0, 1.0, live=False),
    Param("gravity_touch_confirm_s", 0.25, "G: after a turn, the contact filter updates once "
          "the re-tared reaction has stayed above the contact threshold this long (the "
          "lowering's start reads 0.2 N for 0.15 s) [s]", 0.0, 5.0, live=False),
    Param("viz_rate_hz", 10.0, "rate of /tf (surface_task, grasp_task, contact_estimate) and "
          "the markers, in the node's time [Hz] (0: off)", 0.0, 100.0, live=False),
    Param("viz_friction_mu", 0.21, "μ_s drawn as the friction cone until /surface/mu_estimate "
          "arrives (the planner's prior; display only)", 0.0, 5.0, live=False),
    WATCHDOG_PARAM,
    *MOUNT_PARAMS,
]


class StateEstimatorNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("state_estimator", **kwargs)
        self.p = declare(self, PARAMS)
        r0 = self.p["initial_r_x_m"]
        if self.p["initial_r_x_random_m"] > 0.0:
            r0 = float(np.random.default_rng(self.p["seed"]).uniform(
                -self.p["initial_r_x_random_m"], self.p["initial_r_x_random_m"]))
        self.estimator = ContactEstimator(EstimatorParams(
            w_m2=self.p["measurement_variance_m2"],
            q_static_m2_per_s=self.p["process_noise_static_m2_per_s"],
            q_sliding_m2_per_s=self.p["process_noise_sliding_m2_per_s"],
            q_pivoting_m2_per_s=self.p["process_noise_pivoting_m2_per_s"],
            misfit_gate=self.p["pivot_misfit_gate"], misfit_hold_s=self.p["pivot_misfit_hold_s"],
            sigma0_m2=self.p["initial_variance_m2"], r_x0_m=r0,
            contact_threshold_n=self.p["contact_threshold_n"],
            bias_sigma0_nm=self.p["bias_sigma0_nm"],
            q_bias_nm2_per_s=self.p["bias_process_noise_nm2_per_s"]))
        self.get_logger().info(f"initial guess r_x = {r0 * 100:.1f} cm")
        self.geometry = TaskGeometry(mount_from(self.get_name(), self.p),
                                     on_error=self.get_logger().error)
        self.wrench = FilteredPlanarWrench(self.geometry, self.p["filter_gamma_per_s"])
        self.model = ProcessModel.STATIC
        self.gravity: OffSurfaceTracker | None = None  # while a G task runs, and after it
        self.off_surface = False  # G has lifted the rod (until the plan lowers it to touch)
        self.payload_moment_w = None  # the calibrated payload's moment about the gripping point
        self.phase = "waiting"  # the plan's phase, as /task/status last said
        self.period_s = 1.0 / self.p["rate_hz"]
        # the free air's wrench, taken off in contact after a G turn (core/free_air.py)
        self.free_air = FreeAirReference(self.p["gravity_reference_span_s"],
                                         self.p["gravity_reference_guard_s"],
                                         self.p["contact_threshold_n"],
                                         self.p["gravity_touch_confirm_s"], self.period_s)
        self.state_pub = self.create_publisher(ros.PoseWithCovarianceStamped, "object/state", 10)
        self.wrench_pub = self.create_publisher(ros.WrenchStamped, "object/contact_wrench", 10)
        # no output to hold: a silent wrench (wall clock) only marks the hold in /diagnostics;
        # the consumers see this node's estimate go silent on their own watchdogs
        self.watchdog = WallWatchdog(self, lambda _reason: None, self.period_s)
        inputs.compensated_wrench(self, self.watchdog.watch("wrench",
                                                            lambda: self.p["watchdog_timeout_s"],
                                                            self.wrench.on_wrench),
                                  self.p["sensor_frame_id"])
        inputs.arm_pose(self, self.geometry.on_arm_pose)
        inputs.surface_pose(self, self.geometry.on_surface)
        inputs.task_status(self, self.on_status)
        inputs.payload_weight(self, self.on_payload)
        self.create_timer(self.period_s, self.step)
        self.diagnostics = NodeDiagnostics(self, {"step": self.p["rate_hz"]})
        self.watchdog.diagnostics = self.diagnostics
        self.viz = EstimatorViz(self, self.geometry, self.wrench, self.p["viz_rate_hz"],
                                self.p["viz_friction_mu"])

    def on_payload(self, message) -> None:
        t = message.wrench.torque
        moment = np.array([t.x, t.y, t.z], float)
        if np.all(np.isfinite(moment)):
            self.payload_moment_w = moment
        else:
            self.diagnostics.reject("non-finite payload weight")

    def on_status(self, message) -> None:
        status = TaskStatus.decode(message.data)
        if status.phase == "estimating" and self.phase == "executing" \
                and self.estimator.tie_bias_after_hold():  # after S: the press follows
            self.get_logger().info("estimating again after a slide: r̂_x tied to the torque "
                                   "bias it held")
        self.phase = status.phase
        g_running = status.phase == "executing" and status.primitive == Primitive.G.value
        if g_running and self.gravity is None:
            self.gravity = OffSurfaceTracker(
                self.p["gravity_torque_sigma_nm"], k_prior_nm=self.p["gravity_k_prior_nm"] or None,
                k_prior_sigma_nm=self.p["gravity_k_prior_sigma_nm"],
                torque_drift_nm2_per_s=self.p["gravity_torque_drift_nm2_per_s"],
                free_air_delay_s=self.p["gravity_free_air_delay_s"], period_s=self.period_s)
        if g_running:
            self.off_surface = True  # lifting or turning; a touch (estimating) ends it
        elif status.phase in ("waiting", "estimating"):
            self.off_surface = False
        try:
            primitive = Primitive(status.primitive)
        except ValueError:
            primitive = None
        if status.phase == "executing" and primitive is not None:
            try:  # the planner's choice (core.process_model_for, with the friction cone)
                self.model = ProcessModel(status.model)
            except ValueError:
                self.model = process_model_for(primitive, status.p1_phase)
        else:
            self.model = ProcessModel.STATIC

    def _couple_nm(self, f_x: float, f_y: float, tau: float) -> float:
        """Return the torque about ẑ at the sensor origin [N·m] from the planar wrench.

        The rod's weight moving with its turn is a couple (the same force at another point):
        read about the sensor origin it is the same, and the force's drift, which (4.25) moves
        to the gripping point with the 0.18 m lever (0.05 N of drift: 9 mN·m, the size of the
        whole signal), stays out. τ_s = τ + t_x·f_y − t_y·f_x, t from the sensor to the
        gripping point in the task plane.
        """
        t = self.geometry.frame.vector_to_task(
            self.geometry.sensor_rotation_w() @ self.geometry.mount.offset_s_m)
        return tau + float(t[0]) * f_y - float(t[1]) * f_x

    def step(self) -> None:
        self.diagnostics.count("step")
        self.watchdog.step_ran()
        if not self.geometry.ready:
            self.diagnostics.set_state(WARN, f"no task frame: {self.geometry.error}"
                                       if self.geometry.error else
                                       "waiting for /arm/pose and /surface/pose")
            return
        now = self.get_clock().now().nanoseconds
        gripper = self.geometry.gripper_in_task()
        if gripper[1] <= 0.0:
            self.get_logger().error("gripping point at or below the surface: no estimate",
                                    throttle_duration_sec=1.0)
            return
        wrench = self.wrench.value
        stale = self.wrench.age_s(now) > self.p["wrench_timeout_s"] \
            or self.watchdog.stale_reason() is not None
        f_x, f_y, tau = ((math.nan, math.nan, math.nan) if wrench is None or stale
                         else map(float, wrench))
        if stale:
            self.watchdog.note_hold("wrench stale or missing: predicting only")
        else:
            self.watchdog.note_released()
        self.diagnostics.set_state(WARN if stale else OK,
                                   "predicting only: wrench stale or missing"
                                   if stale else f"estimating ({self.model.value} model)")
        turning = self.model is ProcessModel.GRAVITY
        touch_confirmed = None  # the threshold decides
        if self.gravity is not None:  # the turned weight's couple and the drift since: off
            f_x, f_y, tau = self.free_air.update((f_x, f_y, tau), self.off_surface)
            touch_confirmed = None if self.off_surface else self.free_air.touched
        estimate = self.estimator.update(self.period_s, float(gripper[0]), float(gripper[1]),
                                         f_x, f_y, tau,
                                         ProcessModel.STATIC if turning else self.model,
                                         contact=touch_confirmed)
        if self.estimator.params.estimates_bias:  # the drift the filter reads (core/estimator.py)
            self.diagnostics.values["torque bias [mN·m]"] = round(estimate.bias_nm * 1e3, 3)
        if self.gravity is not None:
            couple = self._couple_nm(f_x, f_y, tau)
            moment_z = (None if self.payload_moment_w is None
                        else float(self.geometry.frame.z_hat_w @ self.payload_moment_w))
            had_angle = self.gravity.angle is not None
            estimate = self.gravity.update(estimate, turning, couple, moment_z, self.off_surface)
            if self.gravity.seed is not None:  # touched down after a turn: restart the filter
                self.estimator.reset(*self.gravity.seed)
                self.get_logger().info(
                    f"G: touched down, contact filter restarted at r_x = "
                    f"{self.gravity.seed[0] * 100:.2f} cm")
            if self.gravity.angle is not None and not had_angle:
                a = self.gravity.angle
                self.get_logger().info(
                    f"G: θ from the weight's moment, k = {a.k * 1e3:.3f} mN·m, θ₀ = "
                    f"{math.degrees(a.theta0):.2f}°, τ₀ = {a.tau0 * 1e3:.3f} mN·m")
            if self.gravity.problem:
                self.diagnostics.set_state(WARN, f"G: {self.gravity.problem}")
        self.viz.estimate = estimate
        stamp = self.get_clock().now().to_msg()
        out = ros.PoseWithCovarianceStamped()
        out.header.stamp = stamp
        encode_object_state(out, estimate)
        out.header.frame_id = frame_id(self, out.header.frame_id)
        self.state_pub.publish(out)
        if wrench is not None:
            w = ros.WrenchStamped()
            w.header.stamp = stamp
            w.header.frame_id = frame_id(self, "surface_task")
            w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z = (float(v) for v in wrench)
            self.wrench_pub.publish(w)


def main(args: list[str] | None = None) -> int:
    return run_node(StateEstimatorNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
