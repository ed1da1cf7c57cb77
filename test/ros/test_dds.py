"""Two OS processes over Cyclone DDS: default QoS, sensor QoS, latching, sim time, wire names."""
import json
import time

import pytest
from cyclonedds.qos import Policy
from cyclonedds.sub import DataReader

import prehensile_push.ros as ros
from prehensile_push.ros import messages as msg


def test_default_and_sensor_qos_across_processes(peer, dds_context):
    peer("talker", 6.0)
    node = ros.Node("listener")
    chatter, wrenches = [], []
    node.create_subscription(ros.String, "/chatter", lambda m: chatter.append(m.data), 10)
    node.create_subscription(ros.WrenchStamped, "/wrist_ft/wrench",
                             lambda m: wrenches.append(m.wrench.force.z),
                             ros.qos_profile_sensor_data)
    dds_context.spin(until=lambda: len(chatter) >= 100 and len(wrenches) >= 100, timeout_s=10.0)
    assert len(chatter) >= 100 and len(wrenches) >= 100
    numbers = [int(s.split()[1]) for s in chatter]
    assert numbers == sorted(numbers)  # reliable and in order
    assert numbers[-1] - numbers[0] == len(numbers) - 1  # nothing lost on a reliable topic
    assert wrenches == sorted(wrenches)


def test_latched_topic_reaches_a_late_subscriber(peer, dds_context):
    peer("talker", 6.0)
    time.sleep(2.0)  # the talker published /surface/pose once, long before we subscribe
    node = ros.Node("late")
    got = []
    node.create_subscription(ros.PoseStamped, "/surface/pose",
                             lambda m: got.append(m.pose.position.z), ros.qos_profile_latched)
    dds_context.spin(until=lambda: got, timeout_s=5.0)
    assert got == [pytest.approx(0.72)]


def test_wire_names_and_ros_discovery_info(peer, dds_context):
    """What a real ROS 2 system sees: rt/ topic, ROS IDL type name, our node in ros_discovery_info.

    (cyclonedds-python 11.0.1 segfaults taking builtin-topic samples, so the names are read from
    the DDS topic entities, and the node list from ros_discovery_info as `ros2 node list` does.)"""
    peer("talker", 6.0)
    node = ros.Node("names", namespace="/arm")
    sub = node.create_subscription(ros.String, "chatter", lambda m: None, 10)
    topic = dds_context.topic(sub.topic_name, ros.String)
    assert sub.topic_name == "/arm/chatter"
    assert topic.get_name() == "rt/arm/chatter"
    assert topic.get_type_name() == "std_msgs::msg::dds_::String_"
    participant = dds_context.participant
    from cyclonedds.topic import Topic
    from prehensile_push.ros.dds import _DISCOVERY_QOS
    from prehensile_push.ros.qos import to_dds_qos
    discovery = Topic(participant, "ros_discovery_info", msg.ParticipantEntitiesInfo,
                      qos=to_dds_qos(_DISCOVERY_QOS))
    assert discovery.get_type_name() == "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
    info_reader = DataReader(participant, discovery, qos=to_dds_qos(_DISCOVERY_QOS))
    nodes = {}
    deadline = time.monotonic() + 8.0
    # Each entity the peer creates re-announces its node: wait for the announcement with all.
    # Writers: its 3 topics, /rosout, /parameter_events and the 6 parameter services' replies.
    expected_writers = 3 + 2 + 6
    while time.monotonic() < deadline and len(getattr(nodes.get("peer_talker"), "writer_gid_seq",
                                                      ())) < expected_writers:
        for sample in info_reader.take(N=100):
            if hasattr(sample, "node_entities_info_seq"):
                assert len(sample.gid.data) == 16
                for entry in sample.node_entities_info_seq:
                    nodes[entry.node_name] = entry
        time.sleep(0.05)
    talker = nodes["peer_talker"]
    assert talker.node_namespace == "/"
    assert len(talker.writer_gid_seq) == expected_writers
    assert len(talker.reader_gid_seq) == 6  # the parameter services' requests
    assert participant.get_qos()[Policy.Userdata].data == b"enclave=/;"


def test_sim_time_timer_fires_100_times_per_simulated_second(peer):
    listener = peer("sim_timer", 5.0)
    peer("clock", 3.5)
    out, err = listener.communicate(timeout=20)
    fired = json.loads(out.strip().splitlines()[-1])
    # /clock is KEEP_LAST 1 (as rclpy subscribes to it) and delivered in batches (≤ one batch
    # period): a timer fires on the first clock sample at or past its due time, so the tick due
    # at k·10 ms may fire a few ms of sim time later — but once per tick, and before the next one.
    from prehensile_push.ros.dds import DdsContext
    lag_ns = min(9_000_000, 1_000_000 + int(DdsContext.default_batch_period_s() * 1.5e9))
    ticks = [t // 10_000_000 for t in fired if t > 0]
    assert ticks[:100] == list(range(1, 101)), err  # 100 firings in the first simulated second
    assert all(t - (t // 10_000_000) * 10_000_000 < lag_ns for t in fired[:100] if t > 0)
