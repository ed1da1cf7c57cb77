"""The body of every node executable's ``main()``: init, build, spin, and clean errors.

A bad parameter or file ends the process with a one-line message naming what was wrong and a
non-zero exit code, never a traceback; Ctrl-C and SIGTERM (``ros2 launch`` stopping, rclpy's
``ExternalShutdownException``, or any error a callback raises once shutdown has begun) stop it
quietly with exit code 0.
"""
import logging
import os
import signal
import sys
from typing import Callable

from prehensile_push.backend import BackendError

from . import PARAMETER_ERRORS, ExternalShutdownException, init, ok, shutdown, spin

EXIT_BAD_CONFIGURATION = 2


def configure_logging() -> None:
    level = os.environ.get("PREHENSILE_PUSH_LOG_LEVEL", "INFO").upper()
    logging.basicConfig(level=getattr(logging, level, logging.INFO),
                        format="[%(levelname)s] %(message)s", stream=sys.stderr)


def run_node(make_node: Callable[[], object], args: list[str] | None = None) -> int:
    """Run one node in its own process until Ctrl-C or shutdown. Returns the exit code."""
    configure_logging()
    _sigterm_as_interrupt()
    node = None
    try:
        init(args=args)
        node = make_node()
        spin(node)
        return 0
    except (*PARAMETER_ERRORS, BackendError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_CONFIGURATION
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except Exception:
        # rclpy's own SIGINT handler shuts the context down while the executor may be inside a
        # callback's take: under `ros2 launch` the planner's spin then raised RuntimeError
        # ("Unable to convert call argument to Python object") from take_message. Once shutdown
        # has begun that is the stop the user asked for; while the context is up it is a bug.
        if _shutdown_begun():
            return 0
        raise
    finally:
        # Under `ros2 launch` a Ctrl-C reaches a node twice (the terminal's, then launch's own
        # SIGINT); the second must not break the clean-up with a traceback.
        _ignore_stop_signals()
        try:
            if node is not None:
                node.destroy_node()
            shutdown()
        except (Exception, KeyboardInterrupt):  # already shut down (signal) or never initialised
            pass


def _shutdown_begun() -> bool:
    try:
        return not ok()
    except Exception:  # the context is already gone
        return True


def _ignore_stop_signals() -> None:
    # SIG_IGN, not a Python handler: at exit Python resets its handlers to the default, and a
    # late second Ctrl-C would then kill the process (exit −2) instead of passing quietly.
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
    except ValueError:  # not the main thread
        pass


def _sigterm_as_interrupt() -> None:
    """SIGTERM ends spin like Ctrl-C on our backends (rclpy installs its own handler in init).

    The first SIGINT or SIGTERM ignores the ones after it before it interrupts: under `ros2
    launch` a Ctrl-C arrives twice, and on a loaded machine the second came before the clean-up
    had reached its own ``_ignore_stop_signals`` (a traceback from inside ``except``).
    """
    def handler(_signum, _frame):
        _ignore_stop_signals()
        raise KeyboardInterrupt
    try:
        # SIG_IGN too: a process started by one that ignores them (a shell's `cmd &`, a parent
        # in its clean-up) inherits the ignore through exec, and could then not be stopped.
        if signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, signal.SIG_IGN, None):
            signal.signal(signal.SIGTERM, handler)
        if signal.getsignal(signal.SIGINT) in (signal.default_int_handler, signal.SIG_IGN):
            signal.signal(signal.SIGINT, handler)
    except ValueError:  # not the main thread (embedded use): leave signals alone
        pass
