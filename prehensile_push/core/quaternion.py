"""Unit quaternions in ROS order (x, y, z, w) and their rotation matrices.

A quaternion q_AB (xyzw) rotates vectors from frame B into frame A: v_A = R(q_AB)·v_B, the
same meaning as ``geometry_msgs/Quaternion`` in a ``Pose`` of frame B expressed in A.
"""
from __future__ import annotations

import numpy as np

from . import _checks

_NORM_TOL = 1e-9


def quat_normalize(q_xyzw: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (x, y, z, w); ValueError for NaN/inf or a (near) zero one."""
    q = _checks.vector("quaternion (x, y, z, w)", q_xyzw, 4)
    n = float(np.linalg.norm(q))
    if n < _NORM_TOL:
        raise ValueError("quaternion (x, y, z, w) has zero norm")
    return q / n


def quat_to_matrix(q_xyzw: np.ndarray) -> np.ndarray:
    """3x3 rotation matrix of the quaternion (x, y, z, w) (normalised first)."""
    x, y, z, w = quat_normalize(q_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(rotation: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (x, y, z, w), w ≥ 0, of a rotation matrix (Shepperd's method)."""
    m = _checks.matrix3("rotation", rotation)
    trace = np.trace(m)
    if trace > 0.0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return -q if q[3] < 0.0 else q


def quat_multiply(q1_xyzw: np.ndarray, q2_xyzw: np.ndarray) -> np.ndarray:
    """Hamilton product q1 ⊗ q2 (x, y, z, w): the rotation q2 followed by q1."""
    x1, y1, z1, w1 = _checks.vector("q1 (x, y, z, w)", q1_xyzw, 4)
    x2, y2, z2, w2 = _checks.vector("q2 (x, y, z, w)", q2_xyzw, 4)
    return np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )


def quat_from_axis_angle(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Return the unit quaternion (x, y, z, w) of a rotation by ``angle_rad`` [rad] about axis."""
    a = _checks.vector("axis", axis, 3)
    n = float(np.linalg.norm(a))
    if n < _NORM_TOL:
        raise ValueError("axis has zero norm")
    half = 0.5 * _checks.finite("angle_rad", angle_rad, "rad")
    return np.concatenate([a / n * np.sin(half), [np.cos(half)]])
