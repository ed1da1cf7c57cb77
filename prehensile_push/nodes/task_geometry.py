"""The task frame as the nodes see it: surface and gripper poses in, planar wrenches out.

TaskGeometry latches /surface/pose and follows /arm/pose, building the core's TaskFrame
(4.4–4.6); FilteredPlanarWrench is the 1 kHz wrench stream in that frame through the low-pass
of 5.1–5.2; SensorMount is where the F/T sensor sits relative to the gripping point.
"""
import math
from typing import Callable

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import (TaskFrame, WrenchLowPass, WrenchLowPassParams, quat_normalize,
                                  quat_to_matrix)
from prehensile_push.ros.convert import all_finite, pose_arrays, stamp_ns, wrench_finite
from prehensile_push.ros.declare import Param

#: How the gripping-point frame is built (PR2 l_gripper_tool_frame): x along the fingers,
#: y the fingers' closing direction = the grasp axis (task ẑ).
GRASP_AXIS_IN_TOOL = np.array([0.0, 1.0, 0.0])
APPROACH_AXIS_IN_TOOL = np.array([1.0, 0.0, 0.0])  # PR2 tool frame: x along the fingers


class TaskGeometry:
    """The latest surface pose and gripping-point pose, and the task frame they define.

    The task frame is built from the latched surface pose and the gripper's grasp axis (4.4–4.6)
    and rebuilt only when the surface changes; the grasp axis is taken from the first arm pose
    (it stays parallel to the surface during a task).
    """

    def __init__(self, mount: "SensorMount | None" = None,
                 on_error: "Callable[[str], None] | None" = None) -> None:
        """Hold the sensor's mount; ``on_error(text)`` hears each new refusal of the frame.

        Told once per reason (a grasp axis out of the found plane, say): without it the
        node would wait in silence.
        """
        self.mount = mount or SensorMount()
        self._on_error = on_error
        self._planar_map: np.ndarray | None = None
        self.frame: TaskFrame | None = None
        self._surface: tuple[np.ndarray, np.ndarray] | None = None
        self.gripper_position_w: np.ndarray | None = None
        self.gripper_rotation_w: np.ndarray | None = None
        self.arm_stamp_ns: int | None = None
        self.error: str | None = None

    def on_surface(self, message) -> None:
        position, quat = pose_arrays(message.pose)
        if all_finite(position, quat) and np.linalg.norm(quat) > 0.5:
            self._surface = (position, quat_normalize(quat))
            self.frame = None
            self._rebuild()

    def on_arm_pose(self, message) -> None:
        position, quat = pose_arrays(message.pose)
        if not all_finite(position, quat) or np.linalg.norm(quat) < 0.5:
            return
        rotation = quat_to_matrix(quat)
        # The planar map depends on orientations only (t is fixed in the sensor frame), which
        # stay put during a task: rebuild it only when the gripper turns.
        if self.gripper_rotation_w is None \
                or np.abs(rotation - self.gripper_rotation_w).max() > 1e-6:
            self._planar_map = None
        self.gripper_position_w = position
        self.gripper_rotation_w = rotation
        self.arm_stamp_ns = stamp_ns(message.header)
        if self.frame is None:
            self._rebuild()

    def _rebuild(self) -> None:
        self._planar_map = None
        if self._surface is None or self.gripper_rotation_w is None:
            return
        try:
            self.frame = TaskFrame.from_surface(
                self._surface[0], self._surface[1], self.gripper_rotation_w @ GRASP_AXIS_IN_TOOL)
            self.error = None
        except ValueError as exc:
            # the reason without its numbers: the same refusal, re-tried at each arm pose,
            # is told once, not at the pose's rate
            kind = str(exc).split(" deg")[0].rstrip("0123456789.")
            if self._on_error is not None and (self.error is None
                                               or not self.error.startswith(kind)):
                self._on_error(f"no task frame: {exc}")
            self.frame, self.error = None, str(exc)

    @property
    def ready(self) -> bool:
        return self.frame is not None and self.gripper_position_w is not None

    def gripper_in_task(self) -> np.ndarray:
        """Gripping point (x, y, z) in the task frame [m]; y is its height above the surface."""
        return self.frame.point_to_task(self.gripper_position_w)

    def sensor_rotation_w(self) -> np.ndarray:
        """R_WS: the F/T sensor's axes in the world."""
        return self.gripper_rotation_w @ self.mount.rotation_tool_sensor

    def planar_wrench(self, force_s: np.ndarray, torque_s: np.ndarray):
        """Map a sensor-frame wrench to the task plane (4.6, 4.25).

        The torque is about the sensor origin; the result is (f_x, f_y, τ at the gripping point).
        """
        rotation = self.sensor_rotation_w()
        sensor_w = self.gripper_position_w - rotation @ self.mount.offset_s_m
        return self.frame.planar_wrench_at_gripping_point(
            rotation @ force_s, rotation @ torque_s, sensor_w, self.gripper_position_w)

    def planar_wrench_fast(self, wrench) -> np.ndarray:
        """(f_x, f_y, τ) of a geometry_msgs/Wrench in the sensor frame, for the 1 kHz paths.

        The map is linear in the six wrench components and depends only on the gripper's and the
        task frame's orientations, so it is built by probing :meth:`planar_wrench` (the core's 4.6
        and 4.25) with unit wrenches when the gripper turns, and applied as a 3×6 product.
        """
        if self._planar_map is None:
            columns = []
            for i in range(6):
                unit = np.zeros(6)
                unit[i] = 1.0
                columns.append(self.planar_wrench(unit[:3], unit[3:]).as_array())
            self._planar_map = np.column_stack(columns)
        f, t = wrench.force, wrench.torque
        return self._planar_map @ np.array((f.x, f.y, f.z, t.x, t.y, t.z))


#: A stamp this much older than the newest means the clock restarted, not a reordering [ns].
CLOCK_RESTART_NS = 1_000_000_000


class FilteredPlanarWrench:
    """The 1 kHz wrench stream, in the task plane, through the low-pass of 5.1–5.2.

    Shared by the nodes that read /wrist_ft/wrench: samples before the task frame is known, NaN
    samples and out-of-order stamps are dropped (the value then goes stale, which the nodes treat
    as "hold"). ``components`` picks what is kept: (f_x, f_y, τ) or a subset.
    """

    def __init__(self, geometry: TaskGeometry, gamma_per_s: float, components=(0, 1, 2)) -> None:
        self.geometry = geometry
        self.components = list(components)
        self.filter = WrenchLowPass(WrenchLowPassParams(gamma_per_s, size=len(self.components)))
        self.last_ns: int | None = None

    def on_wrench(self, message) -> None:
        if not self.geometry.ready or not wrench_finite(message.wrench):
            return
        stamp = stamp_ns(message.header)
        if self.last_ns is not None and stamp < self.last_ns - CLOCK_RESTART_NS:
            # far back: the clock source restarted (a new simulated world), not a late sample;
            # dropping everything from now on would freeze the value while it looks fresh
            self.last_ns = None
            self.filter.reset()
        dt = 1e-3 if self.last_ns is None else (stamp - self.last_ns) * 1e-9
        if dt <= 0.0:
            return
        planar = self.geometry.planar_wrench_fast(message.wrench)[self.components]
        if not np.all(np.isfinite(planar)):  # finite but huge: the map overflowed
            return  # (the nodes' input guard refuses such a sample before it comes here)
        self.filter.update(dt, planar)
        self.last_ns = stamp

    @property
    def value(self) -> np.ndarray | None:
        return self.filter.value

    def age_s(self, now_ns: int) -> float:
        return math.inf if self.last_ns is None else (now_ns - self.last_ns) * 1e-9


class SensorMount:
    """Where the wrist F/T sensor sits relative to the gripping point (tool frame).

    offset_s_m: vector from the sensor origin to the gripping point, sensor axes [m];
    quat_tool_sensor_xyzw: the sensor frame's orientation in the tool frame. Defaults: our PR2-like
    URDF (l_force_torque_link: z along the approach axis, 0.18 m behind the gripping point).
    """

    DEFAULT_OFFSET_M = [0.0, 0.0, 0.18]
    DEFAULT_QUAT = [0.5, 0.5, 0.5, 0.5]

    def __init__(self, offset_s_m=None, quat_tool_sensor_xyzw=None) -> None:
        offset = np.asarray(self.DEFAULT_OFFSET_M if offset_s_m is None else offset_s_m, float)
        quat = np.asarray(self.DEFAULT_QUAT if quat_tool_sensor_xyzw is None
                          else quat_tool_sensor_xyzw, float)
        if offset.shape != (3,) or quat.shape != (4,) or not all_finite(offset, quat) \
                or np.linalg.norm(quat) < 0.5:
            raise ValueError(f"sensor mount: offset must be 3 finite numbers [m] and the "
                             f"quaternion 4 (x, y, z, w), got {offset.tolist()} and "
                             f"{quat.tolist()}")
        self.offset_s_m = offset
        self.rotation_tool_sensor = quat_to_matrix(quat)


#: The two parameters every wrench-reading node declares for the sensor mount.
MOUNT_PARAMS = [
    Param("sensor_to_gripping_point_m", list(SensorMount.DEFAULT_OFFSET_M),
          "vector from the F/T sensor origin to the gripping point, in sensor axes [m]",
          live=False),
    Param("sensor_orientation_in_tool_xyzw", list(SensorMount.DEFAULT_QUAT),
          "orientation of the F/T sensor frame in the gripping-point (tool) frame, "
          "quaternion x y z w", live=False),
    Param("sensor_frame_id", "l_force_torque_link",
          "frame id the F/T sensor's wrenches carry (the node's namespace is prepended, as "
          "to every frame but world): a wrench in another frame is refused", live=False),
]


def mount_from(node_name: str, values: dict) -> SensorMount:
    try:
        return SensorMount(values["sensor_to_gripping_point_m"],
                           values["sensor_orientation_in_tool_xyzw"])
    except ValueError as exc:
        raise ros.ParameterError(f"node '{node_name}', parameters 'sensor_*': {exc}") from None
