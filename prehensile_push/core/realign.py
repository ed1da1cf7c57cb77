"""Re-aligning the gripper to a surface found by touch (issue 14; pure, numpy).

Where the table is unknown the gripper starts square to the *believed* table (the prior); once
the touches have found the real one, the grasp is off its normal by the tilt (10° on a table
tilted 10° about the grasp axis: past the planner's 10° orientation tolerance with the
estimate's error, so P1 was refused), and the grasp axis may stand out of the found plane
(10° on a table tilted about x̂, at TaskFrame's limit). :func:`aligned_rotation` gives the tool
orientation that keeps the grasp's angle to the normal (Table 5.1, about the grasp axis) what it
was set up to be against the believed normal, with the grasp axis in the found plane (4.4:
ẑ ⟂ ŷ); :func:`turned_about_grasp_axis` sets the angle alone and leaves the grasp axis where it
was (the surface probe's default: turning the axis into the plane too cost P1 in closed loop,
README "Unknown surface"). The turn is about the gripping point, so the held rod's tip swings
with it: :func:`lowest_tip_height_m` follows the tip (the contact vector the touches measured,
never the simulator's) along the turn, for the lift that clears the surface first.

Tool frame (PR2 l_gripper_tool_frame): x the approach axis (along the fingers), y the grasp axis.
"""
from __future__ import annotations

import numpy as np

from .frames import TaskFrame

#: the tool frame's approach (x) and grasp (y) axes
APPROACH_IN_TOOL = np.array([1.0, 0.0, 0.0])
GRASP_IN_TOOL = np.array([0.0, 1.0, 0.0])


def _unit(v: np.ndarray, name: str) -> np.ndarray:
    v = np.asarray(v, float)
    norm = float(np.linalg.norm(v))
    if v.shape != (3,) or not np.all(np.isfinite(v)) or norm < 1e-9:
        raise ValueError(f"{name} must be a finite non-zero 3-vector, got {v.tolist()}")
    return v / norm


def _task_axes(rotation_w: np.ndarray, normal_w: np.ndarray) -> tuple[np.ndarray, ...]:
    """(x̂, ŷ, ẑ) of the task frame the tool at ``rotation_w`` makes with ``normal_w`` (4.4)."""
    n = _unit(normal_w, "normal_w")
    grasp = np.asarray(rotation_w, float) @ GRASP_IN_TOOL
    z = grasp - (grasp @ n) * n
    norm = float(np.linalg.norm(z))
    if norm < 1e-6:
        raise ValueError("the grasp axis is along the normal: no task plane")
    z /= norm
    return np.cross(n, z), n, z


def gripper_to_normal_rad(rotation_w: np.ndarray, normal_w: np.ndarray) -> float:
    """Return the grasp's angle to ``normal_w`` about the grasp axis [rad] (TaskFrame's rule)."""
    frame = TaskFrame(np.column_stack(_task_axes(rotation_w, normal_w)), np.zeros(3))
    return frame.gripper_vs_normal_rad(np.asarray(rotation_w, float) @ APPROACH_IN_TOOL)


def aligned_rotation(rotation_w: np.ndarray, normal_w: np.ndarray,
                     gripper_to_normal: float) -> np.ndarray:
    """Return the tool orientation at ``gripper_to_normal`` [rad] to ``normal_w``.

    The grasp axis is the current one projected into the plane ⟂ ``normal_w`` (its sense kept),
    the approach axis turned from −n̂ towards +x̂ by the angle (x̂ = n̂ × ẑ, TaskFrame's sign).
    """
    x, n, z = _task_axes(rotation_w, normal_w)
    approach = -np.cos(gripper_to_normal) * n + np.sin(gripper_to_normal) * x
    return np.column_stack([approach, z, np.cross(approach, z)])


def turned_about_grasp_axis(rotation_w: np.ndarray, normal_w: np.ndarray,
                            gripper_to_normal: float) -> np.ndarray:
    """Return the tool turned about its own grasp axis to ``gripper_to_normal`` [rad].

    The grasp axis stays where it is (out of the found plane by what it was): only the angle
    that the primitives' rule checks (Table 5.1) is set. The approach axis a(δ) = cos δ·a₀ +
    sin δ·(g × a₀) is made ⟂ cos φ·x̂ + sin φ·n̂ (its angle atan2(a·x̂, −a·n̂) = φ), on the side
    that points into the surface.
    """
    rotation = np.asarray(rotation_w, float)
    x, n, _ = _task_axes(rotation, normal_w)
    g, a0 = rotation @ GRASP_IN_TOOL, rotation @ APPROACH_IN_TOOL
    b0 = np.cross(g, a0)
    w = np.cos(gripper_to_normal) * x + np.sin(gripper_to_normal) * n
    into = -np.cos(gripper_to_normal) * n + np.sin(gripper_to_normal) * x
    delta = float(np.arctan2(-(a0 @ w), b0 @ w))
    if (np.cos(delta) * a0 + np.sin(delta) * b0) @ into < 0.0:
        delta += np.pi
    delta = float(np.arctan2(np.sin(delta), np.cos(delta)))
    k = np.array([[0.0, -g[2], g[1]], [g[2], 0.0, -g[0]], [-g[1], g[0], 0.0]])
    return (np.eye(3) + np.sin(delta) * k + (1.0 - np.cos(delta)) * k @ k) @ rotation


def grasp_axis_tilt_rad(rotation_w: np.ndarray, normal_w: np.ndarray) -> float:
    """Return how far the tool's grasp axis stands out of the plane ⟂ ``normal_w`` [rad]."""
    g = np.asarray(rotation_w, float) @ GRASP_IN_TOOL
    return float(np.arcsin(min(1.0, abs(float(g @ _unit(normal_w, "normal_w"))))))


def within_grasp_tilt(rotation_w: np.ndarray, normal_w: np.ndarray, gripper_to_normal: float,
                      max_tilt_rad: float) -> np.ndarray:
    """Return the tool turned about its grasp axis, the axis brought to ``max_tilt_rad`` [rad].

    :func:`turned_about_grasp_axis` leaves the grasp axis out of the found plane by the table's
    tilt about x̂; TaskFrame refuses past 10° (the fingertip normal parallel to the surface,
    thesis 4.2), and a 10° table found 0.2° steeper was refused (session 25: 4 of 10 runs
    on ±10° about x̂ never started). Past ``max_tilt_rad`` the turn goes on towards
    :func:`aligned_rotation` (the axis in the plane) by the fraction 1 − max/tilt, so the
    axis ends at about the limit: the least turn into the plane that the frame accepts with
    margin (the whole turn into the plane cost P1 on one seed, session 24).
    """
    about = turned_about_grasp_axis(rotation_w, normal_w, gripper_to_normal)
    tilt = grasp_axis_tilt_rad(about, normal_w)
    if tilt <= max_tilt_rad:
        return about
    return turn_between(about, aligned_rotation(rotation_w, normal_w, gripper_to_normal),
                        1.0 - max_tilt_rad / tilt)


def kept_angle_rad(set_up_rad: float, to_found_rad: float, within_rad: float) -> float:
    """Return the grasp's angle to the found normal to turn to [rad].

    Within ``within_rad`` of the angle it was set up with (``set_up_rad``, to the prior's
    normal), as near as that allows to where it is now (``to_found_rad``); 0 turns it all the
    way back to ``set_up_rad``.

    Why not always all the way: the turn is about the grasp axis, so it turns the held rod
    against the table by the same angle between the touches and the task (README "Unknown
    surface": on a table tilted −10° about the grasp axis P1 then started 3° past the friction
    cone's edge and stalled, 0 of 5 seeds within 1.5°, where the x̂ tables, which keep the
    rod's angle, met it in 10 of 10).
    """
    if not within_rad > 0.0:
        return set_up_rad
    return set_up_rad + float(np.clip(to_found_rad - set_up_rad, -within_rad, within_rad))


def rotation_angle_rad(rotation_a_w: np.ndarray, rotation_b_w: np.ndarray) -> float:
    """Return the angle of the rotation from ``rotation_a_w`` to ``rotation_b_w`` [rad]."""
    relative = np.asarray(rotation_b_w, float) @ np.asarray(rotation_a_w, float).T
    return float(np.arccos(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0)))


def turn_between(rotation_a_w: np.ndarray, rotation_b_w: np.ndarray,
                 fraction: float) -> np.ndarray:
    """Return the orientation ``fraction`` (0…1) of the way from a to b about one axis (slerp)."""
    a, b = np.asarray(rotation_a_w, float), np.asarray(rotation_b_w, float)
    angle = rotation_angle_rad(a, b)
    if angle < 1e-9:
        return b.copy()
    relative = b @ a.T
    axis = np.array([relative[2, 1] - relative[1, 2], relative[0, 2] - relative[2, 0],
                     relative[1, 0] - relative[0, 1]]) / (2.0 * np.sin(angle))
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    t = float(np.clip(fraction, 0.0, 1.0)) * angle
    return (np.eye(3) + np.sin(t) * k + (1.0 - np.cos(t)) * k @ k) @ a


def tip_height_m(position_w: np.ndarray, rotation_w: np.ndarray, r_tool_m: np.ndarray,
                 normal_w: np.ndarray, origin_w: np.ndarray) -> float:
    """Return the rod tip's height above the plane [m]: p = g + R·r_tool (the rigid hand map)."""
    tip = np.asarray(position_w, float) + np.asarray(rotation_w, float) @ r_tool_m
    return float(_unit(normal_w, "normal_w") @ (tip - np.asarray(origin_w, float)))


def lowest_tip_height_m(position_w: np.ndarray, rotation_a_w: np.ndarray,
                        rotation_b_w: np.ndarray, r_tool_m: np.ndarray, normal_w: np.ndarray,
                        origin_w: np.ndarray, samples: int = 21) -> float:
    """Return the tip's lowest height above the plane [m] while the tool turns from a to b."""
    return min(tip_height_m(position_w,
                            turn_between(rotation_a_w, rotation_b_w, k / (samples - 1)),
                            r_tool_m, normal_w, origin_w) for k in range(samples))
