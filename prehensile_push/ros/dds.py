"""Cyclone DDS backend: separate OS processes, real DDS discovery, ROS 2 Jazzy's wire conventions.

Wire conventions (what rmw_cyclonedds_cpp does, so a real ROS 2 system sees and decodes us):
topic ``rt/<fully qualified name>``; type ``<pkg>::msg::dds_::<Type>_``; final structs in plain
CDR; every QoS policy set explicitly (qos.py); participant USER_DATA ``enclave=/;``; and the
``ros_discovery_info`` topic listing this process's nodes and their readers and writers, so that
``ros2 node list`` / ``ros2 topic info -v`` show them.

Executor: Python is not woken for every message. Measured (MEASURED.md): waking per message of a
1 kHz topic costs 14–18 % of a core per subscriber, draining every 10 ms about 6 %. So the
executor blocks on a waitset until data or the next timer, takes everything pending from every
reader, delivers it in source-timestamp order (each message to its callback, in order, up to the
queue depth — rclpy's semantics), fires due timers, and then does not wait on data again for
``batch_period_s``. The added delivery latency is at most that period
(``PREHENSILE_PUSH_DDS_BATCH_MS``, default 5 ms; 2 ms cost 25 % more CPU across the stack);
timers are not delayed by it.
"""
import os
import time

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds._clayer import ddspy_take, ddspy_write

from . import cyclone_log, fast_cdr, messages as msg
from .discovery import cyclone_uri
from ._context import Context
from .qos import DurabilityPolicy, HistoryPolicy, QoSProfile, to_dds_qos
from .type_hashes import TYPE_HASHES

_ANY = SampleState.Any | ViewState.Any | InstanceState.Any
_DISCOVERY_QOS = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def configure_network(environ=None) -> None:
    """Create this process's DDS domain with ROS 2's discovery settings (discovery.py), once.

    As rmw_cyclonedds_cpp does, the domain is created explicitly with our fragment followed by the
    user's ``CYCLONEDDS_URI``; the environment is left as it was, so child processes compute
    their own settings from the same variables. ``environ``: settings other than this process's
    (the launcher's monitor on the other side of a ``--netns`` link).
    """
    did = domain_id()
    if did in _domains:
        return
    cyclone_log.install()  # before the domain takes C's stderr for its log
    uri = cyclone_uri(environ)
    _domains[did] = Domain(did, uri) if uri else None


def release_network() -> None:
    """Delete the domains configure_network made, with their sockets and threads.

    For a process that runs one configuration after another (a ``--netns`` run's sockets live in
    a namespace that is removed after it); call it once no participant is left.
    """
    while _domains:
        _, domain = _domains.popitem()
        if domain is not None:
            domain.__del__()


#: domain id -> the Domain entity holding its configuration (kept alive for the process).
_domains: dict[int, Domain | None] = {}


def domain_id() -> int:
    text = os.environ.get("ROS_DOMAIN_ID", "0") or "0"
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"ROS_DOMAIN_ID must be an integer 0–232, got {text!r}") from None
    if not 0 <= value <= 232:
        raise ValueError(f"ROS_DOMAIN_ID must be 0–232, got {value}")
    return value


def _gid(entity) -> msg.Gid:
    return msg.Gid(data=list(entity.guid.bytes))


def _endpoint_qos(qos, msg_type: type, user_data: str = ""):
    """Return the profile's DDS QoS with rmw's endpoint USER_DATA.

    USER_DATA: ``[serviceid=…;|clientid=…;]typehash=RIHS01_…;``.
    """
    dds_qos = to_dds_qos(qos)
    hash_ = TYPE_HASHES.get(msg.ros_type_name(msg_type))
    user_data += f"typehash={hash_};" if hash_ else ""
    return Qos(Policy.Userdata(user_data.encode()), base=dds_qos) if user_data else dds_qos


class _Publisher:
    def __init__(self, context: "DdsContext", node, topic_name: str, msg_type: type, qos,
                 wire_name: str | None = None, user_data: str = "") -> None:
        self.context, self.node = context, node
        self.writer = DataWriter(context.participant,
                                 context.topic(topic_name, msg_type, wire_name),
                                 qos=_endpoint_qos(qos, msg_type, user_data))
        self.encode = fast_cdr.encoder(msg_type)

    def publish(self, message) -> None:
        self.publish_raw(self.encode(message))

    def publish_raw(self, data: bytes) -> None:
        """Write already-serialised CDR (bag play): no decode/encode round trip."""
        ret = ddspy_write(self.writer._ref, data)
        if ret < 0:
            raise RuntimeError(f"DDS write failed ({ret})")

    def subscription_count(self) -> int:
        return self.writer.get_publication_matched_status().current_count

    def destroy(self) -> None:
        self.context.forget(self.node, self)
        self.writer = None


class _Subscription:
    def __init__(self, context: "DdsContext", subscription, wire_name: str | None = None,
                 user_data: str = "") -> None:
        self.context, self.subscription = context, subscription
        self.node = subscription.node
        self.reader = DataReader(
            context.participant,
            context.topic(subscription.topic_name, subscription.msg_type, wire_name),
            qos=_endpoint_qos(subscription.qos_profile, subscription.msg_type, user_data))
        self.condition = ReadCondition(self.reader, _ANY)
        self.decode = fast_cdr.decoder(subscription.msg_type)
        context.waitset.attach(self.condition)

    def take(self, out: list, max_samples: int) -> None:
        result = ddspy_take(self.reader._ref, _ANY, max_samples)
        if isinstance(result, int):
            return
        for data, info in result:
            if info.valid_data:  # invalid samples: a writer left or disposed; nothing to deliver
                out.append((info.source_timestamp, len(out), self, data))

    def deliver(self, data: bytes) -> None:
        sub = self.subscription
        if sub.raw:
            sub.callback(data)
            return
        if sub.admit_raw is not None and not sub.admit_raw(data):
            return  # a replayed/older stamp or over the rate (a flood): counted by its guard
        try:
            message = self.decode(data)
        except Exception as exc:  # a malformed message never kills the subscriber
            sub.drop_malformed(exc)
            return
        sub.callback(message)

    def destroy(self) -> None:
        if self.reader is not None:
            self.context.waitset.detach(self.condition)
            self.context.forget(self.node, self)
            self.reader = None


class DdsContext(Context):
    """One DomainParticipant per process (as rmw does since Foxy), shared by its nodes."""

    def __init__(self, global_args=None, batch_period_s: float | None = None) -> None:
        super().__init__(global_args)
        configure_network()
        if batch_period_s is None:
            batch_period_s = self.default_batch_period_s()
        if not 0.0 <= batch_period_s <= 0.1:
            raise ValueError(f"DDS batch period must be 0–100 ms, got {batch_period_s * 1e3} ms")
        self.batch_period_s = batch_period_s
        self.participant = DomainParticipant(
            domain_id(), qos=Qos(Policy.Userdata(b"enclave=/;")))
        self.waitset = WaitSet(self.participant)
        self._topics: dict[str, Topic] = {}
        self._subscriptions: list[_Subscription] = []
        self._entities: dict[int, tuple[list, list]] = {}  # id(node) -> (readers, writers)
        self._discovery_writer = DataWriter(
            self.participant,
            Topic(self.participant, "ros_discovery_info", msg.ParticipantEntitiesInfo,
                  qos=to_dds_qos(_DISCOVERY_QOS)),
            qos=_endpoint_qos(_DISCOVERY_QOS, msg.ParticipantEntitiesInfo))
        self.delivered = 0

    @staticmethod
    def default_batch_period_s() -> float:
        """PREHENSILE_PUSH_DDS_BATCH_MS (default 5 ms), in seconds."""
        return float(os.environ.get("PREHENSILE_PUSH_DDS_BATCH_MS", "5")) / 1000.0

    def wall_time_ns(self) -> int:
        return time.time_ns()

    def topic(self, name: str, msg_type: type, wire_name: str | None = None) -> Topic:
        # ROS topic /a/b is DDS topic rt/a/b; services give their rq/…Request, rr/…Reply names.
        wire_name = wire_name or "rt" + name
        topic = self._topics.get(wire_name)
        if topic is None:
            topic = self._topics[wire_name] = Topic(self.participant, wire_name, msg_type)
        elif topic.data_type is not msg_type:
            raise TypeError(f"topic {name} already carries {topic.data_type.__name__}")
        return topic

    # -- entities and graph discovery ----------------------------------------------------------
    def add_node(self, node) -> None:
        super().add_node(node)
        self._entities[id(node)] = ([], [])
        self._announce()

    def remove_node(self, node) -> None:
        super().remove_node(node)
        self._entities.pop(id(node), None)
        self._announce()

    def create_publisher_impl(self, node, topic: str, msg_type: type, qos,
                              wire_name: str | None = None, user_data: str = ""):
        impl = _Publisher(self, node, topic, msg_type, qos, wire_name, user_data)
        self._entities[id(node)][1].append(impl)
        self._announce()
        return impl

    def create_subscription_impl(self, subscription, wire_name: str | None = None,
                                 user_data: str = ""):
        impl = _Subscription(self, subscription, wire_name, user_data)
        self._subscriptions.append(impl)
        self._entities[id(subscription.node)][0].append(impl)
        self._announce()
        return impl

    def forget(self, node, impl) -> None:
        if impl in self._subscriptions:
            self._subscriptions.remove(impl)
        readers, writers = self._entities.get(id(node), ([], []))
        for group in (readers, writers):
            if impl in group:
                group.remove(impl)
        self._announce()

    def _announce(self) -> None:
        info = msg.ParticipantEntitiesInfo(gid=_gid(self.participant))
        for node in self.nodes:
            readers, writers = self._entities.get(id(node), ([], []))
            info.node_entities_info_seq.append(msg.NodeEntitiesInfo(
                node_namespace=node.get_namespace(), node_name=node.get_name(),
                reader_gid_seq=[_gid(r.reader) for r in readers if r.reader is not None],
                writer_gid_seq=[_gid(w.writer) for w in writers if w.writer is not None]))
        self._discovery_writer.write(info)

    # -- executor ------------------------------------------------------------------------------
    def _drain(self) -> int:
        batch: list = []
        for sub in list(self._subscriptions):
            depth = sub.subscription.qos_profile.depth
            sub.take(batch, max(depth, 1) if sub.subscription.qos_profile.history
                     == HistoryPolicy.KEEP_LAST else 1 << 16)
        batch.sort(key=lambda entry: (entry[0], entry[1]))
        for _ts, _i, sub, data in batch:
            if sub.reader is None:
                continue
            sub.deliver(data)
            # A /clock sample may make sim-time timers due: fire them before later messages,
            # as a single-threaded rclpy executor would. Only those: a wall-clock timer (a
            # watchdog) fired here would judge its streams with their samples still in this
            # batch, undelivered (it held a live system whose process had been descheduled).
            if sub.subscription.topic_name == "/clock":
                self._fire_ready_timers(sim_time_only=True)
        self.delivered += len(batch)
        return len(batch)

    def _fire_ready_timers(self, sim_time_only: bool = False) -> None:
        for timer in self.ready_timers():
            if sim_time_only and not timer.clock.ros_time_is_active:
                continue
            if timer.is_ready():
                timer.call()

    def _next_wall_timer_ns(self) -> int | None:
        due = [t.next_call_ns for n in self.nodes for t in n.timers
               if not t.canceled and not t.clock.ros_time_is_active]
        return min(due) if due else None

    def _sim_time_to_next_sim_timer_s(self) -> float | None:
        """Return the sim time until the next sim-time timer is due, in seconds.

        It ends the batch pause early: a timer on sim time fires when the /clock sample that
        makes it due is delivered, so sleeping a whole batch period past that sample made 10 ms
        timers fire up to a batch period late (period p99 15 ms). Over DDS sim time runs at most
        about as fast as wall time (the bridge paces it), so waking after this long finds that
        sample about a millisecond later; if the run is slower, the next pause is shorter.
        """
        due = [t.next_call_ns - t.clock.now_ns() for n in self.nodes for t in n.timers
               if not t.canceled and t.clock.ros_time_is_active]
        return max(0.0, min(due) * 1e-9) if due else None

    def spin_once(self, timeout_s: float = 0.1) -> None:
        next_wall = self._next_wall_timer_ns()
        wait_s = timeout_s
        if next_wall is not None:
            wait_s = min(wait_s, max(0.0, (next_wall - time.time_ns()) * 1e-9))
        woke_for_data = False
        if wait_s > 0:
            woke_for_data = self.waitset.wait(int(wait_s * 1e9)) > 0
        started = time.monotonic()
        self._drain()
        self._fire_ready_timers()
        if woke_for_data and self.batch_period_s > 0:
            # Bound the wake-up rate: let messages gather for one batch period, unless a
            # timer is due sooner.
            pause = self.batch_period_s - (time.monotonic() - started)
            next_wall = self._next_wall_timer_ns()
            if next_wall is not None:
                pause = min(pause, (next_wall - time.time_ns()) * 1e-9)
            next_sim = self._sim_time_to_next_sim_timer_s()
            if next_sim is not None:
                pause = min(pause, next_sim)
            if pause > 0:
                time.sleep(pause)

    def spin_some(self, timeout_s: float) -> None:
        self.spin_once(timeout_s)

    def spin(self, until=None, timeout_s: float | None = None) -> None:
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while self.ok() and self.nodes:
            if until is not None and until():
                return
            if deadline is not None and time.monotonic() >= deadline:
                return
            self.spin_once()

    def shutdown(self) -> None:
        super().shutdown()
        for node in list(self.nodes):
            node.destroy_node()
