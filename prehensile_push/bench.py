"""`prehensile-push bench [loops transport lockstep replay estimator] [--json OUT]`.

The sections transport and replay are here; loops, lockstep and estimator in bench_run.py.
With no section named, all run; ``--json`` writes each section's figures (with ``ratio`` where a
limit was measured in the same run, and ``ratio_is`` saying which way round).

transport: WrenchStamped at 1 kHz between two processes. Measures publish-to-callback latency
(p50/p99) and the achieved rate through our layer, next to the same with bare cyclonedds (a
waitset woken for every sample: the latency floor), and the CPU each subscriber used.

replay [--bag B]: how fast ``replay`` runs the estimator on a recorded run (messages fed per
second of wall time, and bag time per wall time = × real time; the output bag is written, as
the command does) next to a bare ``rosbags`` read + deserialise of the same topics of the same
file -- the floor any replay has to stand on -- and the ratio. Without ``--bag`` it first
records a run of config/scenarios/p1_to_minus45.yaml in-process (15-30 s of wall time). Each
figure is the median of ``REPEATS`` runs.

Both print numbers and assert nothing; timing depends on the machine's load. This module sits
above launching/ and bags/ (it uses both), so neither imports the other back.
"""
import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

RATE_HZ = 1000.0


def _publisher(kind: str, duration_s: float) -> None:
    """Child process: publish WrenchStamped stamped with the wall clock at 1 kHz."""
    if kind == "ours":
        import prehensile_push.ros as ros
        ctx = ros.init([], backend="dds")
        node = ros.Node("bench_talker")
        pub = node.create_publisher(ros.WrenchStamped, "/bench/wrench",
                                    ros.qos_profile_sensor_data)
        message = ros.WrenchStamped()

        def tick() -> None:
            message.header.stamp = node.get_clock().now().to_msg()
            pub.publish(message)
        node.create_timer(1.0 / RATE_HZ, tick)
        time.sleep(1.0)  # discovery
        ctx.spin(timeout_s=duration_s)
        return
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.topic import Topic
    from prehensile_push.ros import messages as msg
    from prehensile_push.ros.dds import configure_network, domain_id
    from prehensile_push.ros.qos import qos_profile_sensor_data, to_dds_qos
    configure_network()
    participant = DomainParticipant(domain_id())
    writer = DataWriter(participant, Topic(participant, "rt/bench/wrench", msg.WrenchStamped),
                        qos=to_dds_qos(qos_profile_sensor_data))
    time.sleep(1.0)
    message = msg.WrenchStamped()
    period = 1.0 / RATE_HZ
    next_t = time.monotonic()
    end = next_t + duration_s
    while next_t < end:
        now_ns = time.time_ns()
        message.header.stamp = msg.Time(sec=now_ns // 10**9, nanosec=now_ns % 10**9)
        writer.write(message)
        next_t += period
        time.sleep(max(0.0, next_t - time.monotonic()))


def _measure(kind: str, duration_s: float) -> dict:
    env = dict(os.environ)
    child = subprocess.Popen([sys.executable, "-m", "prehensile_push.bench", "_pub", kind,
                              str(duration_s + 1.0)], env=env)
    latencies: list[int] = []

    def record(stamp_sec: int, stamp_nsec: int) -> None:
        latencies.append(time.time_ns() - (stamp_sec * 10**9 + stamp_nsec))

    cpu0 = time.process_time()
    if kind == "ours":
        import prehensile_push.ros as ros
        ctx = ros.init([], backend="dds")
        node = ros.Node("bench_listener")
        node.create_subscription(ros.WrenchStamped, "/bench/wrench",
                                 lambda m: record(m.header.stamp.sec, m.header.stamp.nanosec),
                                 ros.QoSProfile(depth=50,
                                                reliability=ros.ReliabilityPolicy.BEST_EFFORT))
        time.sleep(1.5)
        latencies.clear()
        cpu0 = time.process_time()
        ctx.spin(timeout_s=duration_s)
        ros.shutdown()
    else:
        from cyclonedds.core import ReadCondition, SampleState, ViewState, InstanceState, WaitSet
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        from prehensile_push.ros import messages as msg
        from prehensile_push.ros.dds import configure_network, domain_id
        from prehensile_push.ros.qos import qos_profile_sensor_data, to_dds_qos
        configure_network()
        participant = DomainParticipant(domain_id())
        reader = DataReader(participant, Topic(participant, "rt/bench/wrench", msg.WrenchStamped),
                            qos=to_dds_qos(qos_profile_sensor_data))
        waitset = WaitSet(participant)
        waitset.attach(ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any))
        time.sleep(1.5)
        reader.take(N=1000)
        cpu0 = time.process_time()
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            waitset.wait(10_000_000)
            for sample in reader.take(N=100):
                if hasattr(sample, "header"):
                    record(sample.header.stamp.sec, sample.header.stamp.nanosec)
    cpu_s = time.process_time() - cpu0
    child.wait()
    lat_ms = np.array(latencies) / 1e6
    return {
        "messages": len(latencies),
        "rate_hz": len(latencies) / duration_s,
        "latency_p50_ms": float(np.percentile(lat_ms, 50)) if len(lat_ms) else float("nan"),
        "latency_p99_ms": float(np.percentile(lat_ms, 99)) if len(lat_ms) else float("nan"),
        "subscriber_cpu_percent": 100.0 * cpu_s / duration_s,
    }


def bench_transport(duration_s: float) -> dict:
    ours = subprocess.run([sys.executable, "-m", "prehensile_push.bench", "_sub", "ours",
                           str(duration_s)], capture_output=True, text=True, check=True)
    bare = subprocess.run([sys.executable, "-m", "prehensile_push.bench", "_sub", "bare",
                           str(duration_s)], capture_output=True, text=True, check=True)
    return {"ours": json.loads(ours.stdout.strip().splitlines()[-1]),
            "bare_cyclonedds": json.loads(bare.stdout.strip().splitlines()[-1])}


REPEATS = 3
NODE = "state_estimator"


def _record_run(tmp: Path) -> Path:
    from prehensile_push.launching.run import RunOptions, run_inproc
    from prehensile_push.paths import scenario_file
    from prehensile_push.scenarios import load_scenario

    path = scenario_file("p1_to_minus45")
    bag = tmp / "p1_to_minus45"
    print(f"recording a run of {path.name} (in-process) …", file=sys.stderr, flush=True)
    started = time.monotonic()
    with _stdout_to_stderr():         # pybullet writes its warnings to fd 1: keep stdout numbers
        run_inproc(load_scenario(path), str(path), RunOptions(record=str(bag)))
    print(f"recorded in {time.monotonic() - started:.1f} s", file=sys.stderr, flush=True)
    return bag


@contextlib.contextmanager
def _stdout_to_stderr():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _our_read(mcap: Path, topics: set[str]) -> tuple[int, float]:
    """(messages, wall s) of our reader alone, no node: read_messages of the same topics."""
    from prehensile_push.bags.reader import read_messages

    started = time.perf_counter()
    n = sum(1 for _ in read_messages(mcap, topics=topics, on_truncated="ignore"))
    return n, time.perf_counter() - started


def _rosbags_read(bag_dir: Path, topics: set[str]) -> tuple[int, float, int, int]:
    """(messages, wall s, first and last log time ns) of a rosbags AnyReader read + deserialise."""
    from rosbags.highlevel import AnyReader

    from prehensile_push.bags.schema import typestore

    started = time.perf_counter()
    n, first, last = 0, None, None
    with AnyReader([bag_dir], default_typestore=typestore()) as reader:
        connections = [c for c in reader.connections if c.topic in topics]
        deserialize = reader.deserialize
        for conn, ns, raw in reader.messages(connections=connections):
            deserialize(raw, conn.msgtype)
            n += 1
            first = ns if first is None else first
            last = ns
    return n, time.perf_counter() - started, first or 0, last or 0


def bench_replay(bag: str | None) -> dict:
    """Print the replay benchmark (see the module docstring); ``error`` on a bad bag."""
    from prehensile_push.bags.reader import BagError, resolve_mcap
    from prehensile_push.bags.replay import replay

    with tempfile.TemporaryDirectory(prefix="bench_replay_") as tmp:
        tmp = Path(tmp)
        try:
            mcap = resolve_mcap(_record_run(tmp) if bag is None else bag)
        except BagError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return {"error": str(exc)}
        bag_dir = mcap.parent              # rosbags opens bag directories
        runs = []
        try:
            for k in range(REPEATS):
                started = time.perf_counter()
                r = replay(mcap, NODE, out=tmp / f"out{k}", progress=False)
                runs.append((r, time.perf_counter() - started))
        except BagError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return {"error": str(exc)}
        r = runs[0][0]
        topics = set(r.fed_topics)
        loop_s = statistics.median(x.wall_s for x, _ in runs)
        total_s = statistics.median(t for _, t in runs)
        reads = [_rosbags_read(bag_dir, topics) for _ in range(REPEATS)]
        ours_read_s = statistics.median(_our_read(mcap, topics)[1] for _ in range(REPEATS))
        n_rb = reads[0][0]
        rb_s = statistics.median(x[1] for x in reads)
        span_s = r.bag_span_s
        ours_rate, rb_rate = r.fed / loop_s, n_rb / rb_s

    print(f"replay of {NODE} on {mcap.name}: {r.fed} messages on {len(topics)} topics "
          f"({', '.join(sorted(topics))}), {span_s:.2f} s of bag; median of {REPEATS}")
    print(f"{'':34}{'messages/s':>12}{'× real time':>13}{'wall [s]':>10}")
    print(f"{'replay (feed loop)':34}{ours_rate:12.0f}{span_s / loop_s:13.2f}{loop_s:10.3f}")
    print(f"{'replay (whole call, incl. setup)':34}{r.fed / total_s:12.0f}{span_s / total_s:13.2f}"
          f"{total_s:10.3f}")
    print(f"{'our reader alone (no node)':34}{r.fed / ours_read_s:12.0f}"
          f"{span_s / ours_read_s:13.2f}{ours_read_s:10.3f}")
    print(f"{'rosbags read + deserialise':34}{rb_rate:12.0f}{span_s / rb_s:13.2f}{rb_s:10.3f}")
    print(f"{'ratio replay / rosbags':34}{ours_rate / rb_rate:12.3f}")
    if n_rb != r.fed:
        print(f"note: rosbags read {n_rb} messages, replay fed {r.fed}")
    return {"messages": r.fed, "bag_span_s": span_s, "replay_messages_per_s": ours_rate,
            "replay_x_real_time": span_s / loop_s, "rosbags_messages_per_s": rb_rate,
            "ratio": ours_rate / rb_rate, "ratio_is": "replay / rosbags"}


SECTIONS = ("loops", "transport", "lockstep", "replay", "estimator", "frontier")
# frontier runs loops eight times (~15 min): only when asked for by name
DEFAULT_SECTIONS = SECTIONS[:-1]


def bench_main(argv: list[str]) -> int:
    """Run the named sections (all when none is named); write them with ``--json``."""
    parser = argparse.ArgumentParser(
        prog="prehensile-push bench",
        description="Measure parts of the stack against their limits; prints tables, asserts "
                    "nothing (see bench.py and bench_run.py for what each section measures).")
    parser.add_argument("what", nargs="*", metavar="SECTION",
                        help=f"of {', '.join(SECTIONS)} (default: all but frontier)")
    parser.add_argument("--duration", type=float, default=5.0,
                        help="transport: seconds per measurement")
    parser.add_argument("--bag", help="replay: a recorded run (default: record one)")
    parser.add_argument("--backend", choices=["dds", "rclpy"], default="dds",
                        help="loops: our DDS layer or real rclpy (a sourced Jazzy shell)")
    parser.add_argument("--layout", choices=["processes", "containers"], default="processes",
                        help="loops: one process per node, or the controllers in one container")
    parser.add_argument("--json", help="write the sections' figures here")
    parser.add_argument("--repeats", type=int, default=1,
                        help="frontier: runs of each configuration (interleaved)")
    parser.add_argument("--batch-ms", type=float, nargs="+",
                        help="frontier: batch periods to run [ms] (default 1 2 5 10)")
    args = parser.parse_args(argv)
    unknown = [name for name in args.what if name not in SECTIONS]
    if unknown:
        parser.error(f"unknown section(s) {', '.join(unknown)}; of {', '.join(SECTIONS)}")
    from prehensile_push import bench_run
    report = {}
    for section in args.what or DEFAULT_SECTIONS:
        print(f"\n== {section} ==")
        if section == "transport":
            report[section] = _print_transport(args.duration)
        elif section == "replay":
            report[section] = bench_replay(args.bag)
        elif section == "loops":
            report[section] = bench_run.bench_loops(args.backend, args.layout)
        elif section == "lockstep":
            report[section] = bench_run.bench_lockstep()
        elif section == "frontier":
            from prehensile_push.bench_frontier import BATCH_PERIODS_MS, bench_frontier
            report[section] = bench_frontier(args.backend, args.batch_ms or BATCH_PERIODS_MS,
                                             repeats=args.repeats)
        else:
            report[section] = bench_run.bench_estimator()
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=2, default=float))
        print(f"\nwritten: {args.json}")
    return 2 if any("error" in section for section in report.values()) else 0


def _print_transport(duration_s: float) -> dict:
    batch = os.environ.get("PREHENSILE_PUSH_DDS_BATCH_MS", "5")
    print(f"WrenchStamped at {RATE_HZ:.0f} Hz, two processes, {duration_s:.0f} s each, "
          f"batch period {batch} ms")
    result = bench_transport(duration_s)
    ours, bare = result["ours"], result["bare_cyclonedds"]
    print(f"{'':24}{'ours':>12}{'bare cyclonedds':>18}{'ratio':>10}")
    for key, label in [("rate_hz", "rate (Hz)"), ("latency_p50_ms", "latency p50 (ms)"),
                       ("latency_p99_ms", "latency p99 (ms)"),
                       ("subscriber_cpu_percent", "subscriber CPU (%)")]:
        ratio = ours[key] / bare[key] if bare[key] else float("nan")
        print(f"{label:24}{ours[key]:12.3f}{bare[key]:18.3f}{ratio:10.2f}")
    return result


if __name__ == "__main__":
    if sys.argv[1] == "_pub":
        _publisher(sys.argv[2], float(sys.argv[3]))
    elif sys.argv[1] == "_sub":
        print(json.dumps(_measure(sys.argv[2], float(sys.argv[3]))))
