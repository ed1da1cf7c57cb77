"""What the simulated robot offers RViz and Foxglove: its URDF, link TF, truth frames, markers.

Per arm (topics relative, as every topic of the bridge; ``/tf`` and ``/tf_static`` global):

    robot_description  std_msgs/String        latched   the URDF the simulator loads
    /tf_static         tf2_msgs/TFMessage     latched   world → base_link (the robot stands at the
                                                        world origin) and, with publish_link_tf,
                                                        the URDF's fixed joints
    /tf                tf2_msgs/TFMessage     viz rate  with publish_link_tf: the moving links from
                                                        the joint states (robot_state_publisher's
                                                        job where it runs: set it false there);
                                                        always: world → surface_true → contact_true
    markers            MarkerArray            viz rate  table, rod as simulated, true contact

The truth frames and markers are sim only: no controller reads them (README "Topics"). Link
transforms are the URDF's forward kinematics from the joint states (prehensile_push/viz/frames.py,
what robot_state_publisher computes), not PyBullet's link poses: the same numbers either way
(test_viz_frames.py, 2e-7 m), and the same code robot_state_publisher's users would check against.
"""
from __future__ import annotations

import numpy as np

import prehensile_push.ros as ros
from prehensile_push.core import contact_vector_from_state
from prehensile_push.viz.frames import (
    FrameTransform, task_chain, urdf_joints, urdf_link_transforms,
)
from prehensile_push.viz.ros_out import marker_array, tf_message
from prehensile_push.viz.scene import TruthInputs, truth_scene

from .scene import URDF_PATH

#: tf2_ros's TransformBroadcaster QoS (depth 100, reliable, volatile).
TF_QOS = ros.QoSProfile(depth=100)


class BridgeViz:
    """The bridge's RViz/Foxglove topics for its arms (see the module docstring)."""

    def __init__(self, node, arms, publish_link_tf: bool) -> None:
        self.node, self.arms, self.publish_link_tf = node, arms, publish_link_tf
        self.urdf = open(URDF_PATH, encoding="utf-8").read()
        self.joints = urdf_joints(self.urdf)
        self.tf_pub = node.create_publisher(ros.TFMessage, "/tf", TF_QOS)
        self.static_pub = node.create_publisher(ros.TFMessage, "/tf_static",
                                                ros.qos_profile_latched)
        self.description_pubs = [node.create_publisher(ros.String, arm.topic("robot_description"),
                                                       ros.qos_profile_latched) for arm in arms]
        self.marker_pubs = [node.create_publisher(ros.MarkerArray, arm.topic("markers"), 10)
                            for arm in arms]
        self.sent: list[set] = [set() for _ in arms]

    @staticmethod
    def _prefix(arm) -> str:
        return f"{arm.frame_prefix}/" if arm.frame_prefix else ""

    def publish_latched(self, stamp) -> None:
        """Publish the URDF and the static transforms once (latched: late joiners get them)."""
        static: list[FrameTransform] = []
        for arm, pub in zip(self.arms, self.description_pubs):
            pub.publish(ros.String(data=self.urdf))
            root = arm.frame("base_link")
            static.append(FrameTransform("world", root, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))
            if self.publish_link_tf:
                static += urdf_link_transforms(self.joints, {}, self._prefix(arm))[0]
        self.static_pub.publish(tf_message(static, stamp))

    def publish(self, stamp) -> None:
        """Publish the moving transforms of every arm (one TFMessage) and its markers.

        Only what someone reads is built (a C++ node's get_subscription_count() check): the
        scene cost ~0.2 CPU s per simulated s in the bridge over DDS with no viewer.
        """
        tf_wanted = self.tf_pub.get_subscription_count() > 0
        moving: list[FrameTransform] = []
        for k, arm in enumerate(self.arms):
            world = arm.world
            markers_wanted = self.marker_pubs[k].get_subscription_count() > 0
            if not (tf_wanted or markers_wanted):
                continue
            if self.publish_link_tf:
                moving += urdf_link_transforms(self.joints, joint_positions(world),
                                               self._prefix(arm))[1]
            truth = world.ground_truth()
            g, _ = world.gripping_point_pose()
            T = world.task_frame()
            # out of contact the frame sits at the rod's lower tip, as /sim/object_state_true
            r_x, r_y = contact_vector_from_state(truth.l_m, truth.theta_rad)
            contact = g + T @ np.array([r_x, r_y, 0.0])
            surface_pos, _ = world.surface_pose()
            moving += task_chain(arm.frame("surface_true"), T, surface_pos,
                                 arm.frame("contact_true"), contact, truth.theta_rad)
            if not markers_wanted:
                continue
            table_pos, table_quat = world.table_pose()
            table = world.cfg.table
            rod_pos, rod_quat = world.rod_pose()
            specs = truth_scene(TruthInputs(
                table_pos, table_quat, (table.size_xy_m[0], table.size_xy_m[1], table.height_m),
                rod_pos, rod_quat, world.rod_length, world.rod_radius,
                truth.contact_point_world if truth.in_contact else None))
            self.marker_pubs[k].publish(marker_array(specs, stamp, self.sent[k]))
        if tf_wanted:
            self.tf_pub.publish(tf_message(moving, stamp))


def joint_positions(world) -> dict[str, float]:
    """Every joint's position, arm [rad] and fingers [m], by URDF joint name."""
    names, position, _, _ = world.arm_joint_states()
    finger_names, finger_position, _, _ = world.gripper_joint_states()
    return dict(zip(list(names) + list(finger_names),
                    [float(v) for v in position] + [float(v) for v in finger_position]))
