"""ft_compensator (1 kHz): bias and gravity compensation of the wrist F/T sensor.

    in   /wrist_ft/wrench_raw  geometry_msgs/WrenchStamped  sensor frame, as the ATI Mini45
                                                            gives it
         /arm/pose             geometry_msgs/PoseStamped    gripping point (the sensor's
                                                            orientation)
    out  /wrist_ft/wrench      geometry_msgs/WrenchStamped  external wrench on the tool, sensor
                                                            frame, torque about the sensor origin
         /arm/pose_command     geometry_msgs/PoseStamped    only during a calibration
         /wrist_ft/payload_weight  geometry_msgs/WrenchStamped  latched, world frame: the
                                   calibrated payload's weight (force [N]) and its moment about
                                   the gripping point [N·m] at the pose the calibration started
                                   from (gripper and held rod as they were then; G's k)
         /diagnostics          diagnostic_msgs/DiagnosticArray  state, output rate, rejects (1 Hz)
    srv  ~/retare              std_srvs/Trigger   re-estimate the bias at the current pose,
                                                  keeping the payload fit (before contact, as
                                                  practitioners do)
         ~/recalibrate         std_srvs/Trigger   run the start-up calibration again (turns the
                                                  wrist; refused while a task is estimating or
                                                  executing)

Calibration (Kubus et al., as the thesis's setup ran before every experiment): with
``calibration: startup`` the node turns the wrist through a few static orientations about the
gripping point, averages the raw wrench at each and fits bias, payload mass and centre of mass
(core.ft_calibration). The fit is logged in params-file form, so that ``calibration: stored``
can reuse it. With ``calibration_file`` set, each fit (and re-tare) is also written there and a
restarted compensator reuses it instead of turning the wrist again (calibration_store.py; the
launcher gives each run its own file); without one, a compensator that starts while the task is
estimating or executing does not turn the wrist (it says so and publishes nothing). Nothing is
published on /wrist_ft/wrench until a calibration is in place; samples that are NaN, or arrive
before an arm pose, are dropped (counted, logged at most once a second).
"""
import math
import sys

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import (FTCalibration, calibrate, quat_from_axis_angle, quat_multiply,
                                  quat_normalize, quat_to_matrix)
from prehensile_push.core.ft_calibration import STANDARD_GRAVITY_W
from prehensile_push.nodes.calibration_store import load_calibration, save_calibration
from prehensile_push.nodes.task_geometry import MOUNT_PARAMS, mount_from
from prehensile_push.ros.convert import all_finite, pose_arrays, set_pose, wrench_arrays
from prehensile_push.ros.declare import Param, declare
from prehensile_push.ros.diagnostics import OK, WARN, NodeDiagnostics
from prehensile_push.interfaces import WRENCH_QOS, TaskStatus
from prehensile_push.nodes import inputs
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.input_guard import guarded_subscription, wrench_in_range
from prehensile_push.ros.runner import run_node

PARAMS = [
    Param("calibration", "startup",
          "startup: fit at start over static poses; stored: use the values below", live=False),
    Param("calibration_file", "", "startup: reuse the fit stored here if there is one, and store "
          "each new fit here (a restart then does not turn the wrist; '' = none)", live=False),
    Param("retare_max_force_n", 3.0, "refuse a re-tare when the compensated force exceeds this "
          "(the tool is probably in contact) [N]", 0.0, 100.0),
    Param("force_bias_n", [0.0, 0.0, 0.0], "stored calibration: force bias, sensor frame [N]",
          live=False),
    Param("torque_bias_nm", [0.0, 0.0, 0.0],
          "stored calibration: torque bias, sensor frame [N·m]", live=False),
    Param("payload_mass_kg", 0.0, "stored calibration: mass beyond the sensor [kg]", 0.0, 20.0,
          live=False),
    Param("payload_com_m", [0.0, 0.0, 0.0],
          "stored calibration: centre of mass, sensor frame [m]", live=False),
    Param("calibration_tilt_deg", 10.0,
          "start-up: tilt of the wrist per calibration pose [deg]", 5.0, 45.0, live=False),
    Param("calibration_move_s", 0.6, "start-up: time to turn smoothly to each pose [s]",
          0.05, 10.0, live=False),
    Param("calibration_settle_s", 0.4, "start-up: wait after each move before averaging [s]",
          0.0, 10.0, live=False),
    Param("calibration_average_s", 0.3, "start-up: averaging window per pose [s]", 0.05, 10.0,
          live=False),
    *MOUNT_PARAMS,
]

#: Start-up poses: rotations about the tool's own axes (y = grasp axis, z) so that gravity takes
#: three non-coplanar directions in the sensor frame; the last entry returns to the start.
_POSE_AXES = [None, (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), None]


def _slerp(q0: np.ndarray, q1: np.ndarray, fraction: float) -> np.ndarray:
    """Unit-quaternion interpolation (xyzw); a minimum-jerk fraction keeps the wrist smooth."""
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    s = fraction * fraction * (3.0 - 2.0 * fraction)
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
        return quat_normalize(q)
    angle = math.acos(dot)
    return (math.sin((1 - s) * angle) * q0 + math.sin(s * angle) * q1) / math.sin(angle)


class FtCompensatorNode(ros.Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("ft_compensator", **kwargs)
        self.p = declare(self, PARAMS)
        if self.p["calibration"] not in ("startup", "stored"):
            raise ros.ParameterError(
                f"node 'ft_compensator', parameter 'calibration': must be 'startup' or 'stored', "
                f"got {self.p['calibration']!r}")
        self.mount = mount_from(self.get_name(), self.p)
        self.pub = self.create_publisher(ros.WrenchStamped, "wrist_ft/wrench", WRENCH_QOS)
        self.pose_pub = self.create_publisher(ros.PoseStamped, "arm/pose_command", 10)
        self.payload_pub = self.create_publisher(ros.WrenchStamped, "wrist_ft/payload_weight",
                                                 ros.qos_profile_latched)
        guarded_subscription(self, ros.WrenchStamped, "wrist_ft/wrench_raw", self.on_raw,
                             ros.QoSProfile(  # sensor data, as the bridge offers it
                                 depth=50, reliability=ros.ReliabilityPolicy.BEST_EFFORT),
                             frame_ids=(frame_id(self, self.p["sensor_frame_id"]),),
                             max_rate_hz=inputs.FLOOD_FACTOR * 1000.0, check=wrench_in_range,
                             stamps_unique=True)  # one sample per sensor reading
        inputs.arm_pose(self, self.on_pose)
        self.task_phase: str | None = None
        self.interrupted_task = False
        inputs.task_status(self, self.on_status)
        self.create_service(ros.Trigger, "~/retare", self.on_retare)
        self.create_service(ros.Trigger, "~/recalibrate", self.on_recalibrate)
        self.tare: list | None = None  # compensated samples being averaged for a re-tare
        self.rotation_ws: np.ndarray | None = None
        self.offset: np.ndarray | None = None
        self.start_pose: tuple[np.ndarray, np.ndarray] | None = None
        self.dropped = 0
        self.calibration: FTCalibration | None = None
        self.out = ros.WrenchStamped()
        self.diagnostics = NodeDiagnostics(self, {"wrench out": 1000.0})
        if self.p["calibration"] == "stored":
            self.calibration = FTCalibration(
                np.array(self.p["force_bias_n"], float), np.array(self.p["torque_bias_nm"], float),
                float(self.p["payload_mass_kg"]), np.array(self.p["payload_com_m"], float),
                STANDARD_GRAVITY_W)
            self.diagnostics.set_state(OK, "compensating (stored calibration)")
            self.payload_pending = True  # published at the first arm pose
        elif self._reuse_stored_fit():
            self.payload_pending = True  # the reused fit's payload, at the first arm pose
        else:
            self.diagnostics.set_state(WARN, "calibrating")
            self.pose_index, self.pose_started_ns = 0, None
            self.samples: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
            self.readings: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
            self.calibration_timer = self.create_timer(0.01, self.calibration_step)

    def _reuse_stored_fit(self) -> bool:
        """Take the fit in ``calibration_file`` if it holds one (a restart): no wrist turn."""
        if not self.p["calibration_file"]:
            return False
        self.calibration, why_not = load_calibration(self.p["calibration_file"])
        if self.calibration is None:
            self.get_logger().info(f"{why_not}: calibrating at start-up")
            return False
        self.get_logger().info(f"reusing the calibration in {self.p['calibration_file']} "
                               "(no wrist turn)")
        self.diagnostics.set_state(OK, "compensating (calibration reused from its file)")
        return True

    def _store(self, source: str) -> None:
        if not self.p["calibration_file"]:
            return
        try:
            save_calibration(self.p["calibration_file"], self.calibration, source)
        except OSError as exc:
            self.get_logger().error(f"could not store the calibration in "
                                    f"{self.p['calibration_file']}: {exc} (a restart would "
                                    "calibrate again)")

    # -- 1 kHz path ------------------------------------------------------------------------------
    def on_pose(self, message) -> None:
        position, quat = pose_arrays(message.pose)
        if all_finite(position, quat) and np.linalg.norm(quat) > 0.5:
            self.rotation_ws = quat_to_matrix(quat) @ self.mount.rotation_tool_sensor
            if getattr(self, "payload_pending", False) and self.calibration is not None:
                self.payload_pending = False
                self._publish_payload(self.rotation_ws)
            self.offset = None  # the gravity terms change with the orientation only (100 Hz)
            if self.start_pose is None:
                self.start_pose = (position, quat_normalize(quat))

    def on_raw(self, message) -> None:
        force, torque = wrench_arrays(message.wrench)
        if self.rotation_ws is None or not all_finite(force, torque):
            self.dropped += 1
            self.diagnostics.reject("raw sample without arm pose or non-finite")
            self.get_logger().warning(f"dropping raw wrench samples ({self.dropped} so far): "
                                      "no arm pose yet or NaN", throttle_duration_sec=1.0)
            return
        if self.calibration is None:
            if getattr(self, "collecting", False):
                self.samples.append((force, torque, self.rotation_ws))
            return
        if self.tare is not None:
            self._collect_tare(force, torque)
        if self.offset is None:
            # compensate() is raw minus (bias + payload gravity): affine in the raw reading, so
            # the 1 kHz path adds a per-pose offset instead of redoing the model per sample.
            zero = np.zeros(3)
            self.offset = np.concatenate(self.calibration.compensate(zero, zero, self.rotation_ws))
        f = force + self.offset[:3]
        t = torque + self.offset[3:]
        out = self.out
        out.header = message.header
        out.wrench.force.x, out.wrench.force.y, out.wrench.force.z = (
            float(f[0]), float(f[1]), float(f[2]))
        out.wrench.torque.x, out.wrench.torque.y, out.wrench.torque.z = (
            float(t[0]), float(t[1]), float(t[2]))
        self.pub.publish(out)
        self.diagnostics.count("wrench out")

    def _publish_payload(self, rotation_ws: np.ndarray) -> None:
        """Publish the payload's weight and its moment about the gripping point (world, latched).

        With R_WS the sensor's orientation then: centre of mass relative to the gripping point
        R_WS·(c − t), t the sensor-to-gripping-point offset; weight m·g_W.
        """
        c = self.calibration
        weight_w = c.mass_kg * c.gravity_w
        moment_w = np.cross(rotation_ws @ (c.com_m - self.mount.offset_s_m), weight_w)
        message = ros.WrenchStamped()
        message.header.stamp = self.get_clock().now().to_msg()
        message.header.frame_id = "world"
        message.wrench.force.x, message.wrench.force.y, message.wrench.force.z = (
            float(v) for v in weight_w)
        message.wrench.torque.x, message.wrench.torque.y, message.wrench.torque.z = (
            float(v) for v in moment_w)
        self.payload_pub.publish(message)

    # -- operator services ------------------------------------------------------------------------
    def on_status(self, message) -> None:
        phase = TaskStatus.decode(message.data).phase  # malformed reads as no task
        if phase in ("done", "failed"):
            self.interrupted_task = False
        elif phase == "waiting" and self.task_phase in ("estimating", "executing"):
            # the planner started again without the task ending: the rod may be on the table
            self.interrupted_task = True
        self.task_phase = phase

    def on_retare(self, _request, response):
        if self.calibration is None:
            response.success, response.message = False, "not calibrated yet"
        elif self.tare is not None:
            response.success, response.message = False, "a re-tare is already running"
        elif self.interrupted_task:
            response.success = False
            response.message = ("refused: a task was interrupted mid-way (the planner "
                                "restarted), the rod may be on the table")
        else:
            self.tare = []
            response.success = True
            response.message = (f"re-taring over {self.p['calibration_average_s']:g} s at the "
                                "current pose (result in the log and /diagnostics)")
        return response

    def _collect_tare(self, force: np.ndarray, torque: np.ndarray) -> None:
        offset = self.offset if self.offset is not None else np.concatenate(
            self.calibration.compensate(np.zeros(3), np.zeros(3), self.rotation_ws))
        self.tare.append(np.concatenate([force, torque]) + offset)
        rate_hz = 1000.0  # the raw stream's rate; the window is counted in samples
        if len(self.tare) < max(1, int(self.p["calibration_average_s"] * rate_hz)):
            return
        residual = np.mean(self.tare, axis=0)
        self.tare = None
        if np.linalg.norm(residual[:3]) > self.p["retare_max_force_n"]:
            self.diagnostics.reject("re-tare in contact")
            self.get_logger().error(
                f"re-tare refused: {np.linalg.norm(residual[:3]):.2f} N on the tool (more than "
                f"retare_max_force_n = {self.p['retare_max_force_n']:g} N): in contact?")
            return
        c = self.calibration
        self.calibration = FTCalibration(c.force_bias_n + residual[:3],
                                         c.torque_bias_nm + residual[3:],
                                         c.mass_kg, c.com_m, c.gravity_w)
        self.offset = None
        self._store("re-tare")
        self.get_logger().info(
            f"re-tared: bias changed by {np.round(residual[:3], 4).tolist()} N, "
            f"{np.round(residual[3:], 5).tolist()} N·m")
        self.diagnostics.values["last re-tare change [N]"] = round(
            float(np.linalg.norm(residual[:3])), 4)

    def on_recalibrate(self, _request, response):
        if self.task_phase in ("estimating", "executing"):
            response.success = False
            response.message = (f"refused: the task is {self.task_phase} (a calibration turns the "
                                "wrist); recalibrate before or after a task")
        elif self.calibration is None:
            response.success, response.message = False, "a calibration is already running"
        else:
            self.calibration, self.offset, self.start_pose = None, None, None
            self.pose_index, self.pose_started_ns = 0, None
            self.samples, self.readings = [], []
            self.calibration_timer = self.create_timer(0.01, self.calibration_step)
            self.diagnostics.set_state(WARN, "calibrating")
            response.success, response.message = (
                True, "calibrating (the wrist turns for a few seconds)")
        return response

    # -- start-up calibration (100 Hz until done) -------------------------------------------------
    def calibration_step(self) -> None:
        if self.start_pose is None:
            return
        if self.task_phase in ("estimating", "executing") and self.pose_index == 0 \
                and not self.readings:
            # started mid-task without a stored fit: turning the wrist would move the rod
            self.pose_started_ns = None
            self.diagnostics.set_state(WARN, f"not calibrating: the task is {self.task_phase} "
                                             "(a calibration turns the wrist)")
            return
        now = self.get_clock().now().nanoseconds
        position, quat = self.start_pose
        if self.pose_started_ns is None:
            self.pose_started_ns = now
        elapsed = (now - self.pose_started_ns) * 1e-9
        move = self.p["calibration_move_s"]
        previous = self._orientation(self.pose_index - 1) if self.pose_index > 0 else quat
        command = ros.PoseStamped()
        command.header.stamp = self.get_clock().now().to_msg()
        command.header.frame_id = "world"
        set_pose(command.pose, position,
                 _slerp(previous, self._orientation(self.pose_index), min(1.0, elapsed / move)))
        self.pose_pub.publish(command)
        settle, window = move + self.p["calibration_settle_s"], self.p["calibration_average_s"]
        last = self.pose_index == len(_POSE_AXES) - 1
        if last:
            if elapsed >= settle:
                self.finish_calibration()
            return
        self.collecting = settle <= elapsed < settle + window
        if elapsed >= settle + window:
            self.collecting = False
            if self.samples:
                forces, torques, rotations = zip(*self.samples)
                self.readings.append((np.mean(forces, axis=0), np.mean(torques, axis=0),
                                      np.mean(rotations, axis=0)))
            self.samples = []
            self.pose_index += 1
            self.pose_started_ns = now

    def _orientation(self, index: int) -> np.ndarray:
        quat = self.start_pose[1]
        axis = _POSE_AXES[index]
        if axis is None:
            return quat
        return quat_multiply(quat, quat_from_axis_angle(
            np.array(axis), math.radians(self.p["calibration_tilt_deg"])))

    def finish_calibration(self) -> None:
        self.destroy_timer(self.calibration_timer)
        if len(self.readings) < 3:
            self.get_logger().error(
                f"calibration got {len(self.readings)} of 3 poses (no raw wrench on "
                "/wrist_ft/wrench_raw?); restarting it")
            self.pose_index, self.pose_started_ns, self.readings = 0, None, []
            self.calibration_timer = self.create_timer(0.01, self.calibration_step)
            return
        forces, torques, rotations = (np.array(x) for x in zip(*self.readings))
        # Averaged rotation matrices drift off SO(3) slightly; project back.
        rotations = np.array([u @ vt for u, _, vt in (np.linalg.svd(r) for r in rotations)])
        try:
            self.calibration = calibrate(forces, torques, rotations)
        except ValueError as exc:
            self.get_logger().error(
                f"calibration failed ({exc}); publishing raw minus first reading")
            self.calibration = FTCalibration(forces[0], torques[0], 0.0, np.zeros(3),
                                             STANDARD_GRAVITY_W)
            return
        c = self.calibration
        self.offset = None
        self._publish_payload(rotations[0])
        self._store("start-up calibration")
        self.diagnostics.set_state(OK, f"compensating (calibrated: {c.mass_kg:.3f} kg payload)")
        self.get_logger().info(
            "calibrated over {} poses: mass {:.3f} kg, com {} m, residual {:.3f} N / {:.4f} N·m; "
            "to reuse: calibration: stored, force_bias_n: {}, torque_bias_nm: {}, "
            "payload_mass_kg: {:.5f}, payload_com_m: {}".format(
                len(forces), c.mass_kg, np.round(c.com_m, 4).tolist(), c.rms_force_residual_n,
                c.rms_torque_residual_nm, np.round(c.force_bias_n, 5).tolist(),
                np.round(c.torque_bias_nm, 6).tolist(), c.mass_kg, np.round(c.com_m, 5).tolist()))


def main(args: list[str] | None = None) -> int:
    return run_node(FtCompensatorNode, sys.argv[1:] if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
