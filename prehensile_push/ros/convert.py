"""Message ⇄ numpy: stamps, poses and wrenches as the core's plain numbers."""
import math

import numpy as np


def stamp_ns(header) -> int:
    """Return a std_msgs/Header's stamp in nanoseconds."""
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def pose_arrays(pose) -> tuple[np.ndarray, np.ndarray]:
    """geometry_msgs/Pose → (position [m], quaternion xyzw)."""
    p, q = pose.position, pose.orientation
    return np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w])


def set_pose(pose, position: np.ndarray, quat_xyzw: np.ndarray) -> None:
    """Write (position [m], quaternion xyzw) into a geometry_msgs/Pose."""
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in position)
    (pose.orientation.x, pose.orientation.y, pose.orientation.z,
     pose.orientation.w) = (float(v) for v in quat_xyzw)


def wrench_arrays(wrench) -> tuple[np.ndarray, np.ndarray]:
    """geometry_msgs/Wrench → (force [N], torque [N·m])."""
    f, t = wrench.force, wrench.torque
    return np.array([f.x, f.y, f.z]), np.array([t.x, t.y, t.z])


def all_finite(*arrays) -> bool:
    """Whether every element of every array is finite."""
    return all(np.all(np.isfinite(a)) for a in arrays)


def wrench_finite(wrench) -> bool:
    """Whether all six components of a geometry_msgs/Wrench are finite."""
    f, t = wrench.force, wrench.torque
    return all(map(math.isfinite, (f.x, f.y, f.z, t.x, t.y, t.z)))


def clock_ns_function(clock):
    """Return a plain function reading a node clock's time [ns] (ours has ``now_ns``).

    For the per-sample paths (1 kHz): rclpy's ``now().nanoseconds`` builds a Time each call.
    """
    now_ns = getattr(clock, "now_ns", None)
    return now_ns if now_ns is not None else (lambda: clock.now().nanoseconds)
