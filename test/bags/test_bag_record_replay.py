"""Recording a run (the launcher's Recorder), reading it with independent readers, and `replay`.

Uses a short (2.5 s simulated) in-process run recorded once per session (conftest.short_run).
"""
from __future__ import annotations

import math
import subprocess
import sys
from collections import Counter, defaultdict

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from prehensile_push.bags import (QosProfile, bag_info, info_main, read_messages, type_hash,
                                  typestore)
from prehensile_push.bags import contract
from prehensile_push.bags.cli import replay_main
from prehensile_push.bags.replay import default_output, replay
from prehensile_push.ros.messages import PoseWithCovarianceStamped

from bag_runs import (
    ESTIMATOR_INPUTS, ESTIMATOR_VIZ_INPUTS, SHORT_CLOCKS, SHORT_STATES, TRUTH, assert_same_values,
    estimator_params_file,
)


def _states(bag):
    """[(log time, stamp ns, cdr)] of /object/state."""
    out = []
    for m in read_messages(bag, topics=["/object/state"]):
        s = PoseWithCovarianceStamped.deserialize(m.cdr).header.stamp
        out.append((m.log_time_ns, s.sec * 1_000_000_000 + s.nanosec, m.cdr))
    return out


# -- the recorded bag ----------------------------------------------------------------------
def test_recorded_run_has_the_contract_with_offered_qos(short_run):
    bag, _scenario = short_run
    info = bag_info(bag)
    assert not info.truncated
    topics = {t.name: t for t in info.topics}
    assert set(contract.TOPICS) <= set(topics)
    for name, c in contract.TOPICS.items():
        t = topics[name]
        assert t.type_name == c.type_name and t.type_hash == type_hash(c.type_name)
        assert t.qos == [contract.to_bag_qos(c.qos)], name
    assert topics["/wrist_ft/wrench_raw"].qos[0].reliability == "best_effort"
    assert topics["/fingertips/left/wrench"].qos[0].reliability == "best_effort"
    for latched in ("/surface/pose", "/task/goal", "/task/status"):
        assert topics[latched].qos == [QosProfile("reliable", "transient_local", "keep_last", 1)]
        assert topics[latched].count >= 1          # caught although published before recording
    # the 1 kHz streams are complete: one /clock and one raw wrench per simulated millisecond
    assert topics["/clock"].count == pytest.approx(SHORT_CLOCKS, abs=5)
    assert topics["/wrist_ft/wrench_raw"].count == topics["/clock"].count
    assert topics["/object/state"].count == pytest.approx(SHORT_STATES, abs=3)


def test_log_times_are_sim_time_at_receipt(short_run):
    bag, _ = short_run
    clock_type = contract.message_class("rosgraph_msgs/msg/Clock")
    n = 0
    for m in read_messages(bag, topics=["/clock", "/object/state"]):
        if m.topic == "/clock":
            c = clock_type.deserialize(m.cdr).clock
            assert m.log_time_ns == c.sec * 1_000_000_000 + c.nanosec
        else:                       # the estimator stamps with the same sim clock
            s = PoseWithCovarianceStamped.deserialize(m.cdr).header.stamp
            assert m.log_time_ns == s.sec * 1_000_000_000 + s.nanosec
        n += 1
    assert n > SHORT_CLOCKS


def test_recorded_bag_read_by_rosbags_and_mcap_ros2(short_run):
    """Every topic, type, count and value, read by rosbags (ROS2_JAZZY) and mcap_ros2's decoder,
    agree with each other and with our reader's bytes."""
    bag, _ = short_run
    ours = defaultdict(list)
    for m in read_messages(bag):
        ours[m.topic].append((m.log_time_ns, m.cdr))
    info = bag_info(bag)
    by_rosbags = defaultdict(list)
    with AnyReader([bag], default_typestore=typestore()) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == \
            {t.name: t.type_name for t in info.topics}
        for conn, ns, raw in reader.messages():
            by_rosbags[conn.topic].append((ns, bytes(raw), reader.deserialize(raw, conn.msgtype)))
        for conn in reader.connections:
            q = conn.ext.offered_qos_profiles[0]
            mine = info.topic(conn.topic).qos[0]
            assert (q.reliability.name.lower(), q.durability.name.lower(), q.depth) == \
                (mine.reliability, mine.durability, mine.depth)
    by_mcap = defaultdict(list)
    with open(next(bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.name == info.topic(channel.topic).type_name
            by_mcap[channel.topic].append((message.log_time, message.data, decoded))
    assert Counter({t: len(v) for t, v in ours.items()}) == \
        Counter({t.name: t.count for t in info.topics if t.count})
    for topic, expected in ours.items():
        rb, mc = by_rosbags[topic], by_mcap[topic]
        assert [(ns, cdr) for ns, cdr, _ in rb] == expected, topic
        assert [(ns, cdr) for ns, cdr, _ in mc] == expected, topic
        for (_n1, _c1, a), (_n2, _c2, b) in zip(rb, mc):
            assert_same_values(a, b, topic)


# -- replay --------------------------------------------------------------------------------
def test_replay_reproduces_the_short_run(short_run, tmp_path):
    bag, scenario = short_run
    params = estimator_params_file(tmp_path / "seed.yaml", scenario.seed)
    r = replay(bag, "state_estimator", params_file=params, out=tmp_path / "out")
    recorded, replayed = _states(bag), _states(tmp_path / "out")
    assert r.fed_topics and set(r.fed_topics) <= {*ESTIMATOR_INPUTS, *ESTIMATOR_VIZ_INPUTS}
    assert len(recorded) >= SHORT_STATES - 10 and len(replayed) - len(recorded) in (0, 1)
    assert replayed[:len(recorded)] == recorded          # same log times, stamps and bytes
    assert r.stats is not None and r.stats.summary()["estimates"] == len(replayed)


def test_rosbags_written_bag_replays_through_the_estimator(rosbags_bag, short_run, tmp_path,
                                                           capsys):
    bag, counts = rosbags_bag
    assert set(counts) == {*ESTIMATOR_INPUTS, TRUTH}
    info = bag_info(bag)
    assert all(not t.qos for t in info.topics)           # rosbags' writer stores no QoS
    out = tmp_path / "est"
    params = estimator_params_file(tmp_path / "seed.yaml", short_run[1].seed)
    assert replay_main([str(bag), "--node", "state_estimator", "--params", str(params),
                        "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert "replayed" in captured.out and "estimate vs ground truth" in captured.out
    assert "|l̂ − l| [mm]" in captured.out and "final" in captured.out
    assert "replay state_estimator" in captured.err         # the progress bar
    states = _states(out)
    assert len(states) == pytest.approx(SHORT_STATES, abs=3)
    # rosbags' CDR is the same bytes, so the estimates are those of the recorded run
    assert states[:len(_states(short_run[0]))] == _states(short_run[0])
    for _ln, _st, cdr in states:
        p = PoseWithCovarianceStamped.deserialize(cdr).pose.pose.position
        assert 0.05 < math.hypot(p.x, p.y) < 0.3


def test_replay_without_clock_synthesises_it(rosbags_bag_no_clock, tmp_path):
    bag, _counts = rosbags_bag_no_clock
    r = replay(bag, "state_estimator", out=tmp_path / "out")
    assert r.clock_synthesised
    states = _states(tmp_path / "out")
    assert len(states) == pytest.approx(SHORT_STATES, abs=5)
    assert all(ln == st for ln, st, _ in states)


def test_replay_default_output_name_and_refuses_to_overwrite(short_run, tmp_path, capsys):
    bag, _ = short_run
    assert default_output(bag, "state_estimator").name == f"{bag.name}_replay_state_estimator"
    assert default_output(bag / f"{bag.name}_0.mcap", "x").name == f"{bag.name}_0_replay_x"
    out = tmp_path / "o"
    assert replay_main([str(bag), "--node", "state_estimator", "-q", "-o", str(out)]) == 0
    assert replay_main([str(bag), "--node", "state_estimator", "-q", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "already exists" in err and err.count("\n") == 1
    assert replay_main([str(bag), "--node", "state_estimator", "-q", "-o", str(out),
                        "--overwrite", "-p", "initial_variance_m2:=0.02"]) == 0
    assert replay_main([str(bag), "--node", "state_estimator", "-q", "-o", str(tmp_path / "p"),
                        "-p", "initial_variance_m2:=-1.0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "initial_variance_m2" in err and "Traceback" not in err


# -- truncated, empty, not MCAP -------------------------------------------------------------
def test_truncated_bag_info_and_replay_read_what_is_there(short_run, tmp_path, capsys):
    bag, _ = short_run
    full = next(bag.glob("*.mcap"))
    with open(full, "rb") as f:
        chunks = sorted(make_reader(f).get_summary().chunk_indexes,
                        key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 2
    # mid-bag, not in the last chunk: the final flush at close may hold only a few messages
    # (a loaded machine's 1 s flushes make small chunks), none of them an estimate
    middle = chunks[(len(chunks) - 1) // 2]
    cut = tmp_path / "cut" / "cut_0.mcap"
    cut.parent.mkdir()
    cut.write_bytes(full.read_bytes()[:middle.chunk_start_offset + middle.chunk_length // 2])

    assert info_main([str(cut.parent)]) == 0
    out = capsys.readouterr().out
    assert "WARNING: file is truncated" in out
    info = bag_info(cut)
    assert info.truncated and 0 < info.message_count < bag_info(bag).message_count

    seed = short_run[1].seed
    assert replay_main([str(cut), "--node", "state_estimator", "-q", "-p", f"seed:={seed}",
                        "-o", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    assert "file is truncated" in captured.err and "before the cut" in captured.err
    assert "estimate vs ground truth" in captured.out
    replayed, recorded = _states(tmp_path / "out"), _states(bag)
    assert 0 < len(replayed) < len(recorded)
    # what is there is replayed as recorded (the last estimate may have lost inputs to the cut)
    assert replayed[:-1] == recorded[:len(replayed) - 1]


@pytest.mark.parametrize("content", [b"", b"not a bag at all\n" * 20, b"\x89MCAP0\r"])
def test_not_mcap_or_empty_is_a_clear_error(tmp_path, content, capsys):
    from prehensile_push.bags.play import play_main
    p = tmp_path / "bad.mcap"
    p.write_bytes(content)
    for main, argv in ((replay_main, ["--node", "state_estimator", "-o", str(tmp_path / "o")]),
                       (info_main, []), (play_main, [])):
        assert main([str(p), *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_cli_errors_have_no_traceback(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_text("hello\n")
    (tmp_path / "empty.mcap").write_bytes(b"")
    for argv in (["bag", "info", str(junk)], ["bag", "play", str(tmp_path / "empty.mcap")],
                 ["replay", str(junk), "--node", "state_estimator"]):
        proc = subprocess.run([sys.executable, "-m", "prehensile_push.cli", *argv],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2, (argv, proc.stderr)
        assert proc.stderr.startswith("error: ") and "Traceback" not in proc.stderr, argv
        assert proc.stderr.count("\n") == 1, proc.stderr


def test_missing_bag_and_unknown_node(tmp_path, short_run, capsys):
    assert replay_main([str(tmp_path / "nope"), "--node", "state_estimator"]) == 2
    assert "no such bag" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        replay_main([str(short_run[0]), "--node", "sim_bridge"])
    assert exc.value.code == 2


def test_contract_matches_the_running_system():
    """Every topic the system's nodes use is in the contract, with the type and the QoS their
    publishers offer (checked against the live in-process graph)."""
    import prehensile_push.ros as ros
    from prehensile_push.launching.monitor import RATE_TOPICS, RunMonitor
    from prehensile_push.launching.run import _load_class, scenario_parameters, RunOptions
    from prehensile_push.paths import scenario_file
    from prehensile_push.scenarios import load_scenario
    from prehensile_push.system import SYSTEM

    path = scenario_file("p1_to_minus45")
    scenario = load_scenario(path)
    params = scenario_parameters(scenario, str(path), RunOptions())
    ctx = ros.init([], backend="inproc")
    try:
        for spec in SYSTEM:
            _load_class(spec)(context=ctx, use_global_arguments=False,
                              cli_args=spec.ros_arguments(params.get(spec.executable)))
        RunMonitor(scenario, context=ctx, use_global_arguments=False)
        names = ctx.topic_names()
        assert set(names) == set(contract.TOPICS)
        # the monitor's names are relative (its namespace): in the default one, these
        assert {t if t.startswith("/") else "/" + t
                for t, _cls in RATE_TOPICS.values()} <= set(contract.TOPICS)
        for name, cls in names.items():
            assert contract.TOPICS[name].msg_type is cls, name
        for node in ctx.nodes:
            for pub in node.publishers:
                assert pub.qos_profile == contract.TOPICS[pub.topic_name].qos, \
                    (node.get_name(), pub.topic_name)
    finally:
        for node in list(ctx.nodes):
            node.destroy_node()
        ros.shutdown(ctx)


def test_record_qos_matches_every_publisher():
    from prehensile_push.ros.qos import DurabilityPolicy, ReliabilityPolicy, compatible
    for c in contract.TOPICS.values():
        sub = contract.record_qos(c.qos)
        assert compatible(c.qos, sub), c.name
        if c.latched:
            assert sub.durability == DurabilityPolicy.TRANSIENT_LOCAL
        else:
            assert sub.reliability == ReliabilityPolicy.BEST_EFFORT
        assert contract.from_bag_qos(contract.to_bag_qos(c.qos)) == c.qos
