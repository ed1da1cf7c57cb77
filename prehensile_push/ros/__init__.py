"""The one module nodes import ROS from: Node, init/spin/shutdown, QoS profiles, message classes.

Backend, chosen once per process by ``PREHENSILE_PUSH_BACKEND`` (``auto`` by default):

- ``rclpy``: real ROS 2 (a Jazzy machine). Everything here is rclpy's own and the message classes
  are the ROS packages'. ``auto`` picks it whenever rclpy is importable.
- ``dds``: our Cyclone DDS layer, ROS 2 wire-compatible, one process per node (``auto`` without rclpy).
- ``inproc``: all nodes in one process, lockstep on virtual time (tests, batch runs).

``dds`` and ``inproc`` share the message classes and Node; ``init(backend=...)`` picks between
them at run time.
"""
import os

BACKEND_ENV = "PREHENSILE_PUSH_BACKEND"


def _rclpy_available() -> bool:
    try:
        import rclpy  # noqa: F401
    except ImportError:
        return False
    return True


_requested = os.environ.get(BACKEND_ENV, "auto")
if _requested not in ("auto", "rclpy", "dds", "inproc"):
    raise ImportError(f"{BACKEND_ENV} must be auto, rclpy, dds or inproc, not {_requested!r}")
USING_RCLPY = _requested == "rclpy" or (_requested == "auto" and _rclpy_available())

if USING_RCLPY:
    from ._rclpy_backend import *  # noqa: F401,F403
    from ._rclpy_backend import __all__  # noqa: F401
else:
    from ._ours import *  # noqa: F401,F403
    from ._ours import __all__  # noqa: F401
