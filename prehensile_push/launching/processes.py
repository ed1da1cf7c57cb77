"""The OS processes of a dds run: which to start, with what environment, and their lifecycle.

A dds run starts one process per node (``layout: processes``) or per container
(``containers``, system.CONTAINERS; per host when split over two), each a ``prehensile-push``
command line; :class:`Processes` starts, kills, respawns and stops them.
"""
import os
import signal
import subprocess
import time
from pathlib import Path
from typing import TYPE_CHECKING

from prehensile_push.ros.discovery import crossing_problem, interface_fragment
from prehensile_push.system import (
    CONTAINERS, FOXGLOVE_BRIDGE, SURFACE_ESTIMATOR, NodeSpec, node_spec, system_for,
)

from . import netns

if TYPE_CHECKING:
    from .run import RunOptions


def cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of a process (Linux /proc), or None where that is not available."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


def foxglove_arguments(options: "RunOptions") -> list[str]:
    """Return the Foxglove bridge node's ROS arguments (its port from the run's options)."""
    return FOXGLOVE_BRIDGE.ros_arguments({"port": options.foxglove_port})


def process_commands(options: "RunOptions", params: dict,
                     nodes: tuple[NodeSpec, ...] | None = None) -> list[tuple[str, list[str]]]:
    """Return (process name, prehensile-push arguments) for each OS process of a dds run.

    ``nodes``: the system's (default: the closed loop on a known surface).
    """
    nodes = system_for() if nodes is None else nodes
    viewer = [] if options.foxglove_port is None else [
        (FOXGLOVE_BRIDGE.executable, ["run", FOXGLOVE_BRIDGE.executable,
                                      *foxglove_arguments(options)])]
    if options.layout == "processes":
        return [(spec.executable, ["run", spec.executable,
                                   *spec.ros_arguments(params.get(spec.executable))])
                for spec in nodes] + viewer
    if options.layout != "containers":
        raise ValueError(f"unknown layout {options.layout!r} (processes or containers)")
    if options.kill_at_s:
        raise ValueError("--layout containers cannot kill one node of a container")
    commands = []
    for name, executables in containers(options).items():
        if name == "controllers" and SURFACE_ESTIMATOR in nodes:
            executables = executables + (SURFACE_ESTIMATOR.executable,)
        on_rclpy = {e in options.rclpy_nodes for e in executables}
        if len(on_rclpy) > 1:  # one process, one client library
            raise ValueError(f"container {name!r} mixes rclpy and our layer: "
                             f"{', '.join(executables)} all or none in rclpy_nodes")
        if len(executables) == 1:
            spec = node_spec(executables[0])
            commands.append((name, ["run", spec.executable,
                                    *spec.ros_arguments(params.get(spec.executable))]))
            continue
        command = ["container"]
        for executable in executables:
            spec = node_spec(executable)
            command += ["--node", executable, *spec.ros_arguments(params.get(executable))]
        commands.append((name, command))
    return commands + viewer


def containers(options: "RunOptions") -> dict[str, tuple[str, ...]]:
    """Return the container layout: system.CONTAINERS, or per host when split over two.

    On two hosts a process cannot span both: the compensator stays by its sensor on the robot
    (netns.ROBOT_NODES), the other controllers share one process on the pc, so each 1 kHz
    wrench sample crosses the link once per process that reads it (README "Two machines").
    """
    if not (options.netns or options.only):
        return CONTAINERS
    nodes = [executable for group in CONTAINERS.values() for executable in group]
    return {"sim_bridge": ("sim_bridge",),
            "ft_compensator": tuple(e for e in nodes if e != "sim_bridge"
                                    and netns.side_of(e) == "robot"),
            "controllers": tuple(e for e in nodes if netns.side_of(e) == "pc")}


def process_executables(name: str, options: "RunOptions") -> tuple[str, ...]:
    return containers(options).get(name, (name,))


def side_environment(env: dict, host: "netns.Host | None") -> dict:
    """Return a host's environment: discovery that crosses to the other host, on its link."""
    env = dict(env)
    if host is not None:
        # the link is private to the run: ROS's own SUBNET default announces to nobody else
        env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
        env["CYCLONEDDS_URI"] = ",".join(
            part for part in (interface_fragment(host.interface), env.get("CYCLONEDDS_URI"))
            if part)
    problem = crossing_problem(env)
    if problem:
        raise ValueError(f"two hosts: {problem}")
    return env


class Processes:
    """The run's OS processes by name: start, kill -9, restart (launch's ``respawn``).

    Times are wall clock (``time.time_ns()``, what the nodes' watchdogs report on our DDS layer).
    """

    def __init__(self, children: dict) -> None:
        self.children = children
        self.commands: dict[str, tuple[list, dict, Path, str | None]] = {}  # argv, env, log, cwd
        self.killed: dict[str, int] = {}  # name -> wall ns of the last kill
        self.respawns: list[dict] = []  # {name, exited_ns, started_ns, returncode}
        self._due: dict[str, tuple[float, int, int]] = {}  # name -> (monotonic, exited_ns, rc)

    def start(self, name: str, argv: list, env: dict, log_path: Path,
              cwd: str | None = None) -> None:
        self.commands[name] = (argv, env, log_path, cwd)
        log = open(log_path, "a" if name in self.children else "w")
        self.children[name] = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                               env=env, cwd=cwd)

    def kill(self, name: str) -> int:
        """SIGKILL ``name``; return the wall ns just before the signal."""
        now = time.time_ns()
        self.children[name].kill()
        self.killed[name] = now
        return now

    def respawn_exited(self, names, delay_s: float) -> None:
        for name in names:
            child = self.children.get(name)
            if child is None or name not in self.commands:
                continue
            if child.poll() is not None and name not in self._due:
                self._due[name] = (time.monotonic() + delay_s, time.time_ns(), child.returncode)
            due = self._due.get(name)
            if due is not None and time.monotonic() >= due[0]:
                del self._due[name]
                self.start(name, *self.commands[name])
                self.respawns.append({"name": name, "exited_ns": due[1],
                                      "started_ns": time.time_ns(), "returncode": due[2]})

    def stop_all(self, grace_s: float = 5.0) -> None:
        """SIGINT every running child (the nodes shut down cleanly), SIGKILL what is left."""
        for child in self.children.values():
            if child.poll() is None:
                child.send_signal(signal.SIGINT)
        deadline = time.monotonic() + grace_s
        for child in self.children.values():
            try:
                child.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
