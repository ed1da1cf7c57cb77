"""What the world gives out: the read-only accessors of :class:`SimWorld` (world.py).

:class:`WorldOutputs` is SimWorld's base: the rod's pose and points, the last step's results
(kept as plain floats on the hot path, turned into numpy arrays only when asked for), the
sensors' outputs, the poses of the sensor, the tips, the gripping point, the table and the
surface, the joint states, the ground truth and camera frames. It reads the state SimWorld's
set-up and steps keep (``c``, ``robot``, ``rod_model``, ``arm``, ``gripper``, the sensors,
``_cached_links`` and the link-state indices) and changes nothing but the caches.
"""
from typing import List, Tuple

import numpy as np
import pybullet as p

from .camera import save_camera_png
from .floats import rot as _rot
from .sensors import payload_wrench
from .truth import GroundTruth, ground_truth


class WorldOutputs:
    """The read-only side of :class:`SimWorld`: its poses, results and sensor outputs."""

    # --- the rod -----------------------------------------------------------------------------
    def rod_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.rod_model.pose()

    def rod_lowest_point(self) -> np.ndarray:
        return self.rod_model.lowest_point(self.T[:, 1])

    def rod_tip_point(self) -> np.ndarray:
        return self.rod_model.tip_point(self.T[:, 1])

    # --- per-step results, turned into numpy arrays only when asked for --------------------------
    @property
    def T(self) -> np.ndarray:
        """Columns x̂, ŷ, ẑ (world) of the task frame of the last step."""
        if self._T_np is None:
            self._T_np = np.array(self._T_rows)
        return self._T_np

    @property
    def true_wrench_sensor(self) -> Tuple[np.ndarray, np.ndarray]:
        return np.array(self._true_wrench[0], float), np.array(self._true_wrench[1], float)

    @true_wrench_sensor.setter
    def true_wrench_sensor(self, value) -> None:
        self._true_wrench = value

    @property
    def tip_force_world(self) -> List[np.ndarray]:
        return [np.array(f, float) for f in self._tip_force_world]

    @tip_force_world.setter
    def tip_force_world(self, value) -> None:
        self._tip_force_world = value

    @property
    def applied_force(self) -> np.ndarray:
        return np.array(self._applied_force, float)

    @applied_force.setter
    def applied_force(self, value) -> None:
        self._applied_force = value

    # --- outputs ---------------------------------------------------------------------------------
    def wrist_wrench_raw(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.raw[0].copy(), self.raw[1].copy()

    def wrist_wrench_true(self) -> Tuple[np.ndarray, np.ndarray]:
        """Noise-, bias- and drift-free wrench in the sensor frame (for validation only)."""
        return self.true_wrench_sensor

    def _link_pose(self, k: int) -> Tuple[np.ndarray, np.ndarray]:
        st = self._cached_links()[k]
        return np.array(st[4]), np.array(st[5])

    def wrist_sensor_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self._link_pose(self._i_ft)

    def payload_wrench(self, include_rod: bool = True) -> Tuple[np.ndarray, np.ndarray]:
        """Return the static weight wrench of the gripper (and the rod at its pose), sensor frame.

        What an ideal Kubus-style compensation subtracts. For tests; controllers estimate it from
        static poses.
        """
        s_pos, s_quat = self.wrist_sensor_pose()
        states = p.getLinkStates(self.robot, self.beyond_links, physicsClientId=self.c)
        items = [(m, np.array(st[0])) for m, st in zip(self.beyond_mass, states)]
        if include_rod:
            pos, q = self.rod_pose()
            items.append((self.rod_mass, pos + _rot(q)[:, 2] * self._rod_com_z))
        return payload_wrench(items, s_pos, s_quat, self.gravity)

    def fingertip_forces(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.opto[0].last.copy(), self.opto[1].last.copy()

    def fingertip_stamp_s(self) -> float:
        return self.opto[0].stamp

    def fingertip_poses(self):
        return [self._link_pose(k) for k in self._i_tipf]

    def gripping_point_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self._link_pose(self._i_tool)

    def table_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the table body's pose (its top is the true surface)."""
        pos, quat = p.getBasePositionAndOrientation(self.table, physicsClientId=self.c)
        return np.array(pos), np.array(quat)

    def surface_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.surface_pos.copy(), self.surface_quat.copy()

    def task_frame(self) -> np.ndarray:
        """Columns x̂, ŷ, ẑ (world) of the current task frame."""
        return self.T.copy()

    def arm_joint_states(self):
        return self.arm.joint_states()

    def gripper_joint_states(self):
        return self.gripper.joint_states()

    def grip_force_measured(self) -> float:
        return self.gripper.measured_grip()

    def tracking_error_m(self) -> float:
        return self.arm.tracking_error_m()

    def ground_truth(self) -> GroundTruth:
        g, gq = self.gripping_point_pose()
        return ground_truth(self.table_contacts, self.T, g, gq, self.rod_model,
                            self.no_grasp_steps)

    def save_camera_png(self, path: str, width: int = 640, height: int = 480) -> None:
        """Save a headless frame of the grasp as a PNG (camera.py)."""
        save_camera_png(self.c, self.arm.tool_pose()[0], self.T, path, width, height)
