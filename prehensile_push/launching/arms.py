"""Two (or more) arms at one table: one bridge simulating every arm, a controller stack per arm.

A PR2 has two arms. Each stack runs in its arm's namespace (``/left_arm/...``), with its own
parameters; the single bridge (``arms:=left_arm,right_arm``) publishes the one ``/clock``
(two bridges would both publish it) and each arm's topics under its namespace.
"""
import time
from dataclasses import replace

import prehensile_push.ros as ros
from prehensile_push.scenarios import Scenario
from prehensile_push.system import SYSTEM

from .monitor import RunMonitor
from .results import compute_results
from .run import RunOptions, _load_class, scenario_parameters


def namespaced_arguments(spec, extra: dict | None, arm: str) -> list[str]:
    """Return the node's --ros-args in the arm's namespace."""
    return spec.ros_arguments(extra) + ["-r", f"__ns:=/{arm}"]


def run_inproc_arms(scenario: Scenario, scenario_path: str, options: RunOptions,
                    arms: tuple[str, ...]) -> dict[str, dict]:
    """Run the scenario on every arm at once, lockstep; return {arm: results}."""
    scenario = replace(scenario, seed=scenario.seed if options.seed is None else options.seed)
    params = scenario_parameters(scenario, scenario_path, options)
    context = ros.init([], backend="inproc")
    started = time.monotonic()
    monitors: dict[str, RunMonitor] = {}
    try:
        for spec in SYSTEM:
            cls = _load_class(spec)
            if spec.executable == "sim_bridge":
                extra = {**params.get("sim_bridge", {}), "arms": ",".join(arms)}
                cls(context=context, use_global_arguments=False,
                    cli_args=spec.ros_arguments(extra))
                continue
            for arm in arms:
                cls(context=context, use_global_arguments=False,
                    cli_args=namespaced_arguments(spec, params.get(spec.executable), arm))
        for arm in arms:
            monitors[arm] = RunMonitor(scenario, context=context, use_global_arguments=False,
                                       namespace=f"/{arm}")
        context.spin(until=lambda: all(m.finished() for m in monitors.values()))
        wall = time.monotonic() - started
        return {arm: compute_results(scenario, m, wall, "inproc") for arm, m in monitors.items()}
    finally:
        for node in list(context.nodes):
            node.destroy_node()
        ros.shutdown(context)
