"""TaskGeometry says why it has no task frame, once per refusal, instead of waiting in silence."""
import math

import prehensile_push.ros as ros
from prehensile_push.nodes.task_geometry import TaskGeometry


def arm_tilted(deg: float) -> "ros.PoseStamped":
    """The gripper turned about world x̂: its grasp axis (tool y) out of a level table."""
    arm = ros.PoseStamped()
    arm.pose.position.z = 0.2
    arm.pose.orientation.x = math.sin(math.radians(deg) / 2.0)
    arm.pose.orientation.w = math.cos(math.radians(deg) / 2.0)
    return arm


def test_a_grasp_axis_out_of_the_plane_is_told_once_per_refusal():
    told: list[str] = []
    geometry = TaskGeometry(on_error=told.append)
    surface = ros.PoseStamped()
    surface.pose.orientation.w = 1.0  # level
    geometry.on_surface(surface)
    for deg in (15.0, 15.02, 15.04, 14.9, 15.3):  # re-tried at each arm pose (its noise)
        geometry.on_arm_pose(arm_tilted(deg))
    assert not geometry.ready
    assert len(told) == 1 and "grasp axis is tilted 15.0 deg out of the surface plane" in told[0]
    assert told[0].startswith("no task frame:") and "15.3 deg" in geometry.error  # the latest
    geometry.on_arm_pose(arm_tilted(2.0))
    assert geometry.ready and geometry.error is None
    geometry.on_arm_pose(arm_tilted(20.0))  # the frame stands (built once per surface) ...
    assert geometry.ready
    geometry.on_surface(surface)  # ... until a new surface: rebuilt from this tilt, refused
    assert not geometry.ready and len(told) == 2
