"""The state estimator's RViz/Foxglove outputs: its frames on /tf and its markers.

    in   planner/wrench_desired  geometry_msgs/WrenchStamped  f_d,y, for its arrow
         gripper/force_command   std_msgs/Float64             the grip N, for the tips' arrows
         surface/mu_estimate     std_msgs/Float64             μ_s for the friction cone (until the
                                                              planner has one: viz_friction_mu)
    out  /tf      tf2_msgs/TFMessage   world → surface_task → grasp_task → contact_estimate
         markers  MarkerArray          the estimate's scene (prehensile_push/viz/scene.py)

Published at ``viz_rate_hz`` (sim time; 0: off), both with the same stamp, so a viewer finds the
frames of every marker. What the estimator believes only: the calibrated surface, not the true one
(the bridge draws the truth, sim only). The markers are built by the pure viz.scene; this class
only keeps the latest inputs and publishes.
"""
from __future__ import annotations

import math

import prehensile_push.ros as ros
from prehensile_push.nodes import inputs as node_inputs
from prehensile_push.ros.frame_names import frame_id
from prehensile_push.ros.input_guard import guarded_subscription
from prehensile_push.viz.frames import task_chain
from prehensile_push.viz.ros_out import marker_array, tf_message
from prehensile_push.viz.scene import EstimateInputs, estimate_scene

#: tf2_ros's TransformBroadcaster QoS (depth 100, reliable, volatile).
TF_QOS = ros.QoSProfile(depth=100)


class EstimatorViz:
    """Keeps the estimator's latest inputs for its scene; publishes /tf and ``markers``."""

    def __init__(self, node, geometry, wrench, rate_hz: float, friction_mu: float) -> None:
        self.node, self.geometry, self.wrench = node, geometry, wrench
        self.estimate = None
        self.desired_normal_n: float | None = None
        self.grip_n: float | None = None
        self.mu = friction_mu
        self.sent: set = set()
        if rate_hz <= 0.0:
            return
        self.tf_pub = node.create_publisher(ros.TFMessage, "/tf", TF_QOS)
        self.marker_pub = node.create_publisher(ros.MarkerArray, "markers", 10)
        node_inputs.planner_set_point(node, ros.WrenchStamped, "planner/wrench_desired",
                                      self.on_desired)
        guarded_subscription(node, ros.Float64, "gripper/force_command", self.on_grip, 10,
                             max_rate_hz=node_inputs.FLOOD_FACTOR * 50.0, stamped=False)
        guarded_subscription(node, ros.Float64, "surface/mu_estimate", self.on_mu, 10,
                             max_rate_hz=node_inputs.ON_CHANGE_HZ, stamped=False)
        node.create_timer(1.0 / rate_hz, self.publish)

    def on_desired(self, message) -> None:
        self.desired_normal_n = float(message.wrench.force.y)

    def on_grip(self, message) -> None:
        if math.isfinite(message.data):
            self.grip_n = float(message.data)

    def on_mu(self, message) -> None:
        if math.isfinite(message.data) and message.data >= 0.0:
            self.mu = float(message.data)

    def publish(self) -> None:
        # Like a C++ node checking get_subscription_count(): nothing is built for no reader
        # (it cost ~0.1 CPU s per simulated s over DDS when nobody watched).
        tf_wanted = self.tf_pub.get_subscription_count() > 0
        markers_wanted = self.marker_pub.get_subscription_count() > 0
        if not self.geometry.ready or not (tf_wanted or markers_wanted):
            return
        frame = self.geometry.frame
        gripper = self.geometry.gripper_position_w
        e = self.estimate
        wrench = self.wrench.value
        inputs = EstimateInputs(
            frame.rotation_wt, frame.origin_w, gripper,
            e.l_m if e is not None else None, e.theta_rad if e is not None else None,
            e.variance_m2 if e is not None else None,
            (float(wrench[0]), float(wrench[1])) if wrench is not None else None,
            self.desired_normal_n, self.grip_n, self.mu)
        stamp = self.node.get_clock().now().to_msg()
        contact = None
        if e is not None and math.isfinite(e.r_x_m) and math.isfinite(e.theta_rad):
            contact = gripper + frame.rotation_wt @ [e.r_x_m, e.r_y_m, 0.0]
        transforms = task_chain("surface_task", frame.rotation_wt, frame.origin_w,
                                "contact_estimate" if contact is not None else None, contact,
                                e.theta_rad if contact is not None else 0.0, "grasp_task",
                                gripper)

        def named(frame_name: str) -> str:
            return frame_id(self.node, frame_name)

        if tf_wanted:
            self.tf_pub.publish(tf_message(transforms, stamp, named))
        if markers_wanted:
            self.marker_pub.publish(marker_array(estimate_scene(inputs), stamp, self.sent,
                                                 named))
