"""The task frame (thesis 4.4–4.6) and the planar wrench at the gripping point (4.24–4.25).

Task frame T, built once per task from the known surface pose and the gripper's grasp axis:
  * ŷ = the surface frame's +z axis (surface normal, pointing into free space),
  * ẑ = the grasp axis (fingertip normal), made exactly parallel to the surface plane,
  * x̂ = ŷ × ẑ,
  * origin on the surface plane (the surface pose's position, or a given point projected on it).
R_WT = [x̂ ŷ ẑ] (4.4); points p_T = R_WTᵀ·(p_W − o_W) (4.5); vectors s_T = R_WTᵀ·s_W (4.6).
The task plane is spanned by x̂, ŷ; planar quantities are the first two components and the
torque about ẑ.

Wrench convention: the wrench passed in is the external wrench on the rod/tool transmitted to
the sensor (quasi-static, so its force is the surface's force on the rod: f_y ≥ 0 while the rod
pushes on the surface), with the torque taken about the sensor origin.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from .quaternion import quat_to_matrix


@dataclass(frozen=True)
class PlanarWrench:
    """Wrench in the task plane: forces f_x, f_y [N] along x̂, ŷ and torque τ [N·m] about ẑ."""

    f_x_n: float
    f_y_n: float
    tau_nm: float

    def __post_init__(self) -> None:
        _checks.finite("f_x_n", self.f_x_n, "N")
        _checks.finite("f_y_n", self.f_y_n, "N")
        _checks.finite("tau_nm", self.tau_nm, "N·m")

    def as_array(self) -> np.ndarray:
        """(f_x [N], f_y [N], τ [N·m])."""
        return np.array([self.f_x_n, self.f_y_n, self.tau_nm])


def torque_at_gripping_point(
    tau_sensor_nm: float, f_x_n: float, f_y_n: float, t_x_m: float, t_y_m: float
) -> float:
    """Torque about ẑ at the gripping point [N·m] from the torque about the sensor (4.25).

    τ = τ_w − (t_x·f_y − t_y·f_x), with t = (t_x, t_y) [m] the task-plane vector FROM the
    sensor TO the gripping point and (f_x, f_y) [N] the planar force. Derivation: the torque
    about the sensor is (c − s) × f = (c − g) × f + t × f, so τ_g = τ_w − (t × f)_z, the
    thesis's sign.
    """
    tau_w = _checks.finite("tau_sensor_nm", tau_sensor_nm, "N·m")
    fx = _checks.finite("f_x_n", f_x_n, "N")
    fy = _checks.finite("f_y_n", f_y_n, "N")
    tx = _checks.finite("t_x_m", t_x_m, "m")
    ty = _checks.finite("t_y_m", t_y_m, "m")
    return tau_w - (tx * fy - ty * fx)


@dataclass(frozen=True, eq=False)
class TaskFrame:
    """Task frame T in the world frame W: ``rotation_wt`` = R_WT = [x̂ ŷ ẑ], ``origin_w`` [m].

    Build it with :meth:`from_surface`. All point arguments are [m]; vectors carry whatever
    unit they have (m, m/s, N, N·m).
    """

    rotation_wt: np.ndarray
    origin_w: np.ndarray

    def gripper_vs_normal_rad(self, approach_axis_w: np.ndarray) -> float:
        """Angle [rad] of the gripper's approach axis from −ŷ (the surface normal), about ẑ.

        Positive turns the approach axis towards +x̂ (Table 5.1: 45° for S, 0° for P1, P2);
        the inverse of the simulator's gripper_quaternion.
        """
        a = self.rotation_wt.T @ _checks.vector("approach_axis_w", approach_axis_w, 3, "")
        return float(np.arctan2(a[0], -a[1]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "rotation_wt", _checks.matrix3("rotation_wt", self.rotation_wt))
        object.__setattr__(self, "origin_w", _checks.vector("origin_w", self.origin_w, 3, "m"))
        self.rotation_wt.setflags(write=False)
        self.origin_w.setflags(write=False)

    @classmethod
    def from_surface(
        cls,
        surface_position_w: np.ndarray,
        surface_quat_xyzw: np.ndarray,
        grasp_axis_w: np.ndarray,
        origin_w: np.ndarray | None = None,
        max_grasp_axis_tilt_rad: float = math.radians(10.0),
    ) -> "TaskFrame":
        """Build the task frame from the surface pose and the grasp axis.

        The surface pose: position [m] and quaternion xyzw, world frame; the surface normal is
        the surface frame's +z. The grasp axis: a world vector.

        The grasp axis must lie in the surface plane (4.4–4.6 require ẑ ⟂ ŷ); it is projected
        onto the plane, and a ValueError is raised if it is tilted out of the plane by more
        than ``max_grasp_axis_tilt_rad`` [rad]. ``origin_w`` [m] (e.g. the gripping point at the
        start of the task) is projected onto the surface plane; by default the origin is the
        surface pose's position.
        """
        p_s = _checks.vector("surface_position_w", surface_position_w, 3, "m")
        y_hat = quat_to_matrix(surface_quat_xyzw)[:, 2]
        axis = _checks.vector("grasp_axis_w", grasp_axis_w, 3)
        n = float(np.linalg.norm(axis))
        if n < 1e-9:
            raise ValueError("grasp_axis_w has zero norm")
        axis = axis / n
        tilt = math.asin(min(1.0, abs(float(axis @ y_hat))))
        limit = _checks.non_negative("max_grasp_axis_tilt_rad", max_grasp_axis_tilt_rad, "rad")
        if tilt > limit:
            raise ValueError(
                f"grasp axis is tilted {math.degrees(tilt):.1f} deg out of the surface plane "
                f"(limit {math.degrees(limit):.1f} deg): the fingertip normal must be parallel "
                "to the surface (thesis 4.2)"
            )
        z_hat = axis - (axis @ y_hat) * y_hat
        z_hat /= np.linalg.norm(z_hat)
        x_hat = np.cross(y_hat, z_hat)
        if origin_w is None:
            o = p_s
        else:
            o = _checks.vector("origin_w", origin_w, 3, "m")
            o = o - ((o - p_s) @ y_hat) * y_hat
        return cls(np.column_stack([x_hat, y_hat, z_hat]), o)

    # -- axes ------------------------------------------------------------------------------
    @property
    def x_hat_w(self) -> np.ndarray:
        return self.rotation_wt[:, 0].copy()

    @property
    def y_hat_w(self) -> np.ndarray:
        """Surface normal (world)."""
        return self.rotation_wt[:, 1].copy()

    @property
    def z_hat_w(self) -> np.ndarray:
        """Grasp axis (world)."""
        return self.rotation_wt[:, 2].copy()

    # -- transforms (4.5, 4.6) ---------------------------------------------------------------
    def point_to_task(self, p_w: np.ndarray) -> np.ndarray:
        """World point [m] → task coordinates (x, y, z) [m] (4.5); y: height above the surface."""
        return self.rotation_wt.T @ (_checks.vector("p_w", p_w, 3, "m") - self.origin_w)

    def vector_to_task(self, s_w: np.ndarray) -> np.ndarray:
        """World vector → task components (4.6)."""
        return self.rotation_wt.T @ _checks.vector("s_w", s_w, 3)

    def point_to_world(self, p_t: np.ndarray) -> np.ndarray:
        """Task point (x, y) or (x, y, z) [m] → world [m]."""
        return self.rotation_wt @ _pad3("p_t", p_t) + self.origin_w

    def project_wrench(self, force_w: np.ndarray, torque_w: np.ndarray) -> PlanarWrench:
        """Project a world wrench onto the task plane.

        World wrench (force [N], torque [N·m] about the sensor origin) → planar (f_x, f_y [N],
        τ about ẑ [N·m]) about the same point (4.6, first two components).
        """
        f_t = self.vector_to_task(_checks.vector("force_w", force_w, 3, "N"))
        t_t = self.vector_to_task(_checks.vector("torque_w", torque_w, 3, "N·m"))
        return PlanarWrench(float(f_t[0]), float(f_t[1]), float(t_t[2]))

    def planar_wrench_at_gripping_point(
        self,
        force_w: np.ndarray,
        torque_w: np.ndarray,
        sensor_position_w: np.ndarray,
        gripping_point_w: np.ndarray,
    ) -> PlanarWrench:
        """Map a world wrench about the sensor origin to the planar wrench at the gripping point.

        The torque is moved to the gripping point (4.25); positions in world [m].
        """
        w = self.project_wrench(force_w, torque_w)
        t = self.vector_to_task(
            _checks.vector("gripping_point_w", gripping_point_w, 3, "m")
            - _checks.vector("sensor_position_w", sensor_position_w, 3, "m")
        )
        tau = torque_at_gripping_point(w.tau_nm, w.f_x_n, w.f_y_n, float(t[0]), float(t[1]))
        return PlanarWrench(w.f_x_n, w.f_y_n, tau)


def _pad3(name: str, v: np.ndarray) -> np.ndarray:
    arr = np.asarray(v, dtype=float).reshape(-1)
    if arr.shape == (2,):
        arr = np.append(arr, 0.0)
    return _checks.vector(name, arr, 3)
