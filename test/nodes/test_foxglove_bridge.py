"""foxglove_bridge against a real WebSocket client (the `websockets` package) speaking the
Foxglove protocol: it lists the contract's channels with their ros2msg schemas, subscribes,
and decodes the CDR of a WrenchStamped with our decoder. In lockstep (in-process) and as its
own process over DDS on a random domain."""
from __future__ import annotations

import contextlib
import json
import os
import random
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from dataclasses import replace

import pytest
from websockets.sync.client import connect

import prehensile_push.ros as ros
from prehensile_push.bags import contract
from prehensile_push.bags.schema import message_definition
from prehensile_push.launching.cli import launch_main
from prehensile_push.launching.processes import process_commands
from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.nodes.foxglove_bridge import (
    FoxgloveBridgeNode, RateLimit, ServedTopic, served_topics,
)
from prehensile_push.paths import scenario_file
from prehensile_push.ros import fast_cdr
from prehensile_push.scenarios import load_scenario

SUBPROTOCOL = "foxglove.sdk.v1"    # what foxglove-sdk's server speaks (and the app)
MESSAGE_DATA = 0x01                # binary opcode of a server's message (protocol spec)
TIME = 0x02
WRENCH_TOPIC = "/wrist_ft/wrench"
WRENCH = "geometry_msgs/msg/WrenchStamped"


class FoxgloveClient:
    """The least of a Foxglove client: channels from 'advertise', subscribe, message data."""

    def __init__(self, ws, timeout_s: float = 10.0) -> None:
        self.ws = ws
        self.timeout_s = timeout_s
        self.server_info = None
        self.channels: dict[str, dict] = {}   # topic -> advertised channel
        self.times_ns: list[int] = []

    def wait_for_channels(self, count: int) -> None:
        deadline = time.monotonic() + self.timeout_s
        while len(self.channels) < count:
            assert time.monotonic() < deadline, f"only {sorted(self.channels)} advertised"
            self._handle(self.ws.recv(timeout=self.timeout_s))

    def _handle(self, frame):
        if isinstance(frame, str):
            message = json.loads(frame)
            if message["op"] == "serverInfo":
                self.server_info = message
            elif message["op"] == "advertise":
                self.channels.update({c["topic"]: c for c in message["channels"]})
            return None
        if frame[0] == TIME:
            self.times_ns.append(struct.unpack_from("<Q", frame, 1)[0])
            return None
        if frame[0] == MESSAGE_DATA:
            subscription, log_time_ns = struct.unpack_from("<IQ", frame, 1)
            return subscription, log_time_ns, bytes(frame[13:])
        return None

    def subscribe(self, topic: str, subscription_id: int) -> None:
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": subscription_id, "channelId": self.channels[topic]["id"]}]}))

    def unsubscribe(self, subscription_id: int) -> None:
        self.ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [subscription_id]}))

    def messages(self, count: int, within_s: float | None = None) -> list[tuple[int, int, bytes]]:
        """The next ``count`` message-data frames, or as many as came within ``within_s``."""
        out = []
        deadline = time.monotonic() + (within_s or self.timeout_s)
        while len(out) < count and time.monotonic() < deadline:
            try:
                frame = self.ws.recv(timeout=max(0.01, deadline - time.monotonic()))
            except TimeoutError:
                break
            data = self._handle(frame)
            if data is not None:
                out.append(data)
        if within_s is None:
            assert len(out) == count, f"{len(out)} of {count} messages within {self.timeout_s} s"
        return out


def foxglove_client(port: int, timeout_s: float = 10.0):
    """Connect (a context manager giving a :class:`FoxgloveClient`)."""
    @contextlib.contextmanager
    def session():
        with connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL],
                     open_timeout=timeout_s) as ws:
            yield FoxgloveClient(ws, timeout_s)
    return session()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class WrenchSource(ros.Node):
    """Publishes a WrenchStamped on /wrist_ft/wrench at 1 kHz, force.y counting the messages."""

    def __init__(self, context, real_time: bool = False) -> None:
        super().__init__("wrench_source", context=context, use_global_arguments=False)
        self.sent = 0
        self.real_time = real_time
        self.pub = self.create_publisher(ros.WrenchStamped, WRENCH_TOPIC, 10)
        status = self.create_publisher(ros.String, "/task/status", ros.qos_profile_latched)
        status.publish(ros.String(data='{"phase": "waiting"}'))
        self.create_timer(0.001, self.tick)

    def tick(self) -> None:
        self.sent += 1
        msg = ros.WrenchStamped()
        msg.header.frame_id = "l_force_torque_link"
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.wrench.force.y = float(self.sent)
        msg.wrench.torque.z = -0.25
        self.pub.publish(msg)
        if self.real_time:
            time.sleep(0.001)  # lockstep runs as fast as it can: keep it near 1 kHz of wall time


def test_served_topics_default_is_the_contract_and_entries_are_checked():
    every = served_topics(["*"])
    assert [t.name for t in every] == list(contract.TOPICS)
    assert {t.name: t.type_name for t in every} == {
        n: e.type_name for n, e in contract.TOPICS.items()}
    some = served_topics(["/sim/*", "wrist_ft/wrench", "/my/wrench:" + WRENCH],
                         resolve=lambda n: "/left_arm/" + n if not n.startswith("/") else n)
    names = [t.name for t in some]
    assert names[:-2] == [n for n in contract.TOPICS if n.startswith("/sim/")]
    assert names[-2:] == ["/left_arm/wrist_ft/wrench", "/my/wrench"]
    with pytest.raises(ValueError, match="matches no topic"):
        served_topics(["/nope"])
    with pytest.raises(ValueError, match="no message class"):
        served_topics(["/x:nope_msgs/msg/X"])
    latched = ServedTopic("/task/status", "std_msgs/msg/String",
                          contract.TOPICS["/task/status"].qos)
    assert not latched.thinned and ServedTopic(WRENCH_TOPIC, WRENCH,
                                               contract.TOPICS[WRENCH_TOPIC].qos).thinned


def test_rate_limit_keeps_the_rate_without_bursts():
    limit = RateLimit()
    arrivals_ns = range(0, 2_000_000_000, 1_000_000)          # 1 kHz for 2 s
    admitted = [t for t in arrivals_ns if limit.admit(t, 50.0)]
    assert len(admitted) == 100                                # 50 Hz, on the 20 ms grid
    assert all(b - a == 20_000_000 for a, b in zip(admitted, admitted[1:]))
    # after a gap no burst: the next admission opens a new grid
    assert limit.admit(5_000_000_000, 50.0) and not limit.admit(5_001_000_000, 50.0)
    assert all(RateLimit().admit(t, 0.0) for t in (0, 0, 1))  # 0: everything


def check_channels(client, *, sim_time: bool) -> None:
    """The whole contract advertised, the wrench with its rosbag2-layout ros2msg schema."""
    client.wait_for_channels(len(contract.TOPICS))
    assert set(client.channels) == set(contract.TOPICS)
    channel = client.channels[WRENCH_TOPIC]
    assert (channel["encoding"], channel["schemaName"], channel["schemaEncoding"]) == \
        ("cdr", WRENCH, "ros2msg")
    assert channel["schema"] == message_definition(WRENCH)
    assert "MSG: std_msgs/Header" in channel["schema"]
    assert ("time" in client.server_info["capabilities"]) == sim_time


def decode_wrenches(messages, subscription_id: int) -> list:
    decode = fast_cdr.decoder(ros.WrenchStamped)
    return [decode(data) for sub, _t, data in messages if sub == subscription_id]


def wait_until(condition, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.02)
    return condition()


def test_lockstep_client_lists_subscribes_and_decodes_a_wrench():
    context = ros.init([], backend="inproc")
    stop = threading.Event()
    spinner = None
    try:
        source = WrenchSource(context, real_time=True)
        bridge = FoxgloveBridgeNode(context=context, use_global_arguments=False,
                                    cli_args=["--ros-args", "-p", "port:=0",
                                              "-p", "max_rate_hz:=100.0"])
        spinner = threading.Thread(target=context.spin, kwargs={"until": stop.is_set})
        spinner.start()
        with foxglove_client(bridge.port) as client:
            check_channels(client, sim_time=False)
            assert not bridge.subscriptions_by_channel             # nobody watching: no ROS sub
            client.subscribe(WRENCH_TOPIC, 7)
            client.subscribe("/task/status", 8)
            got = client.messages(30)
            statuses = [data for sub, _t, data in got if sub == 8]
            assert len(statuses) == 1                     # latched: its one value, not thinned
            assert fast_cdr.decoder(ros.String)(statuses[0]).data == '{"phase": "waiting"}'
            wrenches = decode_wrenches(got, 7)
            assert wrenches and wrenches[0].header.frame_id == "l_force_torque_link"
            assert all(w.wrench.torque.z == -0.25 for w in wrenches)
            counts = [w.wrench.force.y for w in wrenches]
            assert counts == sorted(counts) and counts[-1] <= source.sent
            # thinned to 100 Hz of wall time from ~1 kHz: sequence numbers skip
            assert (counts[-1] - counts[0]) / max(len(counts) - 1, 1) > 2.0, counts
            assert bridge.thinned_out > 0
            client.unsubscribe(7)
            client.unsubscribe(8)
            # nobody watching again: the ROS subscriptions are gone
            assert wait_until(lambda: not bridge.subscriptions_by_channel)
    finally:
        stop.set()
        if spinner is not None:
            spinner.join(timeout=10)
        for node in list(context.nodes):
            node.destroy_node()
        ros.shutdown(context)


# A sim-time source over our DDS layer, as its own process: /clock and the wrench at 1 kHz of
# wall time, the sim time counting from 100 s, force.y counting the messages.
SOURCE = """
import time
import prehensile_push.ros as ros
context = ros.init([], backend="dds")
node = ros.Node("wrench_source", context=context)
clock_pub = node.create_publisher(ros.ClockMsg, "/clock", 10)
wrench_pub = node.create_publisher(ros.WrenchStamped, "/wrist_ft/wrench", 10)
state = {"n": 0}
def tick():
    state["n"] += 1
    stamp = ros.Time(nanoseconds=100_000_000_000 + state["n"] * 1_000_000).to_msg()
    clock = ros.ClockMsg()
    clock.clock = stamp
    clock_pub.publish(clock)
    msg = ros.WrenchStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = "l_force_torque_link"
    msg.wrench.force.y = float(state["n"])
    wrench_pub.publish(msg)
node.create_timer(0.001, tick)
print("publishing", flush=True)
try:
    context.spin()
except KeyboardInterrupt:
    pass
"""


def test_bridge_process_over_dds_serves_sim_time_and_a_thinned_wrench(tmp_path):
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.Random().randint(30, 200)),
               PYTHONUNBUFFERED="1", PREHENSILE_PUSH_BACKEND="dds",
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("CYCLONEDDS_URI", None)
    port = free_port()
    logs = {name: open(tmp_path / f"{name}.log", "w") for name in ("bridge", "source")}
    procs = {
        "bridge": subprocess.Popen(
            [sys.executable, "-m", "prehensile_push.cli", "run", "foxglove_bridge",
             "--ros-args", "-p", f"port:={port}", "-p", "use_sim_time:=true",
             "-p", "max_rate_hz:=20.0"],
            stdout=logs["bridge"], stderr=subprocess.STDOUT, env=env),
        "source": subprocess.Popen([sys.executable, "-c", SOURCE], stdout=logs["source"],
                                   stderr=subprocess.STDOUT, env=env),
    }
    log = lambda name: (tmp_path / f"{name}.log").read_text()  # noqa: E731
    try:
        assert wait_until(lambda: "serving" in log("bridge") or procs["bridge"].poll() is not None,
                          60.0), log("bridge")
        assert procs["bridge"].poll() is None, log("bridge")
        assert f"ws://127.0.0.1:{port}" in log("bridge")
        with foxglove_client(port, timeout_s=30.0) as client:
            check_channels(client, sim_time=True)
            client.subscribe(WRENCH_TOPIC, 3)
            first = client.messages(1)                 # discovery may take a moment
            window_s = 2.0
            got = first + client.messages(10_000, within_s=window_s)
        wrenches = decode_wrenches(got, 3)
        assert wrenches[0].header.frame_id == "l_force_torque_link"
        counts = [w.wrench.force.y for w in wrenches]
        assert counts == sorted(counts)
        # at most 20 per wall second (+1 for the first), from a 1 kHz stream
        assert len(got) - 1 <= 20 * window_s + 2, len(got)
        assert counts[-1] - counts[0] > 5 * (len(counts) - 1), counts
        # log times are the bridge's sim clock (from 100 s), next to the wrench's own stamps
        for (_sub, log_time_ns, _data), w in zip(got, wrenches):
            stamp_ns = w.header.stamp.sec * 1_000_000_000 + w.header.stamp.nanosec
            assert stamp_ns >= 100e9 and abs(log_time_ns - stamp_ns) < 0.5e9
        # the server's time (the protocol's time capability) is the same sim time
        assert client.times_ns and all(t >= 100e9 for t in client.times_ns[-3:])
        procs["bridge"].send_signal(signal.SIGINT)
        assert procs["bridge"].wait(timeout=15) == 0, log("bridge")
        assert "Traceback" not in log("bridge")
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        for f in logs.values():
            f.close()


def test_bad_settings_stop_the_process_with_one_line(tmp_path):
    env = dict(os.environ, PREHENSILE_PUSH_BACKEND="dds",
               ROS_DOMAIN_ID=str(random.Random().randint(30, 200)))
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        taken = busy.getsockname()[1]
        for args, text in ((["-p", f"port:={taken}"], "cannot serve on 127.0.0.1"),
                           (["-p", "port:=70000"], "port"),
                           (["-p", "topics:=['/nope']"], "matches no topic")):
            proc = subprocess.run([sys.executable, "-m", "prehensile_push.cli", "run",
                                   "foxglove_bridge", "--ros-args", *args], env=env,
                                  capture_output=True, text=True, timeout=60)
            assert proc.returncode == 2, (args, proc.stderr)
            assert "error: " in proc.stderr and text in proc.stderr, proc.stderr
            assert "Traceback" not in proc.stderr


def test_launch_foxglove_adds_the_bridge_to_either_layout():
    for layout in ("processes", "containers"):
        commands = dict(process_commands(RunOptions(layout=layout, foxglove_port=9001), {}))
        bridge = commands["foxglove_bridge"]
        assert bridge[:2] == ["run", "foxglove_bridge"]
        assert "port:=9001" in bridge and "use_sim_time:=true" in bridge
        assert "foxglove_bridge" not in dict(process_commands(RunOptions(layout=layout), {}))
    with pytest.raises(SystemExit) as exit_info:
        launch_main(["--scenario", "p1_to_minus45", "--foxglove", "0"])
    assert exit_info.value.code == 2


def test_lockstep_launch_serves_the_run_on_sim_time():
    """run_inproc with foxglove_port: the simulated F/T's wrench and the latched surface reach a
    client, logged on the run's sim time."""
    path = scenario_file("p1_to_minus45")
    scenario = replace(load_scenario(path), timeout_s=2.0)
    port = free_port()
    outcome = {}

    def run() -> None:
        try:
            outcome["result"] = run_inproc(scenario, str(path), RunOptions(foxglove_port=port))[0]
        except BaseException as exc:  # reported by the test below
            outcome["error"] = exc
    runner = threading.Thread(target=run)
    runner.start()
    try:
        deadline = time.monotonic() + 60.0
        while True:                                     # until the run has started the server
            assert runner.is_alive() and time.monotonic() < deadline, outcome
            try:
                session = foxglove_client(port)
                client = session.__enter__()
                break
            except OSError:
                time.sleep(0.05)
        try:
            check_channels(client, sim_time=True)
            client.subscribe("/wrist_ft/wrench_raw", 1)
            client.subscribe("/surface/pose", 2)
            got = client.messages(10)
        finally:
            session.__exit__(None, None, None)
    finally:
        runner.join(timeout=120)
    assert "error" not in outcome, outcome
    wrenches = decode_wrenches(got, 1)
    assert wrenches and all(w.header.frame_id.endswith("force_torque_link") for w in wrenches)
    assert [sub for sub, _t, _d in got].count(2) == 1     # the latched surface, once
    assert all(0 <= t <= 2.1e9 for _s, t, _d in got)      # log time: sim time of the run


def test_subscriptions_follow_the_clients_and_a_live_rate_change():
    """Without a network client: the server's callbacks as it would call them, in lockstep."""
    from types import SimpleNamespace
    context = ros.init([], backend="inproc")
    try:
        WrenchSource(context)
        bridge = FoxgloveBridgeNode(context=context, use_global_arguments=False,
                                    cli_args=["--ros-args", "-p", "port:=0"])
        wrench_id = next(i for i, (_c, t) in bridge.channels.items() if t.name == WRENCH_TOPIC)
        channel = SimpleNamespace(id=wrench_id, topic=WRENCH_TOPIC)
        a, b = SimpleNamespace(id=1), SimpleNamespace(id=2)
        context.spin(timeout_s=0.1)
        assert not bridge.subscriptions_by_channel
        bridge.listener.on_subscribe(a, channel)
        bridge.listener.on_subscribe(b, channel)
        context.spin(timeout_s=0.1)
        depth = lambda: bridge.subscriptions_by_channel[wrench_id].qos_profile.depth  # noqa
        assert depth() == 1                                    # thinned: the newest only
        forwarded = bridge.forwarded
        assert bridge.set_parameters([ros.Parameter("max_rate_hz", value=0.0)])[0].successful
        context.spin(timeout_s=0.1)
        assert depth() == 100                                  # every message: a real queue
        assert bridge.forwarded - forwarded >= 50              # ~100 of the 1 kHz in 0.1 s
        bridge.listener.on_unsubscribe(a, channel)
        context.spin(timeout_s=0.1)
        assert wrench_id in bridge.subscriptions_by_channel    # b still watches
        bridge.listener.on_unsubscribe(b, channel)
        context.spin(timeout_s=0.1)
        assert not bridge.subscriptions_by_channel
        refused = bridge.set_parameters([ros.Parameter("port", value=9000)])[0]
        assert not refused.successful and "restart" in refused.reason
    finally:
        for node in list(context.nodes):
            node.destroy_node()
        ros.shutdown(context)
