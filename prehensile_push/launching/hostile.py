"""The hostile rows of `prehensile-push faults`: bad input from another process, mid-task.

A fault ``KIND:TARGET`` (KIND: malformed, nan, stamps, frame_id, flood; TARGET: a topic, a
node — every topic it subscribes to — or ``all``) runs the whole system over DDS (one process
per node, as the kill -9 rows) with a hostile peer in its own OS process (hostile_peer.py)
that attacks the target's topics at once for ``ATTACK_S`` of wall time, starting
``delay_s`` of sim time into a pivot (P1 on p1_to_minus45). :class:`HostileTrial`, the
launcher's hook, measures:

- the CPU of each node that reads an attacked topic over the attack (``/proc``, from 0.3 s
  after its start) against the same node in the ``NORMAL_WINDOW_S`` before it, and the peer's
  own CPU over the attack (its process time: on 2 cores the flooder competes);
- what each node counted as rejected on ``/diagnostics`` (``rejected: …``) from the attack's
  start to the run's end;
- the most WARN-or-worse ``/rosout`` lines any node wrote in one second of the attack (a
  reject is logged at most once a second, never per message).

Ground truth (``/sim/object_dropped``) judges the rod, as in the kill rows. The operator's
``/task/goal`` and the time source ``/clock`` get only malformed bytes: a peer that can write
well-formed ones owns the task and its time (DDS security, SROS2, is the answer to that).
"""
import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path

import prehensile_push.ros as ros

from .fault_probe import moment_of
from .hostile_peer import KINDS

#: What each process subscribes to (the nodes' create_subscription calls; /clock: sim time).
SUBSCRIBED = {
    "sim_bridge": ("/arm/pose_command", "/gripper/force_command"),
    "ft_compensator": ("/clock", "/wrist_ft/wrench_raw", "/arm/pose", "/task/status"),
    "admittance_controller": ("/clock", "/wrist_ft/wrench", "/arm/pose", "/surface/pose",
                              "/planner/pose_desired", "/planner/twist_desired",
                              "/planner/wrench_desired"),
    "grasp_controller": ("/clock", "/wrist_ft/wrench", "/arm/pose", "/surface/pose",
                         "/object/state", "/task/status", "/planner/twist_desired",
                         "/planner/wrench_desired", "/wrist_ft/payload_weight"),
    "state_estimator": ("/clock", "/wrist_ft/wrench", "/arm/pose", "/surface/pose",
                        "/task/status", "/wrist_ft/payload_weight", "/planner/wrench_desired",
                        "/gripper/force_command", "/surface/mu_estimate"),
    "trajectory_planner": ("/clock", "/wrist_ft/payload_weight", "/object/state", "/arm/pose",
                           "/surface/pose", "/task/goal", "/object/contact_wrench"),
}
#: Inputs that only get malformed bytes (module docstring).
TRUSTED = ("/clock", "/task/goal")
#: `faults --hostile`: each kind on every subscribed topic, and a flood of each fast input.
DEFAULT_HOSTILE = ("malformed:all", "nan:all", "stamps:all", "frame_id:all",
                   "flood:/wrist_ft/wrench", "flood:/wrist_ft/wrench_raw", "flood:/arm/pose",
                   "flood:/object/state")
ATTACK_S = 4.0  # wall time
NORMAL_WINDOW_S = 2.0  # wall time before the attack that stands for "normal"
RAMP_S = 0.3  # the attack's CPU is counted from this long after its start
SCENARIO = "p1_to_minus45"
MOMENT = "pivot"


def is_hostile(fault: str) -> bool:
    return ":" in fault


def parse(fault: str) -> tuple[str, list[str]]:
    """Return (kind, topics) of ``KIND:TARGET``; ValueError naming what is wrong."""
    kind, _, target = fault.partition(":")
    if kind not in KINDS:
        raise ValueError(f"unknown attack {kind!r} (one of {', '.join(KINDS)})")
    if target == "all":
        topics = sorted({t for ts in SUBSCRIBED.values() for t in ts})
    elif target in SUBSCRIBED:
        topics = list(SUBSCRIBED[target])
    elif target in {t for ts in SUBSCRIBED.values() for t in ts}:
        topics = [target]
    else:
        raise ValueError(f"{fault}: {target!r} is no subscribed topic, node or 'all'")
    if kind != "malformed":
        topics = [t for t in topics if t not in TRUSTED]
    if not topics:
        raise ValueError(f"{fault}: only trusted inputs ({', '.join(TRUSTED)}) left")
    return kind, topics


def consumers(topics) -> list[str]:
    return [node for node, subscribed in SUBSCRIBED.items() if set(subscribed) & set(topics)]


class HostileTrial:
    """The launcher's hook of one hostile trial (run.py ``RunOptions.hook``)."""

    def __init__(self, kind: str, topics: list[str], log_dir: Path, rng: random.Random,
                 attack_s: float = ATTACK_S, delay_range_s: tuple[float, float] = (0.2, 1.2),
                 rate_factor: float = 10.0) -> None:
        self.kind, self.topics, self.log_dir = kind, topics, log_dir
        self.attack_s, self.rate_factor = attack_s, rate_factor
        self.delay_s = rng.uniform(*delay_range_s)
        self.seed = rng.randrange(1 << 30)
        self.consumers = consumers(topics)
        self.go_file = log_dir / "hostile_go"
        self.report_file = log_dir / "hostile_peer.json"
        self.peer: subprocess.Popen | None = None
        self.go_at_s: float | None = None  # sim time
        self.go_wall: float | None = None  # monotonic
        self.phase_at_attack: str | None = None
        self.cpu_samples: list[tuple[float, dict]] = []  # (monotonic, {node: cpu s})
        self.cpu_marks: dict[str, tuple[float, dict]] = {}  # normal / attack / end
        self.rejects: dict[str, dict[str, int]] = {}  # node -> kind -> count (latest)
        self.rejects_at_go: dict[str, dict[str, int]] = {}
        self.log_lines: dict[tuple[str, int], int] = {}  # (node, second of attack) -> lines
        self.processes = None

    # -- the launcher's hook -------------------------------------------------------------------
    def attach(self, context) -> None:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.go_file.unlink(missing_ok=True)
        self.report_file.unlink(missing_ok=True)
        probe = ros.Node("hostile_probe", context=context, use_global_arguments=False,
                         start_parameter_services=False)
        probe.create_subscription(ros.DiagnosticArray, "/diagnostics", self._diagnostics, 100)
        probe.create_subscription(ros.Log, "/rosout", self._rosout, ros.QoSProfile(depth=1000))
        argv = [sys.executable, "-m", "prehensile_push.launching.hostile_peer",
                "--attack", self.kind, "--topics", ",".join(self.topics),
                "--duration", str(self.attack_s), "--rate-factor", str(self.rate_factor),
                "--go", str(self.go_file), "--report", str(self.report_file),
                "--seed", str(self.seed)]
        log = open(self.log_dir / "hostile_peer.log", "w")
        self.peer = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                     env=dict(os.environ, PREHENSILE_PUSH_BACKEND="dds"))

    def _cpu_now(self) -> dict:
        from .processes import cpu_seconds
        children = self.processes.children if self.processes is not None else {}
        return {node: cpu_seconds(children[node].pid) for node in self.consumers
                if node in children}

    def tick(self, now_s: float, monitor, processes) -> bool:
        self.processes = processes
        wall = time.monotonic()
        if not self.cpu_samples or wall - self.cpu_samples[-1][0] >= 0.2:
            self.cpu_samples.append((wall, self._cpu_now()))
        if self.go_wall is None:
            if self.go_at_s is None and moment_of(monitor.task.phase,
                                                  monitor.task.primitive) == MOMENT:
                self.go_at_s = now_s + self.delay_s
            if self.go_at_s is not None and now_s >= self.go_at_s:
                self.phase_at_attack = f"{monitor.task.phase} {monitor.task.primitive}"
                self.go_wall = wall
                self.go_file.write_text("go")
                self.rejects_at_go = {n: dict(k) for n, k in self.rejects.items()}
                before = [s for s in self.cpu_samples if s[0] <= wall - NORMAL_WINDOW_S]
                self.cpu_marks["normal"] = before[-1] if before else self.cpu_samples[0]
                self.cpu_marks["attack"] = (wall, self._cpu_now())
            return False
        if "ramp" not in self.cpu_marks and wall >= self.go_wall + RAMP_S:
            self.cpu_marks["ramp"] = (wall, self._cpu_now())
        if "end" not in self.cpu_marks and wall >= self.go_wall + self.attack_s:
            self.cpu_marks["end"] = (wall, self._cpu_now())
        return False

    def _diagnostics(self, message) -> None:
        for status in message.status:
            node = status.name.split(":")[0].rsplit("/", 1)[-1]
            counts = self.rejects.setdefault(node, {})
            for kv in status.values:
                if kv.key.startswith("rejected: "):
                    try:
                        counts[kv.key[len("rejected: "):]] = int(kv.value)
                    except ValueError:
                        pass

    def _rosout(self, message) -> None:
        if self.go_wall is None or message.level < 30:  # WARN and worse
            return
        second = int(time.monotonic() - self.go_wall)
        if second <= self.attack_s + 1:
            key = (message.name.split(".")[0], second)
            self.log_lines[key] = self.log_lines.get(key, 0) + 1

    # -- after the run -------------------------------------------------------------------------
    def close(self) -> dict:
        """Stop the peer (it ends by itself after its attack) and return its report."""
        if self.peer is not None:
            try:
                self.peer.wait(timeout=self.attack_s + 15.0 if self.go_wall else 1.0)
            except subprocess.TimeoutExpired:
                self.peer.kill()
                self.peer.wait()
        try:
            return json.loads(self.report_file.read_text())
        except (OSError, ValueError):
            return {}

    def _cpu_percent(self, start: str, end: str) -> dict[str, float]:
        if start not in self.cpu_marks:
            return {}
        (t0, c0) = self.cpu_marks[start]
        # the task may end before the attack does: its last sample then
        (t1, c1) = self.cpu_marks.get(end) or self.cpu_samples[-1]
        return {n: round(100.0 * (c1[n] - c0[n]) / (t1 - t0), 1) for n in c1
                if c0.get(n) is not None and c1[n] is not None and t1 > t0}

    def measures(self, peer: dict) -> dict:
        rejects = {}
        for node, counts in self.rejects.items():
            before = self.rejects_at_go.get(node, {})
            new = {k: v - before.get(k, 0) for k, v in counts.items() if v > before.get(k, 0)}
            if new:
                rejects[node] = new
        lines: dict[str, int] = {}
        for (node, _second), n in self.log_lines.items():
            lines[node] = max(n, lines.get(node, 0))
        return {"attacked": self.go_wall is not None, "phase_at_attack": self.phase_at_attack,
                "topics": self.topics, "consumers": self.consumers,
                "cpu_normal_percent": self._cpu_percent("normal", "attack"),
                "cpu_under_attack_percent": self._cpu_percent("ramp", "end"),
                "flooder_cpu_percent": peer.get("cpu_percent"), "peer": peer,
                "rejects": rejects, "max_log_lines_per_s": lines}


def run_hostile_trial(fault: str, rng: random.Random, log_dir: Path) -> dict:
    """Run one hostile trial over DDS; return its measures and outcome."""
    from prehensile_push.paths import scenario_file
    from prehensile_push.scenarios import load_scenario

    from .run import RunOptions, run_dds
    kind, topics = parse(fault)
    path = scenario_file(SCENARIO)
    scenario = load_scenario(path)
    trial = HostileTrial(kind, topics, log_dir, rng)
    try:
        result, _monitor = run_dds(scenario, str(path),
                                   RunOptions(backend="dds", log_dir=str(log_dir), hook=trial))
    finally:
        peer = trial.close()
    measures = trial.measures(peer)
    measures.update({
        "fault": fault, "moment": MOMENT, "scenario": scenario.name,
        "rod_held": not result["object_dropped"],
        "goal_reached": result.get("phase") == "done" and result.get("reason") == "goal reached",
        "phase": result.get("phase"), "reason": result.get("reason"),
        "min_grip_n": result.get("min_grip_n"),
        "min_commanded_clearance_m": result.get("min_commanded_clearance_m"),
        "nodes_exited": result.get("nodes_exited", []), "cpu_percent": result.get("cpu_percent"),
        "logs": str(log_dir)})
    return measures


def summarize_hostile(fault: str, trials: list[dict]) -> dict:
    """Return the row of one attack over its trials (the kill rows' columns, and the CPU)."""
    # the reader whose CPU grew the most under the attack against its own before it
    worst_node, worst, normal, ratio = None, None, None, None
    for t in trials:
        for node, percent in t["cpu_under_attack_percent"].items():
            before = t["cpu_normal_percent"].get(node)
            grew = percent / before if before else None
            if grew is not None and (ratio is None or grew > ratio):
                worst_node, worst, normal, ratio = node, percent, before, grew
    rejects: dict[str, int] = {}
    for t in trials:
        for node, counts in t["rejects"].items():
            rejects[node] = rejects.get(node, 0) + sum(counts.values())
    flooder = [t["flooder_cpu_percent"] for t in trials if t["flooder_cpu_percent"] is not None]
    lines = [n for t in trials for n in t["max_log_lines_per_s"].values()]
    grips = [t["min_grip_n"] for t in trials if t["min_grip_n"] is not None]
    clearances = [t["min_commanded_clearance_m"] for t in trials
                  if t["min_commanded_clearance_m"] is not None]
    return {
        "fault": fault, "trials": len(trials), "rod_held": all(t["rod_held"] for t in trials),
        "goal_reached": sum(t["goal_reached"] for t in trials),
        "safe_hold_ms": None, "resume_s": None, "data_lost_s": None,
        "node_died_from_input": any(t["nodes_exited"] for t in trials),
        "cpu_under_flood_percent": worst, "cpu_normal_percent": normal, "cpu_node": worst_node,
        "cpu_ratio": None if ratio is None else round(ratio, 2),
        "flooder_cpu_percent": max(flooder) if flooder else None,
        "rejects_by_node": rejects, "max_log_lines_per_s": max(lines) if lines else 0,
        "readers": sorted({n for t in trials for n in t["consumers"]}),
        "attacked": sum(t["attacked"] for t in trials), "moments": [MOMENT],
        "min_grip_n": min(grips) if grips else None,
        "min_commanded_clearance_m": min(clearances) if clearances else None,
        "ends": sorted({f"{t['phase']}: {t['reason']}" for t in trials}),
        "not_held": [], "hold_ms_by_node": {},
    }


def format_hostile_table(rows: list[dict]) -> str:
    """Return the hostile rows as a Markdown table."""
    def cell(value) -> str:
        if value is None:
            return "—"
        if isinstance(value, bool):
            return "yes" if value else "NO"
        return f"{value:g}" if isinstance(value, float) else str(value)
    lines = ["| attack | trials | rod held | goal reached | node died from input "
             "| CPU before → under attack % (reader that grew most) | flooder CPU % "
             "| rejects counted "
             "| max log lines/s |", "|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        counts = row["rejects_by_node"]
        counted = sum(1 for n in row["readers"] if counts.get(n))
        rejects = f"{sum(counts.values())} ({counted} of {len(row['readers'])} readers)"
        lines.append(
            f"| {row['fault']} | {row['trials']} | {cell(row['rod_held'])} | "
            f"{row['goal_reached']} | {'YES' if row['node_died_from_input'] else 'no'} | "
            f"{cell(row['cpu_normal_percent'])} → {cell(row['cpu_under_flood_percent'])} "
            f"({row['cpu_node'] or '—'}) | {cell(row['flooder_cpu_percent'])} | {rejects} | "
            f"{row['max_log_lines_per_s']} |")
    return "\n".join(lines)
