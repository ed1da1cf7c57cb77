"""Watch a running system on real rclpy: wait for /task/status to reach done/failed; print JSON.

    python watch_task.py TIMEOUT_S

Prints {"phase", "reason", "theta_true_deg", "l_true_m", "status"} of the last status and the
last ground truth (/sim/object_state_true), and exits 0 if the phase is "done".
"""
import json
import math
import sys
import time

import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String


def main() -> int:
    timeout_s = float(sys.argv[1])
    rclpy.init()
    node = rclpy.create_node("jazzy_watcher")
    state = {"status": {}, "truth": None}
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(String, "/task/status",
                             lambda m: state.__setitem__("status", json.loads(m.data)), latched)
    node.create_subscription(PoseStamped, "/sim/object_state_true",
                             lambda m: state.__setitem__("truth", m), 10)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and state["status"].get("phase") not in ("done", "failed"):
        rclpy.spin_once(node, timeout_sec=0.1)
    for _ in range(10):  # the newest ground truth after the end
        rclpy.spin_once(node, timeout_sec=0.05)
    truth = state["truth"]
    out = {"phase": state["status"].get("phase"), "reason": state["status"].get("reason"),
           "status": state["status"]}
    if truth is not None:
        # grasp_task convention (as the run monitor reads it): l = |(x, y)|, θ = yaw about ẑ
        p, q = truth.pose.position, truth.pose.orientation
        out["theta_true_deg"] = math.degrees(2.0 * math.atan2(q.z, q.w))
        out["l_true_m"] = math.hypot(p.x, p.y)
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if out["phase"] == "done" else 1


if __name__ == "__main__":
    sys.exit(main())
