"""Start the system described in prehensile_push.system on one of our backends and run a scenario.

inproc: every node in this process on an InprocContext, lockstep on the bridge's clock.
dds:    every node its own OS process (`prehensile-push run <node>`), this process runs the
        monitor. ``netns``: the robot's and the pc's nodes on two hosts made of network
        namespaces (netns.py); ``only``: one side's nodes only, the other host runs the rest.
"""
import importlib
import os
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import ContextManager

import prehensile_push.ros as ros
from prehensile_push.scenarios import Scenario
from prehensile_push.system import FOXGLOVE_BRIDGE, NodeSpec, system_for

from prehensile_push.ros.discovery import discovery_range_in_use
from prehensile_push.ros.link_delay import LinkDelay

from . import netns
from .monitor import RunMonitor
from .processes import (
    Processes, cpu_seconds, foxglove_arguments, process_commands, process_executables,
    side_environment,
)
from .results import compute_results


@dataclass
class RunOptions:
    backend: str = "inproc"
    seed: int | None = None
    gui: bool = False
    camera_dir: str = ""
    node_parameters: dict[str, dict] = field(default_factory=dict)  # executable -> {name: value}
    kill_at_s: dict[str, float] = field(default_factory=dict)  # executable -> sim time it dies
    record: str | None = None  # bag directory
    log_dir: str | None = None  # dds: node logs
    rclpy_nodes: tuple[str, ...] = ()  # dds: these run on real rclpy
    linger_s: float = 0.0  # dds: keep running after the end
    system: str = "closed_loop"  # inproc: a prehensile_push.system.SYSTEMS key
    layout: str = "processes"  # dds: one process per node, or "containers" (system.CONTAINERS)
    netns: bool = False  # dds: robot and pc nodes in two network namespaces (netns.py)
    only: str | None = None  # dds: "robot" or "pc": this host's side only (netns.side_of)
    link_delay: "LinkDelay | None" = None  # inproc: a delayed link between robot and pc nodes
    #: netns: called with the two hosts once they exist, before any node starts; the context
    #: manager it returns stays entered until the run has ended (netbench: impair the link,
    #: count its traffic)
    on_hosts: "Callable[[dict[str, netns.Host]], ContextManager] | None" = None
    #: inproc: extra listeners made after the monitor, each called with the context (netbench)
    observers: tuple[Callable, ...] = ()
    foxglove_port: int | None = None  # serve the run to the Foxglove app on this port
    #: dds: restart these processes when they exit, as a launch file's ``respawn=True`` (after
    #: ``respawn_delay_s``, launch's ``respawn_delay``)
    respawn: tuple[str, ...] = ()
    respawn_delay_s: float = 0.0
    #: dds: an observer with ``attach(context)`` (after the monitor is made) and
    #: ``tick(now_s, monitor, processes) -> bool`` (each spin; True ends the run): faults.py
    hook: object | None = None
    #: dds: more processes beside the system, on the monitor's host: (name, prehensile-push
    #: arguments, working directory or None); killed, respawned and stopped like the nodes
    #: (faults.py: the recorder, ``bag record``)
    extra_processes: tuple[tuple[str, tuple[str, ...], str | None], ...] = ()


def scenario_parameters(scenario: Scenario, scenario_path: str,
                        options: RunOptions) -> dict[str, dict]:
    """Return what the scenario sets on each node, on top of config/<node>.yaml."""
    import math
    seed = scenario.seed if options.seed is None else options.seed
    params = {
        "sim_bridge": {"scenario": scenario_path, "seed": seed, "gui": options.gui,
                       "camera_dir": options.camera_dir},
        # no physical truth (μ_s, l, θ, material) reaches a node: only the task and its bounds
        "trajectory_planner": {"primitive": scenario.primitive,
                               "tolerance_l_m": scenario.tolerance_l_m,
                               "tolerance_theta_deg": math.degrees(scenario.tolerance_theta_rad),
                               "timeout_s": scenario.timeout_s},
        "state_estimator": {"seed": seed},
    }
    if scenario.primitive == "S" or (scenario.primitive == "auto"
                                     and scenario.goal_theta_rad is None
                                     and scenario.goal_l_m is not None):
        params["trajectory_planner"]["estimation_primitive"] = "S"
    for executable, extra in options.node_parameters.items():
        params.setdefault(executable, {}).update(extra)
    return params


def _load_class(spec: NodeSpec):
    module, _, name = spec.node_class.partition(":")
    return getattr(importlib.import_module(module), name)


def run_inproc(scenario: Scenario, scenario_path: str,
               options: RunOptions) -> tuple[dict, RunMonitor]:
    scenario = replace(scenario, seed=scenario.seed if options.seed is None else options.seed)
    params = scenario_parameters(scenario, scenario_path, options)
    context = ros.init([], backend="inproc")
    context.set_link_delay(options.link_delay)
    started = time.monotonic()
    nodes = {}
    recorder = None
    try:
        for spec in system_for(options.system, scenario.surface_known):
            cls = _load_class(spec)
            nodes[spec.executable] = cls(context=context, use_global_arguments=False,
                                         cli_args=spec.ros_arguments(params.get(spec.executable)))
        monitor = RunMonitor(scenario, context=context, use_global_arguments=False)
        for observer in options.observers:
            observer(context)
        if options.foxglove_port is not None:
            _load_class(FOXGLOVE_BRIDGE)(context=context, use_global_arguments=False,
                                         cli_args=foxglove_arguments(options))
        if options.record:
            from prehensile_push.bags.record import Recorder
            recorder = Recorder(options.record, context=context)
        pending_kills = dict(options.kill_at_s)

        def until() -> bool:
            now = monitor.now_s()
            for executable, t in list(pending_kills.items()):
                if now >= t and executable in nodes:
                    nodes.pop(executable).destroy_node()
                    del pending_kills[executable]
            return monitor.finished()
        context.spin(until=until)
        wall = time.monotonic() - started
        result = compute_results(scenario, monitor, wall, "inproc")
        return result, monitor
    finally:
        if recorder is not None:
            recorder.close()
        for node in list(context.nodes):
            node.destroy_node()
        ros.shutdown(context)


def run_dds(scenario: Scenario, scenario_path: str, options: RunOptions,
            progress=None) -> tuple[dict, RunMonitor]:
    """Run every node as its own process over DDS; this process runs the monitor.

    With ``options.netns``, on two hosts made for the run and removed after it, however it ends.
    """
    if options.only not in (None, "robot", "pc"):
        raise ValueError(f"only: robot or pc, not {options.only!r}")
    if options.netns and options.only:
        raise ValueError("--netns starts both hosts; --only is for one real host")
    if not options.netns:
        return _run_dds(scenario, scenario_path, options, progress, None)
    problem = netns.unavailable()
    if problem:
        raise RuntimeError(f"--netns: {problem}")
    with netns.two_hosts() as hosts, \
            (options.on_hosts or (lambda _hosts: nullcontext()))(hosts):
        return _run_dds(scenario, scenario_path, options, progress, hosts)


def _run_dds(scenario: Scenario, scenario_path: str, options: RunOptions, progress,
             hosts: "dict[str, netns.Host] | None") -> tuple[dict, RunMonitor]:
    scenario = replace(scenario, seed=scenario.seed if options.seed is None else options.seed)
    params = scenario_parameters(scenario, scenario_path, options)
    log_dir = Path(options.log_dir or "results/logs")
    log_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PREHENSILE_PUSH_BACKEND="dds", PYTHONUNBUFFERED="1")
    split = hosts is not None or options.only is not None
    sides = {side: side_environment(env, hosts[side] if hosts else None) if split else env
             for side in ("robot", "pc")}
    for side_env in sides.values():
        # Every process of the run discovers the others the same way: rclpy children would
        # otherwise take ROS's SUBNET default while our processes take LOCALHOST (discovery.py).
        side_env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", discovery_range_in_use())
    # The monitor is on the pc (the operator's machine) unless this host is the robot only.
    monitor_side = "robot" if options.only == "robot" else "pc"
    host_names = {side: hosts[side].namespace if hosts else socket.gethostname()
                  for side in sides}
    children: dict[str, subprocess.Popen] = {}
    processes = Processes(children)
    # a respawned compensator reuses this run's fit instead of turning the wrist again
    calibration_file = log_dir / "ft_compensator_calibration.json"
    calibration_file.unlink(missing_ok=True)  # a previous run's fit is not this payload's
    params.setdefault("ft_compensator", {}).setdefault("calibration_file", str(calibration_file))
    if hosts is not None:
        # The launcher's DDS domain is made inside the pc namespace (netns.entered): its sockets
        # stay there, so the monitor in this process is on the pc host; a fresh domain, as a
        # previous run's one in this process would be on the wrong host.
        from prehensile_push.ros import dds
        dds.release_network()
        with netns.entered(hosts["pc"]):
            dds.configure_network(sides["pc"])
            context = ros.init([], backend="dds")
    else:
        if split:
            from prehensile_push.ros import dds
            dds.configure_network(sides[monitor_side])
        context = ros.init([], backend="dds")
    # on the robot's host only, the pc's launcher sends the goal: one operator
    monitor = RunMonitor(scenario, context=context, use_global_arguments=False,
                         publish_goal=options.only != "robot")
    recorder = None
    if options.record:
        from prehensile_push.bags.record import Recorder
        recorder = Recorder(options.record, context=context)
    if options.hook is not None:
        options.hook.attach(context)
    started = time.monotonic()
    started_on: dict[str, str] = {"run_monitor": host_names[monitor_side]}
    try:
        for name, command, cwd in options.extra_processes:
            argv = [sys.executable, "-m", "prehensile_push.cli", *command]
            if hosts is not None:
                argv = hosts[monitor_side].command(argv)
            processes.start(name, argv, sides[monitor_side], log_dir / f"{name}.log", cwd)
        nodes = system_for("closed_loop", scenario.surface_known)
        for name, command in process_commands(options, params, nodes):
            side = netns.side_of(name)
            if options.only is not None and side != options.only:
                continue
            argv = [sys.executable, "-m", "prehensile_push.cli", *command]
            if hosts is not None:
                argv = hosts[side].command(argv)
            on_rclpy = all(e in options.rclpy_nodes for e in process_executables(name, options))
            env = (dict(sides[side], PREHENSILE_PUSH_BACKEND="rclpy")
                   if on_rclpy else sides[side])
            processes.start(name, argv, env, log_dir / f"{name}.log")
            started_on.update({executable: host_names[side]
                               for executable in process_executables(name, options)})
        pending_kills = dict(options.kill_at_s)
        wall_limit = 60.0 + 4.0 * scenario.timeout_s
        died: list[str] = []
        ended_at: list[float] = []

        def finished() -> bool:
            """Return whether the task's end, then ``linger_s`` of wall time, have passed.

            The lingering is there to inspect the running system with ros2 tools.
            """
            if not monitor.finished():
                return False
            if not ended_at:
                ended_at.append(time.monotonic())
            return time.monotonic() - ended_at[0] >= options.linger_s

        def until() -> bool:
            now = monitor.now_s()
            for executable, t in list(pending_kills.items()):
                if now >= t:
                    processes.kill(executable)
                    del pending_kills[executable]
            for executable, child in children.items():
                if child.poll() is not None and executable not in options.kill_at_s \
                        and executable not in processes.killed and executable not in died:
                    died.append(executable)
                    monitor.get_logger().error(
                        f"{executable} exited with code {child.returncode}; "
                        f"see {log_dir / (executable + '.log')}")
            processes.respawn_exited(options.respawn, options.respawn_delay_s)
            if progress is not None:
                progress(now, monitor.task)
            ended_by_hook = options.hook is not None and options.hook.tick(now, monitor,
                                                                           processes)
            return finished() or ended_by_hook or time.monotonic() - started > wall_limit \
                or ("sim_bridge" in died and "sim_bridge" not in options.respawn)
        context.spin(until=until)
        wall = time.monotonic() - started
        on_rclpy = [spec.executable for spec in nodes if spec.executable in options.rclpy_nodes]
        label = "rclpy" if len(on_rclpy) == len(nodes) else ("mixed" if on_rclpy else "dds")
        result = compute_results(scenario, monitor, wall, label)
        result["node_backends"] = {
            spec.executable: "rclpy" if spec.executable in on_rclpy else "dds"
            for spec in nodes}
        cpu = {name: cpu_seconds(child.pid) for name, child in children.items()}
        result["cpu_percent"] = {name: round(100.0 * c / wall, 1) for name, c in cpu.items()
                                 if c is not None}
        # CPU seconds too: per cent of the wall time moves with how long start-up took
        result["cpu_s"] = {name: round(c, 2) for name, c in cpu.items() if c is not None}
        result["nodes_exited"] = died
        result["respawns"] = [dict(r) for r in processes.respawns]
        result["logs"] = str(log_dir)
        result["hosts"] = started_on  # node -> the host (namespace) it ran on
        return result, monitor
    finally:
        if recorder is not None:
            recorder.close()
        processes.stop_all()
        ros.shutdown(context)
        if hosts is not None:
            from prehensile_push.ros import dds
            dds.release_network()  # its sockets would keep the removed pc namespace alive
