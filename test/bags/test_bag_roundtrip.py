"""A bag written by BagWriter is read back completely by two independent readers."""
from __future__ import annotations

from collections import Counter, defaultdict

import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from prehensile_push.bags import (BagInfo, QosProfile, bag_info, message_definition,
                                  read_messages, type_hash, typestore)

from bag_samples import TOPICS, assert_msg_equal


def _expected_by_topic(stream):
    out = defaultdict(list)
    for ns, topic, _typ, msg, cdr in stream:
        out[topic].append((ns, msg, cdr))
    return out


def test_rosbags_reads_everything(sample_bag):
    bag_dir, stream = sample_bag
    expected = _expected_by_topic(stream)
    got = defaultdict(list)
    with AnyReader([bag_dir], default_typestore=typestore()) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == \
            {t: v[0] for t, v in TOPICS.items()}
        assert reader.message_count == len(stream)
        for conn, ns, raw in reader.messages():
            got[conn.topic].append((ns, reader.deserialize(raw, conn.msgtype), bytes(raw)))
        for conn in reader.connections:      # QoS and hash as rosbags sees them
            assert conn.digest == type_hash(conn.msgtype)
            q = conn.ext.offered_qos_profiles[0]
            mine = TOPICS[conn.topic][1]
            assert q.reliability.name.lower() == mine.reliability
            assert q.durability.name.lower() == mine.durability
            assert q.history.name.lower() == mine.history and q.depth == mine.depth
    assert set(got) == set(expected)
    for topic, exp in expected.items():
        assert len(got[topic]) == len(exp) == TOPICS[topic][2]
        for (ens, emsg, ecdr), (gns, gmsg, gcdr) in zip(exp, got[topic]):
            assert gns == ens and gcdr == ecdr
            assert_msg_equal(emsg, gmsg, topic)


def test_mcap_ros2_decoder_reads_everything(sample_bag):
    bag_dir, stream = sample_bag
    expected = _expected_by_topic(stream)
    got = defaultdict(list)
    mcap_file = next(bag_dir.glob("*.mcap"))
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == "ros2"
        summary = reader.get_summary()
        assert summary.statistics.message_count == len(stream)
        assert summary.statistics.chunk_count >= 1
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
            assert schema.data.decode() == message_definition(schema.name)
        for ch in summary.channels.values():
            typ, qos = TOPICS[ch.topic][:2]
            assert ch.message_encoding == "cdr"
            assert summary.schemas[ch.schema_id].name == typ
            assert ch.metadata["topic_type_hash"] == typestore().hash_rihs01(typ)
            [profile] = yaml.safe_load(ch.metadata["offered_qos_profiles"])
            assert profile == qos.to_dict()
            assert summary.statistics.channel_message_counts[ch.id] == TOPICS[ch.topic][2]
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            got[channel.topic].append((message.log_time, decoded, message.data,
                                       message.publish_time))
        [meta] = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
    assert set(got) == set(expected)
    for topic, exp in expected.items():
        assert len(got[topic]) == len(exp)
        for (ens, emsg, ecdr), (gns, gmsg, gcdr, gpub) in zip(exp, got[topic]):
            assert (gns, gpub, gcdr) == (ens, ens - 1000, ecdr)
            assert_msg_equal(emsg, gmsg, topic)
    inner = yaml.safe_load(meta.metadata["serialized_metadata"])
    assert meta.metadata["ROS_DISTRO"] == "jazzy"
    assert inner["message_count"] == len(stream) and inner["version"] == 9


def test_metadata_yaml_rosbag2_v9(sample_bag):
    bag_dir, stream = sample_bag
    info = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert list(info) == ["version", "storage_identifier", "duration", "starting_time",
                          "message_count", "topics_with_message_count", "compression_format",
                          "compression_mode", "relative_file_paths", "files", "custom_data",
                          "ros_distro"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy"
    assert info["relative_file_paths"] == ["run1_0.mcap"]
    assert info["message_count"] == len(stream)
    times = [r[0] for r in stream]
    assert info["starting_time"]["nanoseconds_since_epoch"] == min(times)
    assert info["duration"]["nanoseconds"] == max(times) - min(times)
    assert info["files"][0]["message_count"] == len(stream)
    counts = Counter(r[1] for r in stream)
    for t in info["topics_with_message_count"]:
        md = t["topic_metadata"]
        assert t["message_count"] == counts[md["name"]]
        assert md["type"] == TOPICS[md["name"]][0] and md["serialization_format"] == "cdr"
        assert md["type_description_hash"] == type_hash(md["type"])
        assert [QosProfile.from_dict(q) for q in md["offered_qos_profiles"]] == \
            [TOPICS[md["name"]][1]]
        q = md["offered_qos_profiles"][0]
        assert q["deadline"] == {"sec": 9223372036, "nsec": 854775807}
        assert q["liveliness"] == "automatic" and q["avoid_ros_namespace_conventions"] is False


def test_own_reader_and_info(sample_bag):
    bag_dir, stream = sample_bag
    msgs = list(read_messages(bag_dir))
    assert [(m.log_time_ns, m.topic, m.cdr) for m in msgs] == \
        [(ns, topic, cdr) for ns, topic, _t, _m, cdr in stream]
    assert all(m.publish_time_ns == m.log_time_ns - 1000 for m in msgs)
    assert {m.topic: m.type_name for m in msgs} == {t: v[0] for t, v in TOPICS.items()}
    only = list(read_messages(bag_dir / "run1_0.mcap", topics=["/phase", "/clock"]))
    assert Counter(m.topic for m in only) == {"/phase": 3, "/clock": 30}

    info = bag_info(bag_dir)
    assert isinstance(info, BagInfo) and not info.truncated
    assert info.message_count == len(stream)
    assert info.start_ns == stream[0][0] and info.end_ns == max(r[0] for r in stream)
    assert info.ros_distro == "jazzy"
    for name, (typ, qos, n, _p) in TOPICS.items():
        t = info.topic(name)
        assert (t.type_name, t.count, t.qos, t.type_hash) == (typ, n, [qos], type_hash(typ))
    text = str(info)
    assert "Storage id:        mcap" in text and f"Messages:          {len(stream)}" in text
    assert "Topic: /ft/wrench | Type: geometry_msgs/msg/WrenchStamped | Count: 40" in text
    assert "best_effort/volatile/keep_last(5)" in text


def test_schema_text_layout():
    text = message_definition("geometry_msgs/msg/PoseWithCovarianceStamped")
    sep = "\n" + "=" * 80 + "\nMSG: "
    parts = text.split(sep)
    assert parts[0] == "std_msgs/Header header\ngeometry_msgs/PoseWithCovariance pose\n"
    # depth first, sorted dependencies, each once
    assert [p.split("\n", 1)[0] for p in parts[1:]] == [
        "geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose", "geometry_msgs/Point",
        "geometry_msgs/Quaternion", "std_msgs/Header", "builtin_interfaces/Time"]
    assert "float64[36] covariance" in text
