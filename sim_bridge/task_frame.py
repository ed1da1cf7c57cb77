"""The task frame in the simulator (METHOD.md, 4.4–4.6).

ŷ = surface normal, ẑ = grasp axis (the tool frame's y, towards the left finger) projected on
the surface plane, x̂ = ŷ × ẑ; origin on the surface. r = contact point − gripping point,
l = |r|, θ = atan2(r_x, −r_y).
"""
import numpy as np

from .floats import cross, cx, quat_from_matrix, rot


def task_frame_rows(grasp_axis, normal):
    """Rows of R_WT = [x̂ ŷ ẑ] (plain floats) for the tool's grasp axis and the surface normal.

    The one construction of the task frame from the gripper: the world's set-up and each step.
    """
    gx, gy, gz = grasp_axis
    n = normal
    dn = gx * n[0] + gy * n[1] + gz * n[2]
    zx, zy, zz = gx - dn * n[0], gy - dn * n[1], gz - dn * n[2]
    zn = (zx * zx + zy * zy + zz * zz) ** 0.5
    zx, zy, zz = zx / zn, zy / zn, zz / zn
    xx, xy, xz = cx(n, (zx, zy, zz))
    return (xx, n[0], zx), (xy, n[1], zy), (xz, n[2], zz)


def task_axes(surface_quat, grasp_yaw_rad: float = 0.0) -> np.ndarray:
    """Columns x̂, ŷ, ẑ (world) of the nominal task frame for a grasp axis at yaw.

    The grasp axis lies in the surface plane at ``grasp_yaw_rad`` (yaw 0: x̂ = surface x,
    ẑ = −surface y).
    """
    S = rot(surface_quat)
    y = S[:, 2]
    x = np.cos(grasp_yaw_rad) * S[:, 0] + np.sin(grasp_yaw_rad) * S[:, 1]
    z = cross(x, y)
    return np.column_stack([x, y, z])


def gripper_quaternion(surface_quat, gripper_vs_normal_rad: float = 0.0,
                       grasp_yaw_rad: float = 0.0) -> np.ndarray:
    """Tool-frame (gripping point) orientation, xyzw, of a gripper tilted about the grasp axis.

    The approach axis makes the angle ``gripper_vs_normal_rad`` with −(surface normal)
    (Table 5.1: 45° for S, 0° for P1), the grasp axis parallel to the surface. Tool frame (PR2):
    x = approach, y = grasp axis (task ẑ, towards the left finger), z = x × y. Positive tilt
    turns the approach axis towards +x̂.
    """
    T = task_axes(surface_quat, grasp_yaw_rad)
    xh, yh, zh = T[:, 0], T[:, 1], T[:, 2]
    ax = -np.cos(gripper_vs_normal_rad) * yh + np.sin(gripper_vs_normal_rad) * xh
    R = np.column_stack([ax, zh, cross(ax, zh)])
    return quat_from_matrix(R)
