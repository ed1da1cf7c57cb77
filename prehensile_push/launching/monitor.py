"""The run monitor: publishes the goal, records what a run did, decides when it is over.

A node like the others (sim time, the same transports). It records time series for the plot and
the results file — ground truth, estimate, forces, grip, phases — and the stamps of each node's
periodic output to report achieved loop rates. It never commands anything but /task/goal.
"""
import json
import math
import struct
import time
from collections import defaultdict

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import state_from_contact_vector
from prehensile_push.interfaces import (
    GraspReference, TaskStatus, decode_object_state, encode_goal, yaw_from_quat_about_z,
)
from prehensile_push.nodes.admittance_controller import WRENCH_TO_COMMAND
from prehensile_push.ros.convert import pose_arrays, stamp_ns
from prehensile_push.ros.diagnostics import latency_key
from prehensile_push.ros.input_guard import pose_in_range, wrench_in_range
from prehensile_push.scenarios import Scenario

#: Each node's periodic output, whose stamps give its achieved loop rate.
RATE_TOPICS = {
    "sim_bridge": ("/clock", ros.ClockMsg),
    "ft_compensator": ("wrist_ft/wrench", ros.WrenchStamped),
    "state_estimator": ("object/state", ros.PoseWithCovarianceStamped),
    "trajectory_planner": ("planner/twist_desired", ros.TwistStamped),
    "grasp_controller": ("grasp/reference_force", ros.WrenchStamped),
    "admittance_controller": ("arm/pose_command", ros.PoseStamped),
}


def _period_stats(periods_ms: np.ndarray) -> dict[str, float]:
    p50, p99 = np.percentile(periods_ms, [50, 99])
    return {"p50": round(float(p50), 3), "p99": round(float(p99), 3),
            "max": round(float(periods_ms.max()), 3)}


def goal_message(scenario: Scenario) -> "ros.PoseStamped":
    """Return the scenario's goal as /task/goal (prehensile_push.interfaces)."""
    return encode_goal(scenario.goal_l_m, scenario.goal_theta_rad)


class RunMonitor(ros.Node):
    def __init__(self, scenario: Scenario, settle_after_end_s: float = 0.5,
                 publish_goal: bool = True, **kwargs) -> None:
        super().__init__("run_monitor", cli_args=["--ros-args", "-p", "use_sim_time:=true"],
                         **kwargs)
        self.scenario = scenario
        self.settle_after_end_s = settle_after_end_s
        self.series: dict[str, list] = defaultdict(list)
        self.task = TaskStatus()
        self.status: dict = {}  # self.task as the JSON object
        self.phases: list[tuple[float, str, str | None]] = []
        self.end_time_s: float | None = None
        self.dropped = False
        self.stamps: dict[str, list[int]] = defaultdict(list)
        self.arrivals: dict[str, list[float]] = defaultdict(list)
        self.goal_pub = self.create_publisher(ros.PoseStamped, "task/goal",
                                              ros.qos_profile_latched)
        if publish_goal:
            self.goal_pub.publish(goal_message(scenario))
        sub = self.create_subscription
        sub(ros.PoseStamped, "sim/object_state_true", lambda m: self._pose("true", m), 10)
        sub(ros.PoseStamped, "sim/rod_axis_true", lambda m: self._pose("axis", m), 10)
        sub(ros.PoseWithCovarianceStamped, "object/state", self.on_estimate, 10)
        sub(ros.WrenchStamped, "grasp/reference_force", self.on_reference, 10)
        sub(ros.WrenchStamped, "object/contact_wrench", self.on_contact_wrench, 10)
        sub(ros.WrenchStamped, "sim/contact_force_true", self.on_true_force, 10)
        sub(ros.Bool, "sim/object_dropped", self.on_dropped, 10)
        sub(ros.String, "task/status", self.on_status, ros.qos_profile_latched)
        sub(ros.Float64, "gripper/force_command", self.on_grip, 10)
        sub(ros.PoseStamped, "surface/pose", self.on_surface, ros.qos_profile_latched)
        sub(ros.PoseStamped, "arm/pose_command", self.on_pose_command, 10)
        self.surface_mu_estimate = math.nan  # the planner's online fit (NaN: never slid)
        sub(ros.Float64, "surface/mu_estimate",
            lambda m: setattr(self, "surface_mu_estimate", float(m.data)), 10)
        self.surface = None
        self.surface_true = None  # the simulator's true surface (scoring: calibration error)
        sub(ros.PoseStamped, "sim/surface_pose_true",
            lambda m: setattr(self, "surface_true", m), ros.qos_profile_latched)
        self.min_commanded_clearance_m = math.inf
        #: The admittance controller's wrench-to-command latency {p50, p99, max} [ms], as its
        #: newest /diagnostics said (once a second, so up to 1 s of the run's end is not in it).
        self.command_latency_ms: dict[str, float] = {}
        sub(ros.DiagnosticArray, "/diagnostics", self.on_diagnostics, 50)
        for node, (topic, msg_type) in RATE_TOPICS.items():
            if node in ("grasp_controller", "state_estimator"):
                continue  # recorded by their own callbacks below
            qos = ros.QoSProfile(depth=50, reliability=ros.ReliabilityPolicy.BEST_EFFORT)
            # Raw CDR: only the stamp is needed, and decoding every 1 kHz sample is not free.
            sub(msg_type, topic, lambda data, n=node: self._raw_stamp(n, data), qos, raw=True)

    # -- recording ---------------------------------------------------------------------------
    def now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _raw_stamp(self, node: str, data: bytes) -> None:
        # Every stamped message (and Clock) starts with builtin_interfaces/Time after the
        # 4-byte CDR encapsulation header: int32 sec, uint32 nanosec, little endian.
        if len(data) < 12:
            return  # malformed (a hostile peer's): no stamp to read
        sec, nanosec = struct.unpack_from("<iI", data, 4)
        self.stamps[node].append(sec * 1_000_000_000 + nanosec)
        self.arrivals[node].append(time.monotonic())

    def _stamp(self, node: str, message) -> None:
        if hasattr(message, "header"):
            self.stamps[node].append(stamp_ns(message.header))
        else:
            self.stamps[node].append(message.clock.sec * 1_000_000_000 + message.clock.nanosec)
        self.arrivals[node].append(time.monotonic())

    def _pose(self, key: str, message) -> None:
        p = message.pose.position
        self.series[key].append((stamp_ns(message.header) * 1e-9,
                                 state_from_contact_vector(p.x, p.y)[0],
                                 yaw_from_quat_about_z(message.pose.orientation)))

    def on_estimate(self, message) -> None:
        estimate = decode_object_state(message)
        if not estimate.finite:
            return  # a hostile peer's (the estimator publishes finite estimates only)
        self._stamp("state_estimator", message)
        self.series["estimate"].append((stamp_ns(message.header) * 1e-9, estimate.l_m,
                                        estimate.theta_rad, estimate.variance_m2))

    def on_reference(self, message) -> None:
        self._stamp("grasp_controller", message)
        ref = GraspReference.from_message(message)
        self.series["grasp"].append((stamp_ns(message.header) * 1e-9, ref.reference_n, ref.f_y_n,
                                     ref.grip_n))

    def on_contact_wrench(self, message) -> None:
        if wrench_in_range(message) is not None:
            return  # a hostile peer's (the planner refuses it too): not the estimator's
        w = message.wrench
        self.series["contact_wrench"].append((stamp_ns(message.header) * 1e-9, w.force.x,
                                              w.force.y, w.torque.z))

    def on_true_force(self, message) -> None:
        w = message.wrench
        self.series["true_force"].append((stamp_ns(message.header) * 1e-9, w.force.x, w.force.y))

    # What the robot refuses (a hostile peer's NaN, 1e308, foreign frames: sim_bridge's input
    # guards) is not what it was commanded: not scored, and never the monitor's end.
    def on_grip(self, message) -> None:
        if 0.0 <= message.data <= 1e4:  # NaN fails too (sim_bridge/arm_channel.py)
            self.series["grip"].append((self.now_s(), message.data))

    def on_surface(self, message) -> None:
        if message.header.frame_id == "world" and pose_in_range(message) is None:
            self.surface = message

    def on_pose_command(self, message) -> None:
        if self.surface is None or message.header.frame_id != "world" \
                or pose_in_range(message) is not None:
            return
        from prehensile_push.core import quat_to_matrix
        origin, quat = pose_arrays(self.surface.pose)
        normal = quat_to_matrix(quat)[:, 2]
        position, _ = pose_arrays(message.pose)
        height = float(normal @ (position - origin))
        self.min_commanded_clearance_m = min(self.min_commanded_clearance_m, height)
        self.series["command_height"].append((self.now_s(), height))

    def surface_calibration_error(self) -> dict | None:
        """Return how far the published surface is from the true one (None: not both seen).

        ``height_mm``: the published origin above the true surface; ``tilt_deg``: the published
        normal's angle from the true one, signed about the true surface's y axis.
        """
        if self.surface is None or self.surface_true is None:
            return None
        from prehensile_push.core import quat_to_matrix
        origin, quat = pose_arrays(self.surface.pose)
        true_origin, true_quat = pose_arrays(self.surface_true.pose)
        true_axes, normal = quat_to_matrix(true_quat), quat_to_matrix(quat)[:, 2]
        true_normal = true_axes[:, 2]
        tilt = math.atan2(float(np.cross(true_normal, normal) @ true_axes[:, 1]),
                          float(true_normal @ normal))
        return {"height_mm": round(float(true_normal @ (origin - true_origin)) * 1e3, 4),
                "tilt_deg": round(math.degrees(tilt), 4)}

    def surface_normal_error_deg(self) -> float | None:
        """Return the angle between the published and the true surface normals [deg].

        3-D (any tilt axis); None where either is missing (the surface was never found).
        """
        if self.surface is None or self.surface_true is None:
            return None
        from prehensile_push.core import quat_to_matrix
        from prehensile_push.core.surface_estimation import angle_between_rad
        normal = quat_to_matrix(pose_arrays(self.surface.pose)[1])[:, 2]
        true_normal = quat_to_matrix(pose_arrays(self.surface_true.pose)[1])[:, 2]
        return round(math.degrees(angle_between_rad(normal, true_normal)), 4)

    def on_diagnostics(self, message) -> None:
        for status in message.status:
            if status.name != "admittance_controller: state":
                continue
            values = {kv.key: kv.value for kv in status.values}
            for stat in ("p50", "p99", "max"):
                value = values.get(latency_key(WRENCH_TO_COMMAND, stat))
                if value is not None:
                    self.command_latency_ms[stat] = float(value)

    def on_dropped(self, message) -> None:
        self.dropped = self.dropped or bool(message.data)

    def on_status(self, message) -> None:
        status = TaskStatus.decode(message.data)
        if (status.phase, status.primitive, status.step) != \
                (self.task.phase, self.task.primitive, self.task.step):
            self.phases.append((self.now_s(), status.phase, status.primitive))
        self.task, self.status = status, status.as_dict()
        if status.phase in ("done", "failed") and self.end_time_s is None:
            self.end_time_s = self.now_s()

    # -- the end -----------------------------------------------------------------------------
    def finished(self) -> bool:
        now = self.now_s()
        if self.dropped:
            return True
        if self.end_time_s is not None and now - self.end_time_s >= self.settle_after_end_s:
            return True
        return now >= self.scenario.timeout_s

    def rates(self) -> tuple[dict, dict, dict]:
        """Return the loop rates per node.

        Per node: achieved rate [Hz] over sim time, and {p50, p99, max} of the period [ms] between
        the output's stamps and between its wall-clock arrivals here.
        """
        rate, period, wall_period = {}, {}, {}
        for node, stamps in self.stamps.items():
            if len(stamps) < 3:
                continue
            s = np.array(stamps, dtype=np.int64)
            span = (s[-1] - s[0]) * 1e-9
            rate[node] = round((len(s) - 1) / span, 2) if span > 0 else 0.0
            period[node] = _period_stats(np.diff(s) * 1e-6)
            wall_period[node] = _period_stats(np.diff(np.array(self.arrivals[node])) * 1e3)
        return rate, period, wall_period

    def summary_json(self) -> str:
        return json.dumps({"status": self.status, "phases": self.phases})
