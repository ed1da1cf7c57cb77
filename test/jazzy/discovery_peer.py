"""One side of a discovery check: ``python discovery_peer.py ours|rclpy SECONDS``.

Publishes std_msgs/String on /ping_<side> at 10 Hz, listens on the other side's topic, and prints
how many messages it heard (JSON) when the time is up (both sides run the whole time).
"""
import json
import sys
import time


def main() -> int:
    side, seconds = sys.argv[1], float(sys.argv[2])
    other = "rclpy" if side == "ours" else "ours"
    heard = []
    if side == "ours":
        from prehensile_push import backend
        backend.choose("dds")
        import prehensile_push.ros as ros
        context = ros.init([], backend="dds")
        node = ros.Node("discovery_ours")
        pub = node.create_publisher(ros.String, f"/ping_{side}", 10)
        node.create_subscription(ros.String, f"/ping_{other}", heard.append, 10)
        node.create_timer(0.1, lambda: pub.publish(ros.String(data=side)))
        context.spin(timeout_s=seconds)
    else:
        import rclpy
        from std_msgs.msg import String
        rclpy.init()
        node = rclpy.create_node("discovery_rclpy")
        pub = node.create_publisher(String, f"/ping_{side}", 10)
        node.create_subscription(String, f"/ping_{other}", heard.append, 10)
        node.create_timer(0.1, lambda: pub.publish(String(data=side)))
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps({"side": side, "heard": len(heard)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
