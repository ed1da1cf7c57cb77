"""One fault trial as `prehensile-push faults` runs it: when to kill, and what it measures.

A :class:`FaultTrial` is the launcher's hook (run.py ``RunOptions.hook``): it watches
``/task/status`` for the moment (estimation, a pivot, a slide), waits a random part of a second
of sim time into it, kills the process -9 (the launcher respawns it), and measures on the wall
clock, from the kill:

- each other node's safe hold: the onset its watchdog publishes at once on ``/diagnostics``
  (``hold since [ns]``, nodes/watchdog.py) or, for the robot side, the bridge's
  ``safe grip since`` / ``pose hold since`` (sim_bridge/arm_channel.py);
- the restarted process's rejoining: the first sample of its output topic after the respawn;
- the data lost: the gap in that output stream, in sim time (wall time when the bridge died);
- each hold again on the node's own clock (``hold since, node clock [ns]``): sim time, the time
  the simulated rod moves in; on a machine that runs the simulation at half real time a sim-time
  timeout of 80 ms is 160 ms of wall time.

Ground truth (``/sim/object_dropped``, through the run monitor) judges whether the rod stayed
held; no node sees it.
"""
import random
import time

import prehensile_push.ros as ros
from prehensile_push.nodes.watchdog import HOLD_SINCE_NODE_CLOCK
from sim_bridge.arm_channel import ONSET_SUFFIX, SIM_ONSET_SUFFIX

#: The stream each process is judged by (its output), and who must hold when it goes silent.
OUTPUTS = {
    "sim_bridge": ("/clock", ros.ClockMsg),
    "ft_compensator": ("wrist_ft/wrench", ros.WrenchStamped),
    "state_estimator": ("object/state", ros.PoseWithCovarianceStamped),
    "trajectory_planner": ("planner/twist_desired", ros.TwistStamped),
    "admittance_controller": ("arm/pose_command", ros.PoseStamped),
    "grasp_controller": ("gripper/force_command", ros.Float64),
}
HOLDERS = {
    "none": (),
    "sim_bridge": ("admittance_controller", "grasp_controller", "state_estimator"),
    "ft_compensator": ("admittance_controller", "grasp_controller", "state_estimator"),
    "state_estimator": ("grasp_controller", "trajectory_planner"),
    "trajectory_planner": ("admittance_controller", "grasp_controller"),
    "admittance_controller": ("sim_bridge",),
    "grasp_controller": ("sim_bridge",),
}
#: What the bridge reports for each robot-side hold (key suffix in its /diagnostics).
ROBOT_SIDE_HOLD = {"admittance_controller": "pose hold", "grasp_controller": "safe grip"}
MOMENTS = ("estimation", "pivot", "slide")
PIVOTS = ("P1", "P2", "P1+2")


def moment_of(phase: str | None, primitive: str | None) -> str | None:
    """Return which moment a task status is in (None: none of them)."""
    if phase == "estimating":
        return "estimation"
    if phase == "executing" and primitive in PIVOTS:
        return "pivot"
    if phase == "executing" and primitive == "S":
        return "slide"
    return None


class FaultTrial:
    """Kill ``victim`` at a random point of ``moment``; measure the holds and the rejoining."""

    def __init__(self, victim: str, moment: str, rng: random.Random,
                 delay_range_s: tuple[float, float] = (0.2, 1.2),
                 after_kill_s: float = 40.0) -> None:
        self.victim, self.moment = victim, moment
        self.delay_s = rng.uniform(*delay_range_s)
        self.after_kill_s = after_kill_s  # wall: a dead bridge stops sim time (no task end)
        self.kill_at_s: float | None = None
        self.kill_ns: int | None = None
        self.kill_sim_s: float | None = None
        self.phase_at_kill: str | None = None
        self.holds_ns: dict[str, int] = {}
        self.holds_clock_s: dict[str, float] = {}  # the same onsets on the node's (sim) clock
        self.holding_before: dict[str, bool] = {}  # per node, from its last /diagnostics
        self.respawned_ns: int | None = None  # wall ns the new process was started
        self.last_before: tuple[int, float] | None = None  # (wall ns, sim s) of the output
        self.first_after: tuple[int, float] | None = None
        self.status_after: list[str] = []
        self.probe = None
        self.monitor = None

    # -- the launcher's hook -------------------------------------------------------------------
    def attach(self, context) -> None:
        if self.victim == "none":  # the baseline: the same run without a fault
            return
        self.probe = ros.Node("fault_probe", context=context, use_global_arguments=False,
                              start_parameter_services=False)
        topic, msg_type = OUTPUTS[self.victim]
        qos = ros.QoSProfile(depth=50, reliability=ros.ReliabilityPolicy.BEST_EFFORT)
        self.probe.create_subscription(msg_type, topic, self._output, qos, raw=True)
        self.probe.create_subscription(ros.DiagnosticArray, "/diagnostics", self._diagnostics,
                                       100)

    def tick(self, now_s: float, monitor, processes) -> bool:
        self.monitor = monitor
        if self.victim == "none":
            return False
        if self.kill_ns is not None and self.respawned_ns is None:
            self.respawned_ns = next((r["started_ns"] for r in processes.respawns
                                      if r["name"] == self.victim), None)
        if self.kill_ns is None:
            if self.kill_at_s is None and moment_of(monitor.task.phase,
                                                    monitor.task.primitive) == self.moment:
                self.kill_at_s = now_s + self.delay_s
            if self.kill_at_s is not None and now_s >= self.kill_at_s:
                self.phase_at_kill = f"{monitor.task.phase} {monitor.task.primitive}"
                self.kill_sim_s = now_s
                self.kill_ns = processes.kill(self.victim)
            return False
        if monitor.task.phase and (not self.status_after
                                   or self.status_after[-1] != monitor.task.phase):
            self.status_after.append(monitor.task.phase)
        # a dead bridge stops sim time, so the task cannot end: stop on the wall clock
        return self.victim == "sim_bridge" \
            and (time.time_ns() - self.kill_ns) * 1e-9 > self.after_kill_s

    # -- measurements --------------------------------------------------------------------------
    def _sim_now_s(self) -> float:
        return self.monitor.now_s() if self.monitor is not None else float("nan")

    def _output(self, _data: bytes) -> None:
        stamp = (time.time_ns(), self._sim_now_s())
        if self.kill_ns is None:
            self.last_before = stamp
        elif self.first_after is None and self.respawned_ns is not None \
                and stamp[0] > self.respawned_ns:
            # the new process's: samples the dead one sent can still arrive before the respawn
            self.first_after = stamp

    def _diagnostics(self, message) -> None:
        for status in message.status:
            node = status.name.split(":")[0].rsplit("/", 1)[-1]
            values = {kv.key: kv.value for kv in status.values}
            onset = values.get("hold since [ns]")
            if self.kill_ns is None:  # holding already when the kill comes: 0 ms
                self.holding_before[node] = onset is not None
                continue
            onset_clock = values.get(HOLD_SINCE_NODE_CLOCK)
            if node == "sim_bridge" and self.victim in ROBOT_SIDE_HOLD:
                what = ROBOT_SIDE_HOLD[self.victim]
                onset = next((v for k, v in values.items() if k.endswith(what + ONSET_SUFFIX)),
                             None)
                onset_clock = next((v for k, v in values.items()
                                    if k.endswith(what + SIM_ONSET_SUFFIX)), None)
            if onset is None or node in self.holds_ns:
                continue
            try:
                onset_ns = int(onset)
            except ValueError:
                continue
            if onset_ns >= self.kill_ns:
                self.holds_ns[node] = onset_ns
                try:
                    self.holds_clock_s[node] = int(onset_clock) * 1e-9
                except (TypeError, ValueError):
                    pass  # no onset on the node's clock: wall time only
            elif self.holding_before.get(node):
                self.holds_ns[node] = self.kill_ns  # the hold it was in goes on
                self.holds_clock_s[node] = self.kill_sim_s

    # -- the trial's row -----------------------------------------------------------------------
    def measures(self) -> dict:
        """Return this trial's numbers (wall-clock ms / s from the kill; None: not seen)."""
        holds_ms = {node: round((self.holds_ns[node] - self.kill_ns) * 1e-6, 1)
                    for node in HOLDERS[self.victim] if node in self.holds_ns} \
            if self.kill_ns is not None else {}
        missing = [n for n in HOLDERS[self.victim] if n not in holds_ms]
        # on the nodes' clock: sim time, what the rod moves in (the bridge's kill stops it)
        holds_sim_ms = {node: round((s - self.kill_sim_s) * 1e3, 1)
                        for node, s in self.holds_clock_s.items()
                        if node in holds_ms and self.victim != "sim_bridge"} \
            if self.kill_sim_s is not None else {}
        resume_s = data_lost_s = None
        if self.kill_ns is not None and self.first_after is not None:
            resume_s = round((self.first_after[0] - self.kill_ns) * 1e-9, 3)
            if self.last_before is not None:
                if self.victim == "sim_bridge":  # sim time itself restarted: the wall gap
                    data_lost_s = round((self.first_after[0] - self.last_before[0]) * 1e-9, 3)
                else:
                    data_lost_s = round(self.first_after[1] - self.last_before[1], 3)
        return {"killed": self.kill_ns is not None, "phase_at_kill": self.phase_at_kill,
                "kill_sim_s": self.kill_sim_s, "hold_ms": holds_ms, "not_held": missing,
                "hold_sim_ms": holds_sim_ms,
                "safe_hold_ms": max(holds_ms.values()) if holds_ms and not missing else None,
                "resume_s": resume_s, "data_lost_s": data_lost_s,
                "phases_after_kill": self.status_after}
