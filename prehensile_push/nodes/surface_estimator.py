"""surface_estimator (100 Hz): finds an unknown table by touching it (issue 14, thesis 6.2).

    in   /wrist_ft/wrench         geometry_msgs/WrenchStamped  compensated, sensor frame (1 kHz)
         /arm/pose                geometry_msgs/PoseStamped    gripping point, world
         /surface/pose            geometry_msgs/PoseStamped    latched: a calibrated surface from
                                                               someone else makes this node idle
    out  /arm/pose_command        geometry_msgs/PoseStamped    only while it touches and turns the
                                                               gripper to the found normal
         /surface/pose            geometry_msgs/PoseStamped    latched, world, +z = the normal
         /surface/pose_estimate   geometry_msgs/PoseWithCovarianceStamped  latched, after each
                                  touch: the same pose with its covariance (6×6 world axes: the
                                  offset's variance along the normal, the tilts' about the
                                  in-plane axes [m², rad²])
    srv  (client) ft_compensator/retare  re-tare in free air before the first touch

One owner of the arm at a time: ft_compensator during its start-up calibration, then this node
(it starts once a re-tare succeeds, which needs the calibration done), then — once it has
returned the gripper to its start, turned it to the found normal (``realign``: before the
publish, so before the planner's re-tare and under no running controller) and published
/surface/pose — the admittance controller, which commands nothing before a surface pose exists
(nor does the planner start its task).
/surface/pose is published once, when the touches are done: moving the task frame under running
controllers would jolt them; /surface/pose_estimate follows each touch.

The touch sequence and the fits are the core's (core/surface_probe.py, core/surface_estimation.py):
this node maps the wrench into the current estimate's task frame and publishes.
"""
import math
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core.surface_estimation import PlanePrior
from prehensile_push.core.surface_probe import ProbeParams, SurfaceProbe
from prehensile_push.interfaces import WRENCH_QOS
from prehensile_push.nodes.task_geometry import MOUNT_PARAMS, TaskGeometry, mount_from
from prehensile_push.ros.convert import all_finite, set_pose, stamp_ns, wrench_finite
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import ERROR, OK, WARN, NodeDiagnostics
from prehensile_push.ros.runner import run_node
from prehensile_push.core import WrenchLowPass, WrenchLowPassParams, matrix_to_quat

_P = ProbeParams()
PARAMS = [
    Param("rate_hz", 100.0, "control rate [Hz]", 10.0, 1000.0, live=False),
    Param("probe", True, "touch the table to find it (false: publish the prior as the surface "
          "at once, the robot assuming what it believed)", live=False),
    Param("prior_point_m", [0.45, -0.1, 0.47], "a point of the believed table top, world [m] "
          "(default: the simulated table's origin 2 cm high, issue 14's height uncertainty)",
          live=False),
    Param("prior_normal", [0.0, 0.0, 1.0], "the believed table normal, world", live=False),
    Param("prior_tilt_sigma_deg", 10.0, "1σ of the prior normal per tilt [deg]", 0.1, 45.0,
          live=False),
    Param("prior_height_sigma_m", 0.03, "1σ of the prior height [m]", 1e-4, 1.0, live=False),
    Param("touch_offsets_m", [v for pair in _P.touch_offsets_m for v in pair],
          "touch positions from the start, pairs (along x̂, along the grasp axis ẑ) [m]; "
          "three not on a line fix the plane", live=False),
    Param("move_speed_m_per_s", _P.move_speed_m_per_s, "speed between touches [m/s]",
          0.001, 0.2, live=False),
    Param("approach_speed_m_per_s", _P.approach_speed_m_per_s, "descent speed [m/s]",
          0.0005, 0.05, live=False),
    Param("contact_force_n", _P.contact_force_n, "normal force that marks the contact [N]",
          0.05, 5.0, live=False),
    Param("press_force_n", _P.press_force_n, "normal force of each touch's rest and of the "
          "drag [N]", 0.1, 10.0, live=False),
    Param("drag_distance_m", _P.drag_distance_m, "sideways drag at the first touch, each way "
          "[m]", 0.0005, 0.02, live=False),
    Param("max_travel_m", _P.max_travel_m, "fail when no contact this far past the predicted "
          "surface [m]", 0.005, 0.3, live=False),
    Param("point_sigma_m", _P.point_sigma_m, "1σ of a contact point along the normal [m]",
          1e-6, 0.01, live=False),
    Param("force_sigma_deg", math.degrees(_P.force_sigma_rad), "1σ of a push's force "
          "direction about the normal, per tilt [deg] (the friction cone's half angle bounds "
          "it)", 0.1, 45.0, live=False),
    Param("torque_sigma_nm", _P.torque_sigma_nm, "1σ of the torque model per 100 Hz sample in "
          "the contact fit [N·m]", 1e-5, 0.1, live=False),
    Param("filter_gamma_per_s", 100.0, "wrench low-pass bandwidth γ [1/s]", 1.0, 1000.0,
          live=False),
    Param("wrench_timeout_s", _P.wrench_timeout_s, "fail when the wrench is older than this "
          "while touching [s]", 0.01, 5.0, live=False),
    Param("realign", _P.realign, "after the touches, turn the gripper to the found normal (the "
          "grasp's angle to it what it was to the prior's), clear of the table, before "
          "publishing", live=False),
    Param("max_turn_deg", math.degrees(_P.max_turn_rad), "a re-alignment past this fails the "
          "probe instead of turning (a wrong fit, or a table tilted beyond what is handled) "
          "[deg]", 0.0, 90.0, live=False),
    Param("realign_within_deg", math.degrees(_P.realign_within_rad), "re-aligning, turn the "
          "grasp only until its angle to the found normal is within this of the set-up angle "
          "(0: all the way; each degree of turn turns the rod against the table) [deg]", 0.0,
          10.0, live=False),
    Param("realign_into_plane", _P.realign_into_plane, "re-aligning, also turn the grasp "
          "axis into the found plane (false: only about the grasp axis)", live=False),
    Param("max_grasp_tilt_deg", math.degrees(_P.max_grasp_tilt_rad), "re-aligning about the "
          "grasp axis, a grasp axis further out of the found plane than this is turned towards "
          "it, to this (the task frame refuses past 10°) [deg]", 0.0, 10.0, live=False),
    Param("turn_clearance_m", _P.turn_clearance_m, "the rod's tip clears the found surface by "
          "this while the gripper turns [m]", 0.0, 0.3, live=False),
    Param("retare_timeout_s", 30.0, "give up asking for the re-tare after this and touch "
          "anyway [s]", 0.1, 300.0, live=False),
    *MOUNT_PARAMS,
]


class SurfaceEstimatorNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("surface_estimator", **kwargs)
        self.p = declare(self, PARAMS)
        p = self.p
        offsets = p["touch_offsets_m"]
        if len(offsets) < 2 or len(offsets) % 2 or not all_finite(np.array(offsets, float)):
            raise ros.ParameterError("node 'surface_estimator', parameter 'touch_offsets_m': "
                                     "expected pairs of finite numbers [m]")
        try:
            self.prior = PlanePrior(np.array(p["prior_normal"], float),
                                    np.array(p["prior_point_m"], float),
                                    math.radians(p["prior_tilt_sigma_deg"]),
                                    p["prior_height_sigma_m"])
        except ValueError as exc:
            raise ros.ParameterError(f"node 'surface_estimator', parameters 'prior_*': {exc}")
        self.probe_params = ProbeParams(
            touch_offsets_m=tuple(zip(offsets[0::2], offsets[1::2])),
            move_speed_m_per_s=p["move_speed_m_per_s"],
            approach_speed_m_per_s=p["approach_speed_m_per_s"],
            contact_force_n=p["contact_force_n"], press_force_n=p["press_force_n"],
            drag_distance_m=p["drag_distance_m"], max_travel_m=p["max_travel_m"],
            point_sigma_m=p["point_sigma_m"], force_sigma_rad=math.radians(p["force_sigma_deg"]),
            torque_sigma_nm=p["torque_sigma_nm"], wrench_timeout_s=p["wrench_timeout_s"],
            realign=p["realign"], realign_into_plane=p["realign_into_plane"],
            turn_clearance_m=p["turn_clearance_m"],
            max_turn_rad=math.radians(p["max_turn_deg"]),
            max_grasp_tilt_rad=math.radians(p["max_grasp_tilt_deg"]),
            realign_within_rad=math.radians(p["realign_within_deg"]))
        self.geometry = TaskGeometry(mount_from(self.get_name(), p),
                                     on_error=self.get_logger().error)
        self.filter = WrenchLowPass(WrenchLowPassParams(p["filter_gamma_per_s"], size=6))
        self.wrench_ns: int | None = None
        self.probe: SurfaceProbe | None = None
        self.state = "waiting for the F/T calibration"
        self.other_surface = False
        self.published = False
        self.tare: object = None  # None, (future, asked [ns], first asked [ns]) or True
        self.period_s = 1.0 / p["rate_hz"]
        self.retare_client = self.create_client(ros.Trigger, "ft_compensator/retare")
        self.command_pub = self.create_publisher(ros.PoseStamped, "arm/pose_command", 10)
        self.surface_pub = self.create_publisher(ros.PoseStamped, "surface/pose",
                                                 ros.qos_profile_latched)
        self.estimate_pub = self.create_publisher(ros.PoseWithCovarianceStamped,
                                                  "surface/pose_estimate",
                                                  ros.qos_profile_latched)
        self.create_subscription(ros.PoseStamped, "arm/pose", self.geometry.on_arm_pose, 10)
        self.create_subscription(ros.PoseStamped, "surface/pose", self.on_surface,
                                 ros.qos_profile_latched)
        self.wrench_sub = None
        self.diagnostics = NodeDiagnostics(self, {"step": p["rate_hz"]})
        self.diagnostics.set_state(WARN, self.state)
        self.create_timer(self.period_s, self.tick)

    # -- inputs ------------------------------------------------------------------------------
    def on_surface(self, message) -> None:
        if not self.published and self.probe is None:
            # a calibrated surface from elsewhere (the bridge, an operator): nothing to find
            self.other_surface = True

    def on_wrench(self, message) -> None:
        if self.geometry.gripper_rotation_w is None or not wrench_finite(message.wrench):
            return
        stamp = stamp_ns(message.header)
        dt = 1e-3 if self.wrench_ns is None else (stamp - self.wrench_ns) * 1e-9
        if dt <= 0.0:
            return
        rotation = self.geometry.sensor_rotation_w()
        f, t = message.wrench.force, message.wrench.torque
        force_w = rotation @ np.array([f.x, f.y, f.z])
        torque_w = rotation @ np.array([t.x, t.y, t.z])  # about the sensor origin
        self.filter.update(dt, np.concatenate([force_w, torque_w]))
        self.wrench_ns = stamp

    # -- the wrench in the current estimate's frame -------------------------------------------
    def _wrench_now(self, now_ns: int):
        """(planar (f_x, f_y, τ at the gripping point), world force) or (None, None) if stale."""
        value = self.filter.value
        if value is None or self.wrench_ns is None \
                or (now_ns - self.wrench_ns) * 1e-9 > self.p["wrench_timeout_s"]:
            return None, None
        force_w, torque_sensor_w = value[:3], value[3:]
        x, y, z = self.probe.axes()
        # torque about the gripping point: τ_g = τ_s − t × f, t from the sensor to the gripping
        # point (4.25), then its component about ẑ
        t_w = self.geometry.sensor_rotation_w() @ self.geometry.mount.offset_s_m
        torque_g = torque_sensor_w - np.cross(t_w, force_w)
        return np.array([force_w @ x, force_w @ y, torque_g @ z]), force_w

    # -- outputs -----------------------------------------------------------------------------
    def _publish_command(self, position_w: np.ndarray, rotation_w: np.ndarray | None) -> None:
        message = ros.PoseStamped()
        message.header.stamp, message.header.frame_id = self.get_clock().now().to_msg(), "world"
        quat = self.start_quat if rotation_w is None else matrix_to_quat(rotation_w)
        set_pose(message.pose, position_w, quat)
        self.command_pub.publish(message)

    def _publish_estimate(self, final: bool) -> None:
        estimate = self.probe.estimate
        stamp = self.get_clock().now().to_msg()
        quat = estimate.quaternion_xyzw()
        message = ros.PoseWithCovarianceStamped()
        message.header.stamp, message.header.frame_id = stamp, "world"
        set_pose(message.pose.pose, estimate.origin_w, quat)
        message.pose.covariance = [float(v) for v in estimate.pose_covariance().ravel()]
        self.estimate_pub.publish(message)
        self.diagnostics.values.update({
            "touches": len(self.probe.touches),
            "normal tilt from the prior [deg]": round(math.degrees(math.acos(min(1.0, float(
                estimate.normal_w @ self.prior.normal_w)))), 3),
            "tilt 1σ [deg]": round(math.degrees(estimate.tilt_sigma_rad), 3),
            "height 1σ [mm]": round(math.sqrt(estimate.height_variance_m2) * 1e3, 3)})
        if final:
            pose = ros.PoseStamped()
            pose.header.stamp, pose.header.frame_id = stamp, "world"
            set_pose(pose.pose, estimate.origin_w, quat)
            self.surface_pub.publish(pose)
            self.published = True
            self.get_logger().info(
                f"surface found: normal {np.round(estimate.normal_w, 5).tolist()}, origin "
                f"{np.round(estimate.origin_w, 5).tolist()} m, tilt 1σ "
                f"{math.degrees(estimate.tilt_sigma_rad):.3f}°, height 1σ "
                f"{math.sqrt(estimate.height_variance_m2) * 1e3:.2f} mm over "
                f"{len(self.probe.touches)} touches")

    def _set_state(self, level: int, state: str) -> None:
        if state != self.state:
            (self.get_logger().error if level == ERROR else self.get_logger().info)(state)
            self.state = state
            self.diagnostics.set_state(level, state)

    # -- start-up: the re-tare, which also says the calibration is done -----------------------
    def _tared(self, now_ns: int) -> bool:
        if self.tare is None:
            self.tare = (self.retare_client.call_async(ros.Trigger.Request()), now_ns, now_ns)
            return False
        future, asked_ns, first_ns = self.tare
        waited_s = (now_ns - asked_ns) * 1e-9
        if future.done() and not future.result().success and waited_s >= 0.2:
            self.tare = (self.retare_client.call_async(ros.Trigger.Request()), now_ns, first_ns)
            return False
        if future.done() and future.result().success and waited_s >= 0.5:
            self.tare = True
            return True
        if (now_ns - first_ns) * 1e-9 > self.p["retare_timeout_s"]:
            self.get_logger().warning("no re-tare from ft_compensator/retare: touching anyway")
            self.tare = True
            return True
        return False

    def _start(self) -> None:
        position, rotation = self.geometry.gripper_position_w, self.geometry.gripper_rotation_w
        self.start_quat = matrix_to_quat(rotation)
        # the prior's point re-anchored below the gripper, where the touches will be (core
        # PlanePrior: a far reference would tilt the fit)
        n = self.prior.normal_w
        below = position - (n @ (position - self.prior.point_w)) * n
        prior = PlanePrior(n, below, self.prior.tilt_sigma_rad, self.prior.height_sigma_m)
        self.probe = SurfaceProbe(self.probe_params, prior, position, rotation)
        self.wrench_sub = self.create_subscription(ros.WrenchStamped, "wrist_ft/wrench",
                                                   self.on_wrench, WRENCH_QOS)

    # -- 100 Hz ------------------------------------------------------------------------------
    def tick(self) -> None:
        self.diagnostics.count("step")
        now = self.get_clock().now().nanoseconds
        if self.published or self.other_surface:
            if self.other_surface and self.state != "idle: a calibrated /surface/pose exists":
                self._set_state(OK, "idle: a calibrated /surface/pose exists")
            return
        if self.geometry.gripper_position_w is None:
            return
        if self.probe is None:
            if not self.p["probe"]:
                self._start()
                self._publish_estimate(final=True)
                return self._set_state(WARN, "published the prior as the surface (probe: false)")
            if not self._tared(now):
                return
            self._start()
            self._set_state(OK, "touching the surface")
        if self.probe.phase == "failed":
            # hold where it is
            return self._publish_command(self.probe.command, self.probe.rotation_command)
        planar, force_w = self._wrench_now(now)
        out = self.probe.step(self.period_s, self.geometry.gripper_position_w,
                              self.geometry.gripper_rotation_w, planar, force_w)
        if out.failed:
            self._set_state(ERROR, f"surface not found: {out.failed}; holding")
        if out.refit:
            self._publish_estimate(final=False)
        if out.done:
            self._publish_estimate(final=True)
            self._set_state(OK, "surface published; the arm is the controllers'")
            if self.wrench_sub is not None:
                self.destroy_subscription(self.wrench_sub)
                self.wrench_sub = None
            return
        if out.command_w is not None:
            self._publish_command(out.command_w, out.rotation_w)


def main(args: list[str] | None = None) -> int:
    return run_node(SurfaceEstimatorNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
