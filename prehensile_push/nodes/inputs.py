"""The nodes' subscriptions to the topic contract, each behind its InputGuard (ros/input_guard.py).

One function per input the nodes share, so each topic's frame id, rate limit and range check
(README "Topics") is written once: a sample in another frame, stamped ahead of the node's clock
or older than the last, out of range, or beyond ``FLOOD_FACTOR`` times the topic's nominal rate
is refused, counted on /diagnostics and logged at most once a second.
"""
import math
from typing import Callable

import prehensile_push.ros as ros
from prehensile_push.interfaces import WRENCH_QOS, TaskStatus
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.input_guard import (
    InputGuard, guarded_subscription, pose_in_range, twist_in_range, wrench_in_range,
)

#: A subscription takes up to this many times its topic's nominal rate; the rest is a flood.
FLOOD_FACTOR = 2.0
#: On-change and latched topics (status, surface, payload): a few a second at most [Hz].
ON_CHANGE_HZ = 50.0


def compensated_wrench(node, callback: Callable, sensor_frame: str) -> InputGuard:
    """Subscribe to /wrist_ft/wrench (1 kHz, ``sensor_frame`` in the node's namespace)."""
    return guarded_subscription(node, ros.WrenchStamped, "wrist_ft/wrench", callback, WRENCH_QOS,
                                frame_ids=(frame_id(node, sensor_frame),),
                                max_rate_hz=FLOOD_FACTOR * 1000.0, check=wrench_in_range,
                                stamps_unique=True)  # one per raw reading: a repeat is a replay


def arm_pose(node, callback: Callable) -> InputGuard:
    """Subscribe to /arm/pose (100 Hz, world)."""
    return guarded_subscription(node, ros.PoseStamped, "arm/pose", callback, 10,
                                frame_ids=("world",), max_rate_hz=FLOOD_FACTOR * 100.0,
                                check=pose_in_range)


def surface_pose(node, callback: Callable) -> InputGuard:
    """Subscribe to /surface/pose (latched, world)."""
    return guarded_subscription(node, ros.PoseStamped, "surface/pose", callback,
                                ros.qos_profile_latched, frame_ids=("world",),
                                max_rate_hz=ON_CHANGE_HZ, check=pose_in_range)


def payload_weight(node, callback: Callable) -> InputGuard:
    """Subscribe to the latched payload weight (world)."""
    return guarded_subscription(node, ros.WrenchStamped, "wrist_ft/payload_weight", callback,
                                ros.qos_profile_latched, frame_ids=("world",),
                                max_rate_hz=ON_CHANGE_HZ, check=wrench_in_range)


def task_status(node, callback: Callable) -> InputGuard:
    """Subscribe to /task/status (latched JSON).

    A payload that is no task status is refused, not read as "no task" (what
    TaskStatus.decode makes of garbage).
    """
    def is_status(message) -> str | None:
        status = TaskStatus.decode(message.data)
        if not isinstance(status.phase, str):
            return "not a task status"
        goal = (status.goal_l_m, status.goal_theta_rad)
        if not all(v is None or (isinstance(v, (int, float)) and math.isfinite(v)
                                 and abs(v) <= 10.0) for v in goal):
            return "task status with a non-finite or far-off goal"
        return None
    return guarded_subscription(node, ros.String, "task/status", callback,
                                ros.qos_profile_latched, max_rate_hz=ON_CHANGE_HZ,
                                check=is_status, stamped=False)


def planner_set_point(node, msg_type: type, topic: str, callback: Callable) -> InputGuard:
    """Subscribe to a 100 Hz set point or the estimator's contact wrench.

    /planner/pose_desired in world; /planner/twist_desired, /planner/wrench_desired and
    /object/contact_wrench in surface_task.
    """
    frame = "world" if msg_type is ros.PoseStamped else frame_id(node, "surface_task")
    check = {ros.PoseStamped: pose_in_range, ros.WrenchStamped: wrench_in_range,
             ros.TwistStamped: twist_in_range}[msg_type]
    return guarded_subscription(node, msg_type, topic, callback, 10, frame_ids=(frame,),
                                max_rate_hz=FLOOD_FACTOR * 100.0, check=check)


def object_state(node, callback: Callable) -> InputGuard:
    """Subscribe to /object/state (100 Hz, grasp_task)."""
    def in_range(message) -> str | None:
        p = message.pose.pose.position
        if not all(abs(v) <= 10.0 for v in (p.x, p.y, p.z)):  # NaN fails too
            return "estimate non-finite or beyond 10 m"
        return None
    return guarded_subscription(node, ros.PoseWithCovarianceStamped, "object/state", callback,
                                10, frame_ids=(frame_id(node, "grasp_task"),),
                                max_rate_hz=FLOOD_FACTOR * 100.0, check=in_range)
