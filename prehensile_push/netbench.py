"""`prehensile-push netbench [CASE ...] [--scenario S] [--seed N] [--json OUT]`: a bad network.

Runs one scenario once per case and prints one table row per run; ``--json`` writes the rows.
Cases on two hosts made of network namespaces (``launch --netns``, root; README "Two
machines"), impaired with launching/impair.py:

- ``netns``: the link as it is (the reference);
- ``loss_1``, ``loss_10``: 1 % / 10 % of the packets arriving at each host dropped at random;
- ``cap_10mbit``, ``cap_1mbit``: each direction held to 10 / 1 Mbit/s (tbf);
- ``partition_2s``: the link down for 2 s of wall time, ``PARTITION_AFTER_S`` of sim time into
  the primitive (mid-pivot for P1), then up again;

and on the in-process transport, where delay is modelled (ros/link_delay.py; seeded, so
re-running gives the same run): ``inproc`` (no delay), ``delay_1ms``, ``delay_5ms``,
``delay_20ms``: every topic between the robot's nodes and the pc's one-way delayed that much,
with a uniform jitter of ± half of it.

``netbench qos`` instead compares reliable and best-effort QoS for a 1 kHz wrench across the
link at 10 % loss (``qos_compare``; launching/qos_probe.py).

Each row: the outcome (the task's phase and reason: goal reached, or which hold), the final
error, the rod dropped or not, the loops' achieved rates on each side (as the pc's monitor
receives them: the robot's after crossing the link), the wrench-to-command latency, the
real-time factor and, on the namespaces, the bytes each way per topic (rtps_capture.py) with the
veth's own counters and the impairment's drops. Prints numbers, asserts nothing: the machine's
load moves them (``uptime`` is recorded with each row).
"""
import argparse
import json
import os
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

from . import netbench_report as report

#: case -> how it impairs the link
CASES: dict[str, dict] = {
    "netns": {},
    "loss_1": {"loss": 0.01},
    "loss_10": {"loss": 0.10},
    "cap_10mbit": {"rate_bit_per_s": 10e6},
    "cap_1mbit": {"rate_bit_per_s": 1e6},
    "partition_2s": {"partition_s": 2.0},
    "inproc": {"inproc": True},
    "delay_1ms": {"inproc": True, "delay_s": 0.001},
    "delay_5ms": {"inproc": True, "delay_s": 0.005},
    "delay_20ms": {"inproc": True, "delay_s": 0.020},
}
#: sim time into the primitive at which the partition starts (P1 pivots for about 8 s)
PARTITION_AFTER_S = 3.0
ROBOT_RATES = ("sim_bridge", "ft_compensator")
PC_RATES = ("state_estimator", "trajectory_planner", "grasp_controller", "admittance_controller")


def _load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "?"


def link_delay_for(delay_s: float, seed: int):
    """Return the LinkDelay of a delay case: every crossing topic, jitter ± half the delay."""
    from prehensile_push.launching import netns
    from prehensile_push.ros.link_delay import LinkDelay, TopicDelay
    from prehensile_push.system import SYSTEM
    sides = {spec.executable: netns.side_of(spec.executable) for spec in SYSTEM}
    sides["link_probe_robot"] = "robot"  # netbench's listener on the robot (link_probe.py)
    return LinkDelay(sides=sides, default=TopicDelay(delay_s, delay_s / 2.0), seed=seed)


class _Partition:
    """Cut the link once the primitive has run ``after_s`` of sim time; restore it later."""

    def __init__(self, duration_s: float, after_s: float = PARTITION_AFTER_S) -> None:
        self.duration_s, self.after_s = duration_s, after_s
        self.hosts = None
        self.executing_since: float | None = None
        self.record: dict = {}

    def progress(self, sim_s: float, task) -> None:
        if self.hosts is None or self.record:
            return
        if task.phase != "executing":
            return
        if self.executing_since is None:
            self.executing_since = sim_s
        if sim_s - self.executing_since < self.after_s:
            return
        from prehensile_push.launching import impair
        # the robot's end down: the pc's end loses its carrier, the link is cut both ways
        down = impair.set_link(self.hosts["robot"], up=False)
        self.record = {"down_at_sim_s": round(sim_s, 3), "down_wall": down,
                       "primitive": task.primitive}
        threading.Timer(self.duration_s, self._restore).start()

    def _restore(self) -> None:
        from prehensile_push.launching import impair
        up = impair.set_link(self.hosts["robot"], up=True)
        self.record["up_after_wall_s"] = round(up - self.record["down_wall"], 3)


def _on_hosts(case: dict, partition: "_Partition | None", sink: dict):
    """Return run_dds's on_hosts: impair the link, capture and count it; fill ``sink``."""
    from prehensile_push.launching import impair
    from prehensile_push.launching.rtps_capture import LinkCapture

    @contextmanager
    def active(hosts):
        if "loss" in case:
            for host in hosts.values():
                impair.add_loss(host, case["loss"])
        if "rate_bit_per_s" in case:
            for host in hosts.values():
                impair.cap_rate(host, case["rate_bit_per_s"])
        if partition is not None:
            partition.hosts = hosts
        with LinkCapture(hosts["pc"]) as capture, _probes(hosts, sink):
            try:
                yield
            finally:
                sink["counters"] = {side: impair.link_counters(h) for side, h in hosts.items()}
                sink["drops"] = {side: {"iptables": impair.iptables_drops(h),
                                        "tbf": impair.qdisc_drops(h)}
                                 for side, h in hosts.items()}
        sink["capture"] = capture.report()
    return active


@contextmanager
def _probes(hosts, sink: dict):
    """Run a link_probe on each host for the block; put what they heard in ``sink["probes"]``."""
    import subprocess
    import tempfile
    from prehensile_push.launching.processes import side_environment
    env = dict(os.environ, PREHENSILE_PUSH_BACKEND="dds", PYTHONUNBUFFERED="1")
    children, outputs = {}, {}
    with tempfile.TemporaryDirectory(prefix="netbench-") as tmp:
        for side, host in hosts.items():
            outputs[side] = Path(tmp) / f"{side}.json"
            children[side] = subprocess.Popen(
                host.command([sys.executable, "-m", "prehensile_push.launching.link_probe",
                              "--side", side, "--out", str(outputs[side])]),
                env=side_environment(env, host), stdout=subprocess.DEVNULL)
        try:
            yield
        finally:
            for child in children.values():
                child.send_signal(2)  # SIGINT: the probe writes what it heard
            for child in children.values():
                try:
                    child.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    child.kill()
                    child.wait()
            sink["probes"] = {side: json.loads(out.read_text()) for side, out in outputs.items()
                              if out.exists()}


def run_case(name: str, scenario_name: str, seed: int, log_dir: Path,
             layout: str = "processes") -> dict:
    """Run one case; return its row (the results' figures that matter here)."""
    from prehensile_push.launching.run import RunOptions, run_dds, run_inproc
    from prehensile_push.paths import scenario_file
    from prehensile_push.scenarios import load_scenario
    case = CASES[name]
    path = scenario_file(scenario_name)
    scenario = load_scenario(path)
    load_before = _load()
    sink: dict = {}
    partition = _Partition(case["partition_s"]) if "partition_s" in case else None
    if case.get("inproc"):
        from prehensile_push.launching.link_probe import LinkProbe
        link = link_delay_for(case["delay_s"], seed) if "delay_s" in case else None
        probes = []
        result, monitor = run_inproc(scenario, str(path), RunOptions(
            seed=seed, link_delay=link,
            observers=(lambda context: probes.append(LinkProbe("robot", context=context)),)))
        sink["probes"] = {"robot": probes[0].record()}
    else:
        from prehensile_push.launching import impair, netns
        problem = netns.unavailable() or impair.unavailable(
            loss="loss" in case, rate="rate_bit_per_s" in case)
        if problem:
            return {"case": name, "skipped": problem}
        result, monitor = run_dds(
            scenario, str(path),
            RunOptions(seed=seed, netns=True, on_hosts=_on_hosts(case, partition, sink),
                       log_dir=str(log_dir / name), layout=layout),
            progress=partition.progress if partition else None)
    row = _row(name, case, result, monitor, sink, partition, load_before)
    row["layout"] = "in-process" if case.get("inproc") else layout
    return row


def _row(name, case, result, monitor, sink, partition, load_before) -> dict:
    rates = result.get("loop_rate_hz", {})
    error = result.get("error") or {}
    row = {
        "case": name, "transport": "inproc" if case.get("inproc") else "dds, two netns",
        "impairment": {k: v for k, v in case.items() if k != "inproc"},
        "outcome": f"{result.get('phase')}: {result.get('reason')}",
        "success": result.get("success"), "object_dropped": result.get("object_dropped"),
        "error": error, "final_true": result.get("final_true"),
        "rates_robot_hz": {n: rates.get(n) for n in ROBOT_RATES},
        "rates_pc_hz": {n: rates.get(n) for n in PC_RATES},
        "period_ms": result.get("period_ms"),
        "wrench_to_command_latency_ms": result.get("wrench_to_command_latency_ms"),
        "real_time_factor": result.get("real_time_factor"),
        "duration_s": result.get("duration_s"), "nodes_exited": result.get("nodes_exited"),
        "load_before": load_before, "load_after": _load(),
        "discovery": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET") + (
            f" + ROS_STATIC_PEERS={os.environ['ROS_STATIC_PEERS']}"
            if os.environ.get("ROS_STATIC_PEERS") else ""),
    }
    started = [t for t, phase, _ in monitor.phases if phase == "estimating"]
    probes = sink.get("probes", {})
    if "robot" in probes and started:
        row["at_robot"] = report.robot_side(probes["robot"], started[0])
    if partition is not None:
        row["partition"] = report.partition_report(partition.record, probes, monitor.arrivals)
        if partition.record:
            row["partition"].update(report.partition_truth(monitor.series.get("true", []),
                                                           partition.record["down_at_sim_s"]))
    if "capture" in sink:
        capture = sink["capture"]
        row["bytes"] = {"robot_to_pc": capture["incoming"], "pc_to_robot": capture["outgoing"],
                        "capture_wall_s": capture["duration_s"],
                        "capture_kernel_drops": capture["capture_kernel_drops"]}
        # what a real-time run asks of the link: the bytes per simulated second of the run
        # (the capture's wall time includes start-up, and the run went slower than real time)
        sim_s = result.get("duration_s") or 0.0
        for way in ("robot_to_pc", "pc_to_robot"):
            row["bytes"][way]["total_bytes_per_sim_s"] = round(
                row["bytes"][way]["total_bytes"] / sim_s) if sim_s > 0 else None
            row["bytes"][way]["bytes_per_sim_s"] = {
                t: round(b / sim_s) for t, b in row["bytes"][way]["bytes"].items()} \
                if sim_s > 0 else {}
        row["veth_counters"] = sink.get("counters")
        row["impairment_drops"] = sink.get("drops")
    return row


def qos_compare(loss: float = 0.10, seconds: float = 10.0) -> list[dict]:
    """Return reliable vs best effort for a 1 kHz wrench from the robot to the pc at ``loss``.

    Per reliability: the fraction delivered, the age on arrival p50/p99/max [ms], and the
    longest span of samples that never arrived [ms] (stamp to stamp: a stale-wrench check's).
    """
    import subprocess
    from prehensile_push.launching import impair, netns
    from prehensile_push.launching.processes import side_environment
    env = dict(os.environ, PREHENSILE_PUSH_BACKEND="dds", PYTHONUNBUFFERED="1")
    rows = []
    with netns.two_hosts() as hosts:
        for host in hosts.values():
            impair.add_loss(host, loss)
        # (writer, reader): all reliable (main before issue 17); REP 2003's sensor recipe (the
        # driver publishes reliable, a consumer that wants the latest subscribes best effort);
        # all best effort
        for writer, reader in (("reliable", "reliable"), ("reliable", "best_effort"),
                               ("best_effort", "best_effort")):
            module = [sys.executable, "-m", "prehensile_push.launching.qos_probe"]
            sub = subprocess.Popen(hosts["pc"].command(
                [*module, "sub", reader, str(seconds + 4.0)]),
                env=side_environment(env, hosts["pc"]), stdout=subprocess.PIPE, text=True)
            pub = subprocess.Popen(hosts["robot"].command(
                [*module, "pub", writer, str(seconds)]),
                env=side_environment(env, hosts["robot"]), stdout=subprocess.PIPE, text=True)
            sent = json.loads(pub.communicate(timeout=seconds + 60)[0])["sent"]
            got = json.loads(sub.communicate(timeout=seconds + 60)[0])
            ages = got["ages_ms"]
            row = {"writer": writer, "reader": reader, "loss": loss, "sent": sent,
                   "sent_in_window": got["sent_in_window"], "delivered": got["delivered"],
                   "age_ms": report._stats(ages), "longest_gap_ms": got["longest_gap_ms"],
                   "load": _load()}
            rows.append(row)
    return rows


def netbench_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="prehensile-push netbench",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("cases", nargs="*", metavar="CASE",
                        help=f"cases to run (default all): {', '.join(CASES)}")
    parser.add_argument("--scenario", default="p1_to_minus45")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", help="write the rows here")
    parser.add_argument("--log-dir", default="results/netbench_logs")
    parser.add_argument("--layout", choices=["processes", "containers"], default="processes",
                        help="netns cases: one process per node, or the pc's controllers in "
                             "one process (launch --layout)")
    parser.add_argument("--static-peers", action="store_true",
                        help="discover by unicast to the other host (LOCALHOST + "
                             "ROS_STATIC_PEERS) instead of SUBNET multicast")
    args = parser.parse_args(argv)
    unknown = [name for name in args.cases if name not in CASES and args.cases != ["qos"]]
    if unknown:
        parser.error(f"no case {', '.join(unknown)}; cases: {', '.join(CASES)}")
    from prehensile_push.ros.runner import _sigterm_as_interrupt, configure_logging
    configure_logging()
    _sigterm_as_interrupt()  # a Ctrl-C removes the namespaces too
    os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))
    if args.static_peers:
        from prehensile_push.launching import netns
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        os.environ["ROS_STATIC_PEERS"] = ";".join(netns.ADDRESSES.values())
    if args.cases == ["qos"]:
        rows = qos_compare()
        print(json.dumps(rows, indent=1))
        if args.json:
            Path(args.json).write_text(json.dumps(rows, indent=2))
        return 0
    rows = []
    for name in args.cases or list(CASES):
        print(f"netbench: {name} … (load {_load()})", file=sys.stderr, flush=True)
        rows.append(run_case(name, args.scenario, args.seed, Path(args.log_dir), args.layout))
        if args.json:  # after every case: a long run interrupted keeps what it measured
            Path(args.json).parent.mkdir(parents=True, exist_ok=True)
            Path(args.json).write_text(json.dumps(rows, indent=2, default=str))
    print(report.table(rows))
    for row in rows:
        if "bytes" in row:
            print(f"\nbytes per topic, {row['case']} "
                  f"({row['bytes']['capture_wall_s']} s of wall time):")
            print(report.topic_table(row))
        if "partition" in row:
            print(f"\npartition, {row['case']}: {json.dumps(row['partition'], default=str)}")
    return 0
