"""`prehensile-push bench transport`: WrenchStamped at 1 kHz between two processes.

Measures publish-to-callback latency (p50/p99) and the achieved rate through our layer, next to
the same with bare cyclonedds (a waitset woken for every sample: the latency floor), and the CPU
each subscriber used. Prints numbers; asserts nothing. Timing depends on the machine's load.
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

RATE_HZ = 1000.0


def _publisher(kind: str, duration_s: float) -> None:
    """Child process: publish WrenchStamped stamped with the wall clock at 1 kHz."""
    if kind == "ours":
        import prehensile_push.ros as ros
        ctx = ros.init([], backend="dds")
        node = ros.Node("bench_talker")
        pub = node.create_publisher(ros.WrenchStamped, "/bench/wrench", ros.qos_profile_sensor_data)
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
                                 ros.QoSProfile(depth=50, reliability=ros.ReliabilityPolicy.BEST_EFFORT))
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


def bench_main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="prehensile-push bench")
    parser.add_argument("what", choices=["transport", "replay"])
    parser.add_argument("--duration", type=float, default=5.0, help="seconds per measurement")
    parser.add_argument("--bag", help="for replay: a recorded run (default: record one)")
    args = parser.parse_args(argv)
    if args.what == "replay":
        from .bags.bench import bench_replay
        return bench_replay(args.bag)
    batch = os.environ.get("PREHENSILE_PUSH_DDS_BATCH_MS", "5")
    print(f"WrenchStamped at {RATE_HZ:.0f} Hz, two processes, {args.duration:.0f} s each, "
          f"batch period {batch} ms")
    result = bench_transport(args.duration)
    ours, bare = result["ours"], result["bare_cyclonedds"]
    print(f"{'':24}{'ours':>12}{'bare cyclonedds':>18}{'ratio':>10}")
    for key, label in [("rate_hz", "rate (Hz)"), ("latency_p50_ms", "latency p50 (ms)"),
                       ("latency_p99_ms", "latency p99 (ms)"),
                       ("subscriber_cpu_percent", "subscriber CPU (%)")]:
        ratio = ours[key] / bare[key] if bare[key] else float("nan")
        print(f"{label:24}{ours[key]:12.3f}{bare[key]:18.3f}{ratio:10.2f}")
    return 0


if __name__ == "__main__":
    if sys.argv[1] == "_pub":
        _publisher(sys.argv[2], float(sys.argv[3]))
    elif sys.argv[1] == "_sub":
        print(json.dumps(_measure(sys.argv[2], float(sys.argv[3]))))
