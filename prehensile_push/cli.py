"""`prehensile-push`: the ROS tools' counterparts for machines without ROS.

Commands:
    prehensile-push run NODE [--ros-args ...]      like `ros2 run prehensile_push NODE`
    prehensile-push container --node NODE [--ros-args ...] --node NODE ...
                                                   several nodes in one process (one executor)
    prehensile-push launch --scenario FILE ...     the whole system (see `launch --help`)
    prehensile-push evaluate [--experiments ...]  Monte-Carlo trials of chapter 5, closed loop
                                                  vs open loop
    prehensile-push batch [SCENARIO ...] --seeds …  alias of `evaluate --fixed`: one table
    prehensile-push bag info|record|play ...       rosbag2-compatible MCAP bags
    prehensile-push replay BAG --node NODE ...     feed a bag into a node offline
    prehensile-push bench [SECTION ...] [--json F] loops transport lockstep replay estimator
    prehensile-push netbench [CASE ...] [--json F]  a bad network: loss, caps, partition, delay
    prehensile-push faults [--trials N] [--json F]  kill -9 and respawn each process mid-task
    prehensile-push exposure [--json F]            what the default settings bind, advertise
                                                   and send off loopback (root)
"""
import sys
from importlib import metadata

from . import backend

DISTRIBUTION = "prehensile_push"

#: Commands that run on our own layer (the lockstep executor or our Cyclone DDS layer) whatever
#: the shell: in a sourced ROS 2 shell they interoperate with rclpy nodes over DDS, they do not
#: use rclpy.
OUR_LAYER_COMMANDS = ("launch", "evaluate", "batch", "bag", "replay", "bench", "container",
                      "netbench", "faults", "exposure")


def node_executables() -> dict[str, metadata.EntryPoint]:
    """Return the node executables as installed (setup.py's console_scripts, minus this CLI)."""
    try:
        points = metadata.distribution(DISTRIBUTION).entry_points
    except metadata.PackageNotFoundError:
        return {}
    return {ep.name: ep for ep in points
            if ep.group == "console_scripts" and ep.name != "prehensile-push"}


def _run(argv: list[str]) -> int:
    executables = node_executables()
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: prehensile-push run NODE [--ros-args ...]\nnodes: "
              + ", ".join(sorted(executables)))
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in executables:
        print(f"error: no executable '{name}' in prehensile_push; available: "
              + ", ".join(sorted(executables)), file=sys.stderr)
        return 2
    main = executables[name].load()
    return main(rest) or 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command in OUR_LAYER_COMMANDS:
        try:
            backend.choose("dds")  # our layer; the in-process executor is picked by init(backend=)
        except backend.BackendError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        if backend.rclpy_available() and sys.stderr.isatty():  # a note for people, not scripts
            print(f"note: rclpy found; `prehensile-push {command}` runs on prehensile_push's own "
                  "DDS/in-process layer (ROS 2 wire-compatible), not on rclpy", file=sys.stderr)
    if command == "run":
        return _run(rest)
    if command == "container":
        from .launching.container import container_main
        return container_main(rest)
    if command == "launch":
        from .launching.cli import launch_main
        return launch_main(rest)
    if command == "evaluate":
        from .launching.evaluate import evaluate_main
        return evaluate_main(rest)
    if command == "faults":
        from .launching.faults import faults_main
        return faults_main(rest)
    if command == "exposure":
        from .launching.exposure import exposure_main
        return exposure_main(rest)
    if command == "batch":
        from .launching.batch import batch_main
        return batch_main(rest)
    if command == "bag":
        from .bags.cli import bag_main
        return bag_main(rest)
    if command == "replay":
        from .bags.cli import replay_main
        return replay_main(rest)
    if command == "netbench":
        from .netbench import netbench_main
        return netbench_main(rest)
    if command == "bench":
        from .bench import bench_main
        return bench_main(rest)
    print(f"error: unknown command '{command}'\n{__doc__}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
