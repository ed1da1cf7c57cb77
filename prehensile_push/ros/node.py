"""The rclpy-shaped Node shared by our two backends (Cyclone DDS and in-process lockstep).

The backend (a ``Context``) owns the transport and the executor; this module owns what a node
is: its names, parameters, clock, timers, publishers and subscriptions. Node code written against
this API runs unchanged on real rclpy.
"""
import math
import random
import time as _time
from typing import Any, Callable, Iterable

from . import messages as msg
from .parameters import (
    Parameter, ParameterDescriptor, ParameterError, check_value, load_params_file,
    parse_ros_arguments,
)
from .clock_guard import ClockJumpFilter
from .logger import Logger
from .qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, as_profile, qos_profile_clock
from .services import Client, Service
from .time import Clock, Duration, Time
from .timer import Timer


class Publisher:
    def __init__(self, node: "Node", topic: str, msg_type: type, qos: QoSProfile, impl) -> None:
        self.topic_name = topic
        self.msg_type = msg_type
        self.qos_profile = qos
        self._node = node
        self._impl = impl

    def publish(self, message) -> None:
        if not isinstance(message, self.msg_type):
            raise TypeError(
                f"{self.topic_name} takes {self.msg_type.__name__}, got {type(message).__name__}")
        self._impl.publish(message)

    def publish_raw(self, data: bytes) -> None:
        """Publish serialised CDR as received or recorded.

        Our backends only; rclpy has no such call.
        """
        self._impl.publish_raw(data)

    def get_subscription_count(self) -> int:
        return self._impl.subscription_count()

    def destroy(self) -> None:
        self._impl.destroy()


class Subscription:
    """A subscription.

    Messages wait in a KEEP_LAST queue of the profile's depth until the executor delivers them.
    """

    def __init__(self, node: "Node", topic: str, msg_type: type, callback: Callable,
                 qos: QoSProfile, raw: bool = False) -> None:
        self.topic_name = topic
        self.msg_type = msg_type
        self.callback = callback
        self.qos_profile = qos
        self.raw = raw  # deliver serialized CDR bytes instead of message objects (bag recording)
        self.node = node
        self.impl = None
        self.malformed_count = 0
        #: asked by our DDS executor before it decodes a sample: False drops it (counted by
        #: the asker), so a flood costs no decoding (input_guard.py); lockstep does not ask
        self.admit_raw: Callable[[bytes], bool] | None = None

    def drop_malformed(self, exc: Exception) -> None:
        """Count a sample that did not decode (and a reject in the node's diagnostics) and go on.

        Logged at most once a second per node (one call site, whatever the topic): a flood of
        bad samples at 1 kHz must not turn into 1000 log lines a second.
        """
        self.malformed_count += 1
        reject = getattr(self.node, "_diagnostics_reject", None)  # set by NodeDiagnostics
        if reject is not None:
            reject(f"malformed {self.topic_name}")
        self.node.get_logger().warning(
            f"dropped a malformed message on {self.topic_name}: {exc} "
            f"({self.malformed_count} so far)", throttle_duration_sec=1.0)

    def destroy(self) -> None:
        if self.impl is not None:
            self.impl.destroy()


def _join(namespace: str, name: str) -> str:
    return (namespace.rstrip("/") + "/" + name) if namespace not in ("", "/") else "/" + name


class Node:
    """rclpy.node.Node's API subset: topics, timers, parameters, clock, logger."""

    def __init__(self, node_name: str, *, context=None, cli_args: Iterable[str] | None = None,
                 namespace: str | None = None, use_global_arguments: bool = True,
                 parameter_overrides: list[Parameter] | None = None,
                 automatically_declare_parameters_from_overrides: bool = False,
                 enable_rosout: bool = True, start_parameter_services: bool = True,
                 **_: Any) -> None:
        from . import _context  # late: the context module depends on this one

        self.context = context or _context.default_context()
        local, _rest = parse_ros_arguments(["--ros-args", *cli_args] if cli_args and
                                           "--ros-args" not in cli_args else list(cli_args or []))
        args = self.context.global_args.merged_with(local) if use_global_arguments else local
        self._args = args
        self._name = args.node_name or node_name
        ns = args.namespace or namespace or "/"
        self._namespace = ns if ns.startswith("/") else "/" + ns
        self._clock = Clock(self.context.wall_time_ns)
        self._logger = Logger(self._name, self._clock)
        self.publishers: list[Publisher] = []
        self.subscriptions: list[Subscription] = []
        self.timers: list[Timer] = []
        self._parameters: dict[str, Parameter] = {}
        self._descriptors: dict[str, ParameterDescriptor] = {}
        # Overrides: params files in order, then -p, then constructor overrides (most specific
        # last).
        self._overrides: dict[str, tuple[Any, str]] = {}
        self._on_set_callbacks: list[Callable] = []
        self.services: list[Service] = []
        self.clients: list[Client] = []
        self.context_rng = random.Random()  # service/client ids only; never enters a result
        self._parameter_events = None
        for path in args.params_files:
            self._overrides.update(load_params_file(path, self._name, self._namespace))
        self._overrides.update(args.parameter_overrides)
        for p in parameter_overrides or []:
            self._overrides[p.name] = (p.value, "parameter_overrides")
        self.context.add_node(self)
        if enable_rosout:
            self._rosout = self.create_publisher(msg.Log, "/rosout", ROSOUT_QOS)
            self._logger.sink = self._publish_rosout
        self._parameter_events = self.create_publisher(
            msg.ParameterEvent, "/parameter_events", PARAMETER_EVENTS_QOS)
        if start_parameter_services:
            from .parameter_services import ParameterServices
            self._parameter_services = ParameterServices(self)
        self._clock_jumps = ClockJumpFilter(self)  # a bogus /clock sample is not a jump
        use_sim_time = self.declare_parameter("use_sim_time", False).value
        if use_sim_time:
            self._clock.use_sim_time(True)
            self._clock_sub = self.create_subscription(
                msg.Clock, "/clock", self._on_clock, qos_profile_clock)
        if automatically_declare_parameters_from_overrides:
            for name, (value, _src) in self._overrides.items():
                if name not in self._parameters:
                    self.declare_parameter(name, value)

    # --- names ------------------------------------------------------------------------------
    def get_name(self) -> str:
        return self._name

    def get_namespace(self) -> str:
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        return _join(self._namespace, self._name)

    def resolve_topic_name(self, topic: str) -> str:
        """Expand ~ and relative names, then apply remapping rules.

        The first match wins, as in rcl.
        """
        if topic.startswith("~"):
            name = self.get_fully_qualified_name() + topic[1:]
        elif topic.startswith("/"):
            name = topic
        else:
            name = _join(self._namespace, topic)
        for src, dst in self._args.remappings:
            if src.startswith("~"):
                src_fq = self.get_fully_qualified_name() + src[1:]
            else:
                src_fq = src if src.startswith("/") else _join(self._namespace, src)
            if src_fq == name:
                return dst if dst.startswith("/") else _join(self._namespace, dst)
        return name

    def resolve_service_name(self, service: str) -> str:
        return self.resolve_topic_name(service)

    # --- clock and logging ------------------------------------------------------------------
    def get_clock(self) -> Clock:
        return self._clock

    def get_logger(self) -> Logger:
        return self._logger

    def _publish_rosout(self, level: int, name: str, text: str, file: str, function: str,
                        line: int) -> None:
        # logging's levels (10..50) are rcl_interfaces/Log's levels.
        self._rosout.publish(msg.Log(stamp=self._clock.now().to_msg(), level=level, name=name,
                                     msg=text, file=file, function=function, line=line))

    def _on_clock(self, message: msg.Clock) -> None:
        new_ns = message.clock.sec * 1_000_000_000 + message.clock.nanosec
        if not self._clock_jumps.take(new_ns, self._clock.now_ns()):
            return
        jumped_back = new_ns < self._clock.now_ns()
        self._clock.set_sim_time(new_ns)
        if jumped_back:
            for timer in self.timers:
                timer.rearm()

    # --- entities ---------------------------------------------------------------------------
    def create_publisher(self, msg_type: type, topic: str, qos_profile: QoSProfile | int,
                         **_: Any) -> Publisher:
        qos = as_profile(qos_profile)
        name = self.resolve_topic_name(topic)
        publisher = Publisher(self, name, msg_type, qos,
                              self.context.create_publisher_impl(self, name, msg_type, qos))
        self.publishers.append(publisher)
        return publisher

    def create_subscription(self, msg_type: type, topic: str, callback: Callable,
                            qos_profile: QoSProfile | int, *, raw: bool = False,
                            **_: Any) -> Subscription:
        qos = as_profile(qos_profile)
        name = self.resolve_topic_name(topic)
        subscription = Subscription(self, name, msg_type, callback, qos, raw=raw)
        subscription.impl = self.context.create_subscription_impl(subscription)
        self.subscriptions.append(subscription)
        return subscription

    def _create_wire_publisher(self, msg_type: type, name: str, wire_name: str, qos: QoSProfile,
                               user_data: str) -> Publisher:
        """Create a writer on a DDS topic name of its own, listed under this node.

        For services' rq/…, rr/… topics.
        """
        return Publisher(self, wire_name, msg_type, qos, self.context.create_publisher_impl(
            self, name, msg_type, qos, wire_name=wire_name, user_data=user_data))

    def _create_wire_subscription(self, msg_type: type, name: str, wire_name: str,
                                  callback: Callable, qos: QoSProfile,
                                  user_data: str) -> Subscription:
        subscription = Subscription(self, name, msg_type, callback, qos, raw=True)
        subscription.impl = self.context.create_subscription_impl(
            subscription, wire_name=wire_name, user_data=user_data)
        return subscription

    def create_service(self, srv_type, srv_name: str, callback: Callable, **_: Any) -> Service:
        service = Service(self, srv_type, srv_name, callback)
        self.services.append(service)
        return service

    def create_client(self, srv_type, srv_name: str, **_: Any) -> Client:
        client = Client(self, srv_type, srv_name)
        self.clients.append(client)
        return client

    def destroy_service(self, service: Service) -> None:
        service.destroy()
        if service in self.services:
            self.services.remove(service)

    def destroy_client(self, client: Client) -> None:
        client.destroy()
        if client in self.clients:
            self.clients.remove(client)

    def create_timer(self, timer_period_sec: float, callback: Callable[[], None],
                     callback_group: Any = None, clock: Clock | None = None,
                     **_: Any) -> Timer:
        """Create a timer on the node's clock, or on ``clock`` (as rclpy's create_timer).

        E.g. a wall clock that keeps running when sim time stops: nodes/watchdog.py.
        """
        if not (isinstance(timer_period_sec, (int, float)) and math.isfinite(timer_period_sec)):
            raise ValueError(
                f"timer period must be a finite number of seconds, got {timer_period_sec!r}")
        timer = Timer(int(round(timer_period_sec * 1e9)), callback, clock or self._clock)
        self.timers.append(timer)
        self.context.timer_added(timer)
        return timer

    def destroy_timer(self, timer: Timer) -> None:
        timer.cancel()
        if timer in self.timers:
            self.timers.remove(timer)

    def destroy_publisher(self, publisher: Publisher) -> None:
        publisher.destroy()
        if publisher in self.publishers:
            self.publishers.remove(publisher)

    def destroy_subscription(self, subscription: Subscription) -> None:
        subscription.destroy()
        if subscription in self.subscriptions:
            self.subscriptions.remove(subscription)

    def destroy_node(self) -> None:
        for timer in self.timers:
            timer.cancel()
        for entity in [*self.services, *self.clients, *self.subscriptions, *self.publishers]:
            entity.destroy()
        self.timers, self.subscriptions, self.publishers = [], [], []
        self.services, self.clients = [], []
        self._logger.sink = None
        self.context.remove_node(self)

    # --- parameters -------------------------------------------------------------------------
    def declare_parameter(self, name: str, value: Any = None,
                          descriptor: ParameterDescriptor | None = None,
                          ignore_override: bool = False) -> Parameter:
        if name in self._parameters:
            raise ParameterError(f"node '{self._name}': parameter '{name}' is already declared")
        descriptor = descriptor or ParameterDescriptor()
        chosen, source = value, "default"
        if not ignore_override and name in self._overrides:
            chosen, source = self._overrides[name]
        chosen = check_value(self._name, name, chosen, value, descriptor,
                             "" if source == "default" else source)
        parameter = Parameter(name, chosen)
        self._parameters[name] = parameter
        self._descriptors[name] = descriptor
        if self._parameter_events is not None:
            from .parameter_services import parameter_event
            self._parameter_events.publish(parameter_event(self, new=[parameter]))
        return parameter

    def declare_parameters(self, namespace: str, parameters: list[tuple]) -> list[Parameter]:
        out = []
        for entry in parameters:
            name = f"{namespace}.{entry[0]}" if namespace else entry[0]
            out.append(self.declare_parameter(name, *entry[1:]))
        return out

    def has_parameter(self, name: str) -> bool:
        return name in self._parameters

    def get_parameter(self, name: str) -> Parameter:
        if name not in self._parameters:
            raise ParameterError(f"node '{self._name}': parameter '{name}' is not declared")
        return self._parameters[name]

    def get_parameters(self, names: list[str]) -> list[Parameter]:
        return [self.get_parameter(n) for n in names]

    def add_on_set_parameters_callback(self, callback: Callable) -> None:
        """``callback(list[Parameter]) -> SetParametersResult``, asked before every set (rclpy)."""
        self._on_set_callbacks.insert(0, callback)  # rclpy calls the newest first

    def remove_on_set_parameters_callback(self, callback: Callable) -> None:
        self._on_set_callbacks.remove(callback)

    def set_parameters(self, parameters: list[Parameter]) -> list[msg.SetParametersResult]:
        """Set each parameter on its own (rclpy): one SetParametersResult per parameter."""
        return [self.set_parameters_atomically([p]) for p in parameters]

    def set_parameters_atomically(self, parameters: list[Parameter]) -> msg.SetParametersResult:
        """All or none: checked against descriptors, then the node's callbacks, then applied."""
        from .parameter_services import check_set, parameter_event
        for p in parameters:
            if p.name == "use_sim_time":  # the clock is chosen at construction on our backends
                return msg.SetParametersResult(
                    successful=False, reason="use_sim_time is read at start-up on this backend")
            reason = check_set(self, p)
            if reason is not None:
                return msg.SetParametersResult(successful=False, reason=reason)
        for callback in self._on_set_callbacks:
            result = callback(list(parameters))
            if not result.successful:
                return msg.SetParametersResult(successful=False, reason=result.reason)
        for p in parameters:
            self._parameters[p.name].value = p.value
        if self._parameter_events is not None:
            self._parameter_events.publish(parameter_event(self, changed=parameters))
        return msg.SetParametersResult(successful=True)

    def undeclared_overrides(self) -> list[str]:
        """Return the overrides that named no declared parameter: likely typos in a params file."""
        return sorted(n for n in self._overrides if n not in self._parameters)


#: rclpy's rosout QoS (rcl_qos_profile_rosout_default): reliable, transient local, keep last 1000.
ROSOUT_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
from .parameter_services import PARAMETER_EVENTS_QOS  # noqa: E402  (after ROSOUT_QOS: no cycle)


def wall_clock_ns() -> int:
    return _time.time_ns()


__all__ = ["Node", "Publisher", "Subscription", "Timer", "Logger", "Time", "Duration", "Clock"]
