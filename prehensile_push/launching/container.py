"""`prehensile-push container --node EXEC [--ros-args ...] --node EXEC ...`: nodes in one process.

What a ROS 2 component container is: several nodes in one OS process on one executor (our DDS
context, one DomainParticipant; on real rclpy one ``SingleThreadedExecutor`` over the nodes, as
rclcpp's component_container runs its components). Each node keeps its own name, parameters (its
params file and ``-p``) and clock; the nodes' own executables (``ros2 run``) are unchanged. Why:
over loopback every DDS sample costs one ``sendmsg`` per receiving process (97 % of our write time,
py-spy), and the 1 kHz ``/clock`` and wrench streams fan out to every controller; samples between
nodes of one process are delivered by Cyclone locally, without the network.
"""
import sys

from prehensile_push.system import node_spec

EXIT_BAD_CONFIGURATION = 2


def parse_groups(argv: list[str]) -> list[tuple[str, list[str]]]:
    """Split ``--node A args… --node B args…`` into [(A, args), (B, args)]."""
    groups: list[tuple[str, list[str]]] = []
    it = iter(argv)
    for token in it:
        if token == "--node":
            name = next(it, None)
            if name is None:
                raise ValueError("--node needs an executable name")
            groups.append((name, []))
        elif not groups:
            raise ValueError(f"expected --node EXEC first, got {token!r}")
        else:
            groups[-1][1].append(token)
    if not groups:
        raise ValueError("no --node given")
    return groups


def container_main(argv: list[str]) -> int:
    """Build every named node on one DDS context and spin them until Ctrl-C or SIGTERM."""
    from prehensile_push.ros import PARAMETER_ERRORS, ExternalShutdownException, init, shutdown
    from prehensile_push.ros.runner import (
        _ignore_stop_signals, _sigterm_as_interrupt, configure_logging,
    )
    from .run import _load_class
    configure_logging()
    _sigterm_as_interrupt()
    context, built = None, []
    try:
        groups = parse_groups(argv)
        context = init(args=[])
        built = [_load_class(node_spec(executable))(
            context=context, use_global_arguments=False, cli_args=args)
            for executable, args in groups]
        _spin_all(context, built)
        return 0
    except (*PARAMETER_ERRORS, ValueError, KeyError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_CONFIGURATION
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        _ignore_stop_signals()
        try:
            if context is not None:
                for node in list(getattr(context, "nodes", built)):
                    node.destroy_node()
                shutdown(context=context)
        except (Exception, KeyboardInterrupt):  # already shut down or never initialised
            pass


def _spin_all(context, nodes: list) -> None:
    """Spin every node of this process on one executor until shutdown."""
    import prehensile_push.ros as ros
    if ros.BACKEND != "rclpy":
        context.spin()  # our context is the executor of all its nodes
        return
    from rclpy.executors import SingleThreadedExecutor
    executor = SingleThreadedExecutor(context=context)
    for node in nodes:
        executor.add_node(node)
    try:
        executor.spin()
    finally:
        executor.shutdown()
