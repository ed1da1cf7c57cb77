"""Ground truth: the rod's state (l, θ) as the thesis defines it, from the simulator's physics.

While in contact the contact point is the actual one with the table (the force-weighted mean of
the rod–table contact points), otherwise the rod's lowest point (the lower cap centre minus its
radius along the normal: the point that will touch). The axis angle is reported beside it, and
the rod's angle and slide relative to the gripper.
"""
from dataclasses import dataclass

import numpy as np

from prehensile_push.core import state_from_contact_vector

from .floats import rot


@dataclass
class GroundTruth:
    l_m: float
    theta_rad: float
    axis_theta_rad: float
    in_contact: bool
    contact_force: np.ndarray  # surface force on the rod in the task frame (f_x, f_y, f_z), N
    object_dropped: bool
    contact_point_world: np.ndarray = None
    contact_force_world: np.ndarray = None
    r_task: np.ndarray = None  # (r_x, r_y)
    grasp_angle_rad: float = 0.0  # rod axis angle about the grasp axis relative to the gripper
    grasp_slide_m: float = 0.0  # rod centre's position along its axis from the gripping point


def ground_truth(table_contacts, T: np.ndarray, g: np.ndarray, gq: np.ndarray, rod,
                 no_grasp_steps: int) -> GroundTruth:
    """Return the truth from the rod–table contacts [(point, force on the rod, link)], world.

    ``T``: task frame columns x̂, ŷ, ẑ; ``g``, ``gq``: gripping point and tool orientation;
    ``rod``: the :class:`~sim_bridge.rod.Rod`. Dropped: no tip has held it for more than 50
    steps (``no_grasp_steps``) or its centre is farther from the gripping point than its length.
    """
    Fw = np.zeros(3)
    P = np.zeros(3)
    n_sum = 0.0
    for pt, f, _ in table_contacts:
        n = max(float(np.dot(f, T[:, 1])), 0.0)
        Fw += f
        P += n * pt
        n_sum += n
    in_contact = n_sum > 1e-4
    cp = P / n_sum if in_contact else rod.lowest_point(T[:, 1])
    r = cp - g
    rx, ry = float(np.dot(r, T[:, 0])), float(np.dot(r, T[:, 1]))
    pos, u = rod.down_axis(T[:, 1])
    ax = float(np.arctan2(np.dot(u, T[:, 0]), -np.dot(u, T[:, 1])))
    # rod relative to the gripper: angle about the grasp axis and slide along the axis
    Rg = rot(gq)
    ug = Rg.T @ u  # rod axis in the tool frame (x approach, z = x × grasp)
    grasp_angle = float(np.arctan2(ug[2], ug[0]))
    slide = float(np.dot(pos - g, u))
    l_true, theta_true = state_from_contact_vector(rx, ry)
    return GroundTruth(
        l_m=l_true, theta_rad=theta_true, axis_theta_rad=ax,
        in_contact=bool(in_contact), contact_force=T.T @ Fw,
        object_dropped=bool(no_grasp_steps > 50 or np.linalg.norm(pos - g) > rod.length),
        contact_point_world=cp, contact_force_world=Fw, r_task=np.array([rx, ry]),
        grasp_angle_rad=grasp_angle, grasp_slide_m=slide)
