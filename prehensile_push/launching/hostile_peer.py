"""A hostile peer: another OS process on the DDS domain that writes bad samples to our topics.

``python -m prehensile_push.launching.hostile_peer --attack KIND --topics T1,T2 --duration S
--go FILE --report FILE`` joins the domain on our DDS layer, with a writer per topic of the
real type (the same DDS type name and ROS 2 type hash, so every reader matches it) and the QoS
its real publisher offers (bags/contract.py), and a raw reader per topic that keeps the latest
real sample as a template. Once ``--go`` exists it attacks for ``--duration`` seconds of wall
time, every topic at once, at its nominal rate (``--rate-factor`` times it for a flood), and
writes its own numbers (samples sent, its CPU over the attack) to ``--report``.

Our layer writes any bytes under a type (``Publisher.publish_raw``: ``ddspy_write`` of the
serialised sample), so malformed CDR needs no raw cyclonedds. The kinds:

- ``malformed``: the template cut short, an encapsulation other than plain CDR, a string or
  sequence length of 4 GiB, another message's layout under this type name, random bytes;
- ``nan``: every floating-point field NaN, then +Inf, −Inf, 1e308, −1e308 (JSON with them on
  String topics);
- ``stamps``: the real sample with its stamp 10 s back, 10 s ahead, 0.5 s ahead, 5 ms back
  (out of order), and repeated (stamped types only);
- ``frame_id``: the real sample in frames that are not the contract's (stamped types only);
- ``flood``: the latest real sample again and again, at ``--rate-factor`` × nominal (10).
"""
import argparse
import dataclasses
import json
import math
import os
import random
import struct
import sys
import time
from pathlib import Path

#: The topics' nominal rates [Hz]; latched and on-change topics are attacked at 10 Hz.
NOMINAL_HZ = {
    "/clock": 1000.0, "/wrist_ft/wrench_raw": 1000.0, "/wrist_ft/wrench": 1000.0,
    "/arm/pose": 100.0, "/arm/pose_command": 100.0, "/gripper/force_command": 50.0,
    "/planner/pose_desired": 100.0, "/planner/twist_desired": 100.0,
    "/planner/wrench_desired": 100.0, "/object/state": 100.0, "/object/contact_wrench": 100.0,
}
ON_CHANGE_HZ = 10.0
KINDS = ("malformed", "nan", "stamps", "frame_id", "flood")
NON_FINITE = (math.nan, math.inf, -math.inf, 1e308, -1e308)
#: Stamp offsets of the ``stamps`` attack [ns] (0: the real sample's own stamp, a repeat).
STAMP_OFFSETS_NS = (-10_000_000_000, 10_000_000_000, 500_000_000, -5_000_000, 0)
FOREIGN_FRAMES = ("hostile_frame", "", "world", "surface_task", "l_force_torque_link")


def nominal_hz(topic: str) -> float:
    return NOMINAL_HZ.get(topic, ON_CHANGE_HZ)


def _set_floats(message, value: float) -> None:
    """Set every float field of a message (nested, in sequences and arrays too) to ``value``."""
    for f in dataclasses.fields(message):
        current = getattr(message, f.name)
        if isinstance(current, float):
            setattr(message, f.name, value)
        elif dataclasses.is_dataclass(current):
            _set_floats(current, value)
        elif isinstance(current, list):
            for index, item in enumerate(current):
                if isinstance(item, float):
                    current[index] = value
                elif dataclasses.is_dataclass(item):
                    _set_floats(item, value)


class Attack:
    """The payloads of one kind for one topic, each built from the latest real sample."""

    def __init__(self, kind: str, topic: str, msg_type: type, rng: random.Random) -> None:
        from prehensile_push.ros import fast_cdr, messages as msg
        self.kind, self.topic, self.msg_type, self.rng = kind, topic, msg_type, rng
        self.encode = fast_cdr.encoder(msg_type)
        self.decode = fast_cdr.decoder(msg_type)
        self.template = self.encode(msg_type())  # until a real sample arrives
        self.stamped = any(f.name == "header" for f in dataclasses.fields(msg_type))
        self.text = msg_type is msg.String
        other = msg.String(data="a String under another type's name") \
            if msg_type is not msg.String else msg.WrenchStamped()
        self.other_layout = fast_cdr.encoder(type(other))(other)
        self.count = 0
        self.write_errors = 0
        self._recent: dict[bytes, None] = {}  # what this peer sent lately (insertion order)

    def keep(self, data: bytes) -> None:
        """Take a sample of the topic as the template, unless it is ours or does not decode.

        The peer's own reader also receives what its writers send (same participant).
        """
        if data in self._recent:
            return
        if self.kind == "flood":  # sent as received: no need to read it
            self.template = data
            return
        try:
            self.decode(data)
        except Exception:  # another peer's bad sample, or a layout this decoder refuses
            return
        self.template = data

    @property
    def applies(self) -> bool:
        """Whether the kind means anything on this type (stamps and frames need a header)."""
        return self.kind not in ("stamps", "frame_id") or self.stamped

    def next_payload(self) -> bytes:
        self.count += 1
        payload = getattr(self, f"_{self.kind}")(self.count)
        self._recent[payload] = None
        if len(self._recent) > 256:
            del self._recent[next(iter(self._recent))]
        return payload

    def _flood(self, _n: int) -> bytes:
        return self.template

    def _malformed(self, n: int) -> bytes:
        data = self.template
        variants = (
            lambda: data[:self.rng.randrange(0, max(len(data) - 1, 1))],  # cut short
            lambda: b"\x00\x07\x00\x00" + data[4:],  # an encapsulation that is not plain CDR
            lambda: b"\x00\x00\x00\x00" + data[4:],  # big endian announced, little endian body
            lambda: data[:4] + struct.pack("<I", 0xFFFFFFF0) + data[8:],  # 4 GiB length first
            lambda: data[:12] + struct.pack("<I", 0xFFFFFFF0) + data[16:],  # ... or after a stamp
            lambda: self.other_layout,  # another message's layout under this type name
            lambda: bytes(self.rng.randrange(256) for _ in range(len(data))),
            lambda: b"",
        )
        return variants[n % len(variants)]()

    def _message(self):
        return self.decode(self.template)

    def _nan(self, n: int) -> bytes:
        value = NON_FINITE[n % len(NON_FINITE)]
        if self.text:
            from prehensile_push.ros import messages as msg
            texts = ('{"phase": NaN}', "NaN", '{"phase": "executing", "primitive": "P1", '
                     '"goal": {"l_m": 1e308, "theta_rad": NaN}}', "[Infinity]", "1e308")
            return self.encode(msg.String(data=texts[n % len(texts)]))
        message = self._message()
        _set_floats(message, value)
        return self.encode(message)

    def _stamps(self, n: int) -> bytes:
        message = self._message()
        stamp = message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec
        stamp = max(0, stamp + STAMP_OFFSETS_NS[n % len(STAMP_OFFSETS_NS)])
        message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        return self.encode(message)

    def _frame_id(self, n: int) -> bytes:
        message = self._message()
        real = message.header.frame_id
        foreign = [f for f in FOREIGN_FRAMES if f != real]
        message.header.frame_id = foreign[n % len(foreign)]
        return self.encode(message)


def run(kind: str, topics: list[str], duration_s: float, rate_factor: float, go: Path | None,
        report: Path | None, seed: int, wait_s: float = 120.0) -> dict:
    """Join the domain, wait for ``go``, attack for ``duration_s``; return the numbers."""
    import prehensile_push.ros as ros
    from prehensile_push.bags.contract import TOPICS
    from prehensile_push.ros.qos import DurabilityPolicy
    context = ros.init([], backend="dds")
    node = ros.Node("hostile_peer", context=context, use_global_arguments=False,
                    start_parameter_services=False)
    rng = random.Random(seed)
    attacks, writers = [], []
    for topic in topics:
        contract = TOPICS[topic]
        attack = Attack(kind, topic, contract.msg_type, rng)
        if not attack.applies:
            continue
        latched = contract.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        reader_qos = ros.qos_profile_latched if latched else ros.QoSProfile(
            depth=1, reliability=ros.ReliabilityPolicy.BEST_EFFORT)
        node.create_subscription(contract.msg_type, topic, attack.keep, reader_qos, raw=True)
        writers.append(node.create_publisher(contract.msg_type, topic, contract.qos))
        attacks.append(attack)
    deadline = time.monotonic() + wait_s
    while go is not None and not go.exists() and time.monotonic() < deadline:
        context.spin_once(0.01)
    rates = [nominal_hz(a.topic) * (rate_factor if kind == "flood" else 1.0) for a in attacks]
    cpu0, start = time.process_time(), time.monotonic()
    sent = [0] * len(attacks)
    while time.monotonic() - start < duration_s:
        context.spin_once(0.0)  # keep the templates current (the real stream's latest)
        elapsed = time.monotonic() - start
        for index, (attack, writer, rate) in enumerate(zip(attacks, writers, rates)):
            due = int(elapsed * rate) + 1 - sent[index]
            for _ in range(max(0, due)):
                try:
                    writer.publish_raw(attack.next_payload())
                except RuntimeError:  # the DDS layer refused the bytes (counted, not sent)
                    attack.write_errors += 1
                sent[index] += 1
        time.sleep(0.0005)
    wall_s = time.monotonic() - start
    cpu_s = time.process_time() - cpu0
    result = {"kind": kind, "topics": [a.topic for a in attacks],
              "skipped": [t for t in topics if t not in {a.topic for a in attacks}],
              "sent": {a.topic: n for a, n in zip(attacks, sent)},
              "write_errors": {a.topic: a.write_errors for a in attacks if a.write_errors},
              "rate_hz": {a.topic: round(n / wall_s, 1) for a, n in zip(attacks, sent)},
              "wall_s": round(wall_s, 3), "cpu_s": round(cpu_s, 3),
              "cpu_percent": round(100.0 * cpu_s / wall_s, 1), "pid": os.getpid()}
    if report is not None:
        report.write_text(json.dumps(result))
    node.destroy_node()
    ros.shutdown(context)
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m prehensile_push.launching.hostile_peer",
                                     description="Write bad samples to the system's topics.")
    parser.add_argument("--attack", choices=KINDS, required=True)
    parser.add_argument("--topics", required=True, help="comma-separated topic names")
    parser.add_argument("--duration", type=float, default=5.0, help="attack length [s, wall]")
    parser.add_argument("--rate-factor", type=float, default=10.0,
                        help="flood rate as a multiple of each topic's nominal rate")
    parser.add_argument("--go", help="start the attack once this file exists (default: now)")
    parser.add_argument("--report", help="write the peer's numbers here (JSON)")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    topics = [t.strip() for t in args.topics.split(",") if t.strip()]
    result = run(args.attack, topics, args.duration, args.rate_factor,
                 Path(args.go) if args.go else None,
                 Path(args.report) if args.report else None, args.seed)
    print(json.dumps(result), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
