"""On real rclpy: the admittance's commanded descent speed before and after a live parameter set.

    python measure_descent.py NEW_MAX_SPEED_M_PER_S

Waits for /task/status phase "executing", measures the speed of /arm/pose_command's z over 2 s,
sets /admittance_controller's max_speed_m_per_s through its set_parameters service, waits 0.5 s,
measures 2 s more; prints JSON {before_m_per_s, after_m_per_s, set_ok, reason}.
"""
import json
import sys
import time

import rclpy
from geometry_msgs.msg import PoseStamped
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String


def main() -> int:
    new_speed = float(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("descent_meter")
    samples: list[tuple[float, float]] = []
    phase = {"value": None}
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(String, "/task/status",
                             lambda m: phase.__setitem__("value", json.loads(m.data)["phase"]),
                             latched)
    node.create_subscription(PoseStamped, "/arm/pose_command", lambda m: samples.append(
        (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.pose.position.z)), 10)

    def spin_for(seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.02)

    def max_speed() -> float:
        """Fastest |dz/dt| over 0.1 s of sim time in the samples so far."""
        best = 0.0
        for i, (t, z) in enumerate(samples):
            for t2, z2 in samples[i + 1:]:
                if t2 - t >= 0.1:
                    best = max(best, abs(z2 - z) / (t2 - t))
                    break
        return best

    deadline = time.monotonic() + 120.0
    while phase["value"] != "executing" and time.monotonic() < deadline:
        spin_for(0.1)
    samples.clear()
    spin_for(2.0)
    before = max_speed()
    client = node.create_client(SetParameters, "/admittance_controller/set_parameters")
    client.wait_for_service(timeout_sec=10.0)
    value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=new_speed)
    future = client.call_async(SetParameters.Request(
        parameters=[Parameter(name="max_speed_m_per_s", value=value)]))
    rclpy.spin_until_future_complete(node, future, timeout_sec=10.0)
    result = future.result().results[0] if future.result() else None
    spin_for(0.5)
    samples.clear()
    spin_for(2.0)
    print(json.dumps({"before_m_per_s": before, "after_m_per_s": max_speed(),
                      "set_ok": bool(result and result.successful),
                      "reason": result.reason if result else "no reply",
                      "phase": phase["value"], "samples": len(samples)}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
