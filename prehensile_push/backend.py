"""Which ROS backend this process uses: read once, from one place, before ``prehensile_push.ros``.

``PREHENSILE_PUSH_BACKEND`` (default ``auto``):

- ``auto``: real rclpy when it is importable (a sourced ROS 2 shell), else our Cyclone DDS layer;
- ``rclpy``: real ROS 2, an error if rclpy is missing;
- ``dds`` / ``inproc``: our layer (one process per node over Cyclone DDS, or lockstep in one
  process). Both share our Node and message classes.

Tools that need our layer whatever the shell (``prehensile-push launch --backend inproc``, the bag
recorder, the test suite) call :func:`choose` before anything imports ``prehensile_push.ros``.
This module imports nothing of ROS, so it can be imported first.
"""
import os
import sys

BACKEND_ENV = "PREHENSILE_PUSH_BACKEND"
DEFAULT = "auto"
CHOICES = ("auto", "rclpy", "dds", "inproc")


class BackendError(RuntimeError):
    """A backend that cannot be had in this process (bad name, or chosen too late)."""


def requested() -> str:
    """Return the backend the environment asks for (validated)."""
    value = os.environ.get(BACKEND_ENV, DEFAULT) or DEFAULT
    if value not in CHOICES:
        raise BackendError(f"{BACKEND_ENV} must be one of {', '.join(CHOICES)}, not {value!r}")
    return value


def rclpy_available() -> bool:
    try:
        import rclpy  # noqa: F401
    except ImportError:
        return False
    return True


def uses_rclpy(value: str | None = None) -> bool:
    """Whether the facade resolves to real rclpy for this request."""
    value = requested() if value is None else value
    return value == "rclpy" or (value == "auto" and rclpy_available())


def choose(name: str) -> None:
    """Pin this process (and the children it starts) to ``name`` before ``prehensile_push.ros``.

    Raises BackendError if the facade was already imported with a different resolution.
    """
    if name not in CHOICES:
        raise BackendError(f"unknown backend {name!r}; choose one of {', '.join(CHOICES)}")
    facade = sys.modules.get("prehensile_push.ros")
    if facade is not None and getattr(facade, "USING_RCLPY", False) != uses_rclpy(name):
        raise BackendError(
            f"prehensile_push.ros was already imported on the "
            f"{'rclpy' if facade.USING_RCLPY else 'dds/inproc'} backend; choose {name!r} earlier")
    os.environ[BACKEND_ENV] = name
