"""Real ROS 2: rclpy and the ROS message packages, under the names node code imports from us."""
import rclpy
from builtin_interfaces.msg import Duration as DurationMsg, Time as TimeMsg  # noqa: F401
from geometry_msgs.msg import (  # noqa: F401
    Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped, Quaternion,
    Transform, TransformStamped, Twist, TwistStamped, Vector3, Wrench, WrenchStamped,
)
from rcl_interfaces.msg import (  # noqa: F401
    FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType,
)
from rclpy.clock import Clock  # noqa: F401
from rclpy.duration import Duration  # noqa: F401
from rclpy.exceptions import ParameterException as ParameterError  # noqa: F401
from rclpy.node import Node  # noqa: F401
from rclpy.parameter import Parameter  # noqa: F401
from rclpy.publisher import Publisher  # noqa: F401
from rclpy.qos import (  # noqa: F401
    DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data,
    qos_profile_system_default,
)
from rclpy.subscription import Subscription  # noqa: F401
from rclpy.time import Time  # noqa: F401
from rclpy.timer import Timer  # noqa: F401
from rosgraph_msgs.msg import Clock as ClockMsg  # noqa: F401
from sensor_msgs.msg import JointState  # noqa: F401
from std_msgs.msg import Bool, Float64, Header, String  # noqa: F401
from tf2_msgs.msg import TFMessage  # noqa: F401

BACKEND = "rclpy"
init = rclpy.init
ok = rclpy.ok
spin = rclpy.spin
spin_once = rclpy.spin_once
shutdown = rclpy.shutdown
try_shutdown = rclpy.try_shutdown
get_default_context = rclpy.get_default_context

qos_profile_latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)

__all__ = [
    "init", "ok", "spin", "spin_once", "shutdown", "try_shutdown", "get_default_context",
    "Node", "Publisher", "Subscription", "Timer", "Time", "Duration", "Clock",
    "Parameter", "ParameterDescriptor", "FloatingPointRange", "IntegerRange", "ParameterType",
    "ParameterError",
    "QoSProfile", "ReliabilityPolicy", "DurabilityPolicy", "HistoryPolicy",
    "qos_profile_sensor_data", "qos_profile_system_default", "qos_profile_latched",
    "Bool", "Float64", "Header", "String", "JointState", "Point", "Pose", "PoseStamped",
    "PoseWithCovariance", "PoseWithCovarianceStamped", "Quaternion", "TFMessage", "Transform",
    "TransformStamped", "Twist", "TwistStamped", "Vector3", "Wrench", "WrenchStamped",
    "ClockMsg", "TimeMsg", "DurationMsg", "BACKEND",
]
