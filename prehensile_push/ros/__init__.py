"""The one module nodes import ROS from: Node, init/spin/shutdown, QoS profiles, message classes.

Backend, chosen once per process by ``PREHENSILE_PUSH_BACKEND`` (``auto`` by default; read
in ``prehensile_push.backend``, the one place):

- ``rclpy``: real ROS 2 (a Jazzy machine). Everything here is rclpy's own and the message classes
  are the ROS packages'. ``auto`` picks it whenever rclpy is importable.
- ``dds``: our Cyclone DDS layer, ROS 2 wire-compatible, one process per node (``auto`` without
  rclpy).
- ``inproc``: all nodes in one process, lockstep on virtual time (tests, batch runs).

``dds`` and ``inproc`` share the message classes and Node; ``init(backend=...)`` picks between
them at run time.
"""
from prehensile_push.backend import BACKEND_ENV, requested, uses_rclpy  # noqa: F401

USING_RCLPY = uses_rclpy(requested())

if USING_RCLPY:
    from ._rclpy_backend import *  # noqa: F401,F403
    from ._rclpy_backend import __all__  # noqa: F401
else:
    from ._ours import *  # noqa: F401,F403
    from ._ours import __all__  # noqa: F401
