"""The suite tests our own layer (DDS and in-process); it runs the same in a sourced ROS 2 shell.

The backend is pinned before anything imports ``prehensile_push.ros``: without this, ``auto``
would resolve to rclpy in a Jazzy shell and the in-process tests would build rclpy nodes. Tests
of the real rclpy path live in test/jazzy/ and start their own processes with their own backend.
"""
from prehensile_push import backend

backend.choose("dds")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: a closed-loop run (tens of seconds)")
