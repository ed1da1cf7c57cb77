"""Sample data for the bag tests: messages of several types, serialised with rosbags."""
from __future__ import annotations

import numpy as np

from prehensile_push.bags import BagWriter, QosProfile, typestore

T0 = 1_700_000_000_000_000_000          # ns, an arbitrary epoch time


def _stamp(ns):
    t = typestore().types["builtin_interfaces/msg/Time"]
    return t(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _header(ns, frame="world"):
    return typestore().types["std_msgs/msg/Header"](stamp=_stamp(ns), frame_id=frame)


def make_message(type_name: str, i: int, ns: int):
    """Return the i-th sample message of ``type_name`` (values depend on i)."""
    ts = typestore().types
    vec, point, quat = (ts["geometry_msgs/msg/Vector3"], ts["geometry_msgs/msg/Point"],
                        ts["geometry_msgs/msg/Quaternion"])
    pose = ts["geometry_msgs/msg/Pose"](position=point(x=0.1 * i, y=-0.2 * i, z=0.3),
                                        orientation=quat(x=0.0, y=0.0, z=np.sin(i / 10),
                                                         w=np.cos(i / 10)))
    if type_name == "geometry_msgs/msg/WrenchStamped":
        return ts[type_name](
            header=_header(ns, "ft_sensor"), wrench=ts["geometry_msgs/msg/Wrench"](
                force=vec(x=1.5 * i, y=-2.0, z=9.81), torque=vec(x=0.01 * i, y=0.02, z=-0.03)))
    if type_name == "geometry_msgs/msg/PoseStamped":
        return ts[type_name](header=_header(ns), pose=pose)
    if type_name == "geometry_msgs/msg/PoseWithCovarianceStamped":
        cov = np.arange(36, dtype=np.float64) * (i + 1) * 1e-3
        return ts[type_name](header=_header(ns), pose=ts["geometry_msgs/msg/PoseWithCovariance"](
            pose=pose, covariance=cov))
    if type_name == "std_msgs/msg/String":
        return ts[type_name](data=f"phase {i}: pivot ✓")
    if type_name == "std_msgs/msg/Float64":
        return ts[type_name](data=np.pi * i)
    if type_name == "rosgraph_msgs/msg/Clock":
        return ts[type_name](clock=_stamp(ns))
    if type_name == "sensor_msgs/msg/JointState":
        names = [f"joint_{k}" for k in range(7)]
        return ts[type_name](header=_header(ns, ""), name=names,
                             position=np.linspace(-1, 1, 7) * i, velocity=np.full(7, 0.5 * i),
                             effort=np.array([], dtype=np.float64))
    raise KeyError(type_name)


#: topic -> (type, qos, number of messages, period in ns)
TOPICS = {
    "/ft/wrench": ("geometry_msgs/msg/WrenchStamped",
                   QosProfile("best_effort", "volatile", "keep_last", 5), 40, 2_500_000),
    "/object/pose": ("geometry_msgs/msg/PoseStamped", QosProfile(), 20, 5_000_000),
    "/estimator/pose": ("geometry_msgs/msg/PoseWithCovarianceStamped", QosProfile(), 15,
                        7_000_000),
    "/phase": ("std_msgs/msg/String",
               QosProfile("reliable", "transient_local", "keep_last", 1), 3, 30_000_000),
    "/grasp/force": ("std_msgs/msg/Float64", QosProfile("reliable", "volatile", "keep_all", 0),
                     25, 4_000_000),
    "/clock": ("rosgraph_msgs/msg/Clock", QosProfile("best_effort", "volatile", "keep_last", 1),
               30, 3_333_333),
    "/joint_states": ("sensor_msgs/msg/JointState", QosProfile(), 20, 5_000_000),
}


def sample_stream():
    """All sample messages as (log_time_ns, topic, type, msg, cdr), sorted by time."""
    out = []
    for topic, (typ, _qos, n, period) in TOPICS.items():
        for i in range(n):
            ns = T0 + 1_000_000 + i * period
            msg = make_message(typ, i, ns)
            out.append((ns, topic, typ, msg, bytes(typestore().serialize_cdr(msg, typ))))
    out.sort(key=lambda r: (r[0], r[1]))
    return out


def write_sample_bag(bag_dir, **kwargs):
    stream = sample_stream()
    with BagWriter(bag_dir, **kwargs) as w:
        for topic, (typ, qos, _n, _p) in TOPICS.items():
            w.add_topic(topic, typ, qos)
        for ns, topic, _typ, _msg, cdr in stream:
            w.write(topic, cdr, log_time_ns=ns, publish_time_ns=ns - 1000)
    return stream


def assert_msg_equal(expected, got, path="msg"):
    """Assert field-by-field equality.

    ``expected`` is a rosbags message, ``got`` any attribute-style message (rosbags dataclass or
    mcap_ros2 dynamic class).  Floats must match exactly.
    """
    if hasattr(expected, "__dataclass_fields__"):
        for f in expected.__dataclass_fields__:
            if f != "__msgtype__":
                assert_msg_equal(getattr(expected, f), getattr(got, f), f"{path}.{f}")
    elif isinstance(expected, (np.ndarray, list, tuple)):
        assert len(expected) == len(got), f"{path}: length {len(expected)} != {len(got)}"
        for k, (x, y) in enumerate(zip(expected, got)):
            assert_msg_equal(x, y, f"{path}[{k}]")
    else:
        assert expected == got, f"{path}: {expected!r} != {got!r}"
