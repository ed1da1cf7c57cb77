"""Nodes given bad input: NaN or stale sensor data, zero normal force, impossible goals.
Each must hold safely and keep running — never publish NaN, never open the grip."""
import math

import pytest

import prehensile_push.ros as ros
from prehensile_push.nodes.admittance_controller import AdmittanceControllerNode
from prehensile_push.nodes.grasp_controller import GraspControllerNode
from prehensile_push.nodes.state_estimator import StateEstimatorNode
from prehensile_push.nodes.trajectory_planner import TrajectoryPlannerNode

SIM = ["--ros-args", "-p", "use_sim_time:=true"]
# The tool frame pointing down (approach = −z world), grasp axis along world −y... as the bridge
# has it.
GRIPPER_Q = (-0.7071067811865476, 0.0, 0.7071067811865476, 0.0)


class FakeRobot(ros.Node):
    """Publishes /clock, /surface/pose, /arm/pose and a wrench the test sets.

    At 1 kHz (virtual).
    """

    def __init__(self, context, height_m=0.15):
        super().__init__("fake_robot", context=context, use_global_arguments=False)
        self.sim_ns = 0
        self.height_m = height_m
        self.force_sensor = (0.0, 0.0, 0.0)   # sensor frame [N]
        self.torque_sensor = (0.0, 0.0, 0.0)
        self.clock_pub = self.create_publisher(ros.ClockMsg, "/clock", 10)
        self.pose_pub = self.create_publisher(ros.PoseStamped, "/arm/pose", 10)
        self.wrench_pub = self.create_publisher(ros.WrenchStamped, "/wrist_ft/wrench", 10)
        surface = ros.PoseStamped()
        surface.header.frame_id = "world"
        surface.pose.position.z = 0.45
        self.create_publisher(ros.PoseStamped, "/surface/pose",
                              ros.qos_profile_latched).publish(surface)
        self.commands, self.grips, self.states, self.statuses = [], [], [], []
        self.create_subscription(ros.PoseStamped, "/arm/pose_command", self.commands.append, 10)
        self.create_subscription(ros.Float64, "/gripper/force_command",
                                 lambda m: self.grips.append(m.data), 10)
        self.create_subscription(ros.PoseWithCovarianceStamped, "/object/state",
                                 self.states.append, 10)
        self.create_subscription(ros.String, "/task/status",
                                 lambda m: self.statuses.append(m.data), ros.qos_profile_latched)
        self.create_timer(0.001, self.step)

    def step(self):
        self.sim_ns += 1_000_000
        stamp = ros.Time(nanoseconds=self.sim_ns).to_msg()
        wrench = ros.WrenchStamped()
        wrench.header.stamp, wrench.header.frame_id = stamp, "l_force_torque_link"
        (wrench.wrench.force.x, wrench.wrench.force.y, wrench.wrench.force.z) = self.force_sensor
        (wrench.wrench.torque.x, wrench.wrench.torque.y,
         wrench.wrench.torque.z) = self.torque_sensor
        self.wrench_pub.publish(wrench)
        if self.sim_ns % 10_000_000 == 0:
            pose = ros.PoseStamped()
            pose.header.stamp, pose.header.frame_id = stamp, "world"
            (pose.pose.position.x, pose.pose.position.y,
             pose.pose.position.z) = 0.6, 0.19, 0.45 + self.height_m
            (pose.pose.orientation.x, pose.pose.orientation.y, pose.pose.orientation.z,
             pose.pose.orientation.w) = GRIPPER_Q
            self.pose_pub.publish(pose)
        self.clock_pub.publish(ros.ClockMsg(clock=stamp))


@pytest.fixture
def ctx():
    context = ros.init([], backend="inproc")
    yield context
    ros.shutdown(context)


def publish_set_points(node, y_dot=-0.02, f_d=0.75):
    """What the planner would send: hold x, descend at ẏ_d with f_d,y."""
    pose_pub = node.create_publisher(ros.PoseStamped, "/planner/pose_desired", 10)
    twist_pub = node.create_publisher(ros.TwistStamped, "/planner/twist_desired", 10)
    wrench_pub = node.create_publisher(ros.WrenchStamped, "/planner/wrench_desired", 10)

    def send():
        pose = ros.PoseStamped()
        pose.header.frame_id = "world"  # the contract's frames: the nodes refuse others
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 0.6, 0.19, 0.60
        (pose.pose.orientation.x, pose.pose.orientation.y, pose.pose.orientation.z,
         pose.pose.orientation.w) = GRIPPER_Q
        twist = ros.TwistStamped()
        twist.header.frame_id = "surface_task"
        twist.twist.linear.y = y_dot
        wrench = ros.WrenchStamped()
        wrench.header.frame_id = "surface_task"
        wrench.wrench.force.y = f_d
        pose_pub.publish(pose)
        twist_pub.publish(twist)
        wrench_pub.publish(wrench)
    node.create_timer(0.01, send)


def test_admittance_holds_on_nan_and_stale_wrench_and_never_commands_nan(ctx):
    robot = FakeRobot(ctx)
    AdmittanceControllerNode(context=ctx, use_global_arguments=False, cli_args=SIM)
    publish_set_points(robot)
    ctx.spin(timeout_s=0.5)
    moving = [c.pose.position.z for c in robot.commands]
    assert len(moving) > 30 and moving[-1] < moving[0] - 0.005  # free space: descends at ẏ_d
    robot.force_sensor = (math.nan, 0.0, 0.0)
    ctx.spin(timeout_s=0.5)
    held = [c.pose.position.z for c in robot.commands[-30:]]
    assert max(held) - min(held) < 1e-9  # frozen where it was
    assert all(math.isfinite(c.pose.position.z) for c in robot.commands)


def test_estimator_skips_updates_without_normal_force(ctx):
    robot = FakeRobot(ctx)
    StateEstimatorNode(context=ctx, use_global_arguments=False,
                       cli_args=SIM + ["-p", "initial_r_x_random_m:=0.0"])
    ctx.spin(timeout_s=0.3)  # zero wrench: no contact
    variances = [s.pose.covariance[0] for s in robot.states]
    assert variances and all(b >= a for a, b in zip(variances, variances[1:]))  # only predicted
    assert all(math.isfinite(s.pose.pose.position.x) for s in robot.states)
    robot.force_sensor = (math.inf, math.nan, 0.0)
    ctx.spin(timeout_s=0.3)
    assert all(math.isfinite(s.pose.pose.position.x) for s in robot.states)


def test_grasp_holds_n_max_without_an_estimate_and_never_leaves_its_range(ctx):
    robot = FakeRobot(ctx)
    GraspControllerNode(context=ctx, use_global_arguments=False, cli_args=SIM)
    status = robot.create_publisher(ros.String, "/task/status", ros.qos_profile_latched)
    status.publish(ros.String(data='{"phase":"executing","primitive":"P1","step":0,'
                                   '"goal":{"l_m":0.16,"theta_rad":-0.78}}'))
    publish_set_points(robot)
    ctx.spin(timeout_s=0.5)
    assert robot.grips and all(g == pytest.approx(120.0) for g in robot.grips)
    status.publish(ros.String(data="not json at all"))
    ctx.spin(timeout_s=0.2)
    assert all(5.0 <= g <= 120.0 for g in robot.grips)


def test_planner_refuses_an_unreachable_goal_with_the_reason(ctx):
    robot = FakeRobot(ctx, height_m=0.11)
    TrajectoryPlannerNode(context=ctx, use_global_arguments=False,
                          cli_args=SIM + ["-p", "primitive:=P1", "-p", "goal_theta_deg:=30.0",
                                          "-p", "min_estimation_s:=0.1",
                                          # no compensator here to re-tare
                                          "-p", "retare_before_contact:=false"])
    estimate = robot.create_publisher(ros.PoseWithCovarianceStamped, "/object/state", 10)

    def send_estimate():  # a converged estimate at θ = −45°
        message = ros.PoseWithCovarianceStamped()
        message.header.frame_id = "grasp_task"
        message.pose.pose.position.x, message.pose.pose.position.y = -0.11, -0.11
        message.pose.covariance = [1e-8] + [0.0] * 35
        estimate.publish(message)
    robot.create_timer(0.01, send_estimate)
    ctx.spin(timeout_s=1.0)
    final = robot.statuses[-1]
    assert '"phase":"failed"' in final and "unreachable" in final and "P1 only increases" in final


def _status(phase: str, primitive: str) -> "ros.String":
    return ros.String(data='{"phase":"%s","primitive":"%s","step":0,"model":"sliding"}'
                      % (phase, primitive))


def test_estimator_ties_the_held_bias_only_when_the_plan_estimates_again(ctx):
    """After S the planner estimates again (a sequence): the node ties r̂_x to the held β then.

    Not at a task's end ("done"): no press follows there to separate them.
    """
    node = StateEstimatorNode(context=ctx, use_global_arguments=False, cli_args=SIM)
    est = node.estimator
    for model, f_y in ((node.model.SLIDING, 4.0), (node.model.STATIC, 0.75)):
        est.update(0.01, 0.0, 0.1, 0.0, f_y, -0.05 * f_y, model=model)  # a slide, then held
    held = est._kf.P.copy()
    node.on_status(_status("executing", "S"))
    node.on_status(_status("done", "S"))
    assert (est._kf.P == held).all()  # the end of a task: untied
    node.on_status(_status("executing", "S"))
    node.on_status(_status("estimating", "P1"))
    p_bb = held[1, 1]  # tied at S's 4 N: r̂_x's error is −(β − β̂)/4 N
    assert est._kf.P[0, 0] == pytest.approx(held[0, 0] + p_bb / 16.0)
    assert est._kf.P[0, 1] == pytest.approx(-p_bb / 4.0)
