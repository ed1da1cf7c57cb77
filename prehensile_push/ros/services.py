"""Services on our backends (create_service, create_client, call_async) in rmw's wire format.

A service is a request topic ``rq/<name>Request`` and a reply topic ``rr/<name>Reply``; each
sample is the 4-byte encapsulation, a 16-byte request header (client id: uint64, sequence
number: int64, little endian as rmw_cyclonedds_cpp writes them natively) and the plain CDR body
(srv_types.py). Endpoints announce ``serviceid=…;`` / ``clientid=…;`` in USER_DATA, which real
clients use to tell that the server is available (rmw ``check_for_service_reader_writer``).
QoS is rmw's ``rmw_qos_profile_services_default`` (reliable, volatile, keep last 10).

The in-process backend carries the same bytes on the same names, so a service behaves alike there.
"""
import itertools
import random
import struct
import threading
import time
from typing import Callable

from .qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from .srv_types import wire_type

_HEADER = struct.Struct("<Qq")
ENCAPSULATION_BYTES = 4
SERVICES_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
#: rmw_send_response waits this long for the client's reply reader to be matched.
REPLY_MATCH_WAIT_S = 0.1


def wire_names(service_name: str) -> tuple[str, str]:
    """Return the DDS topics of a service's request and reply (``/a/b`` -> ``rq/a/bRequest``)."""
    return "rq" + service_name + "Request", "rr" + service_name + "Reply"


def _endpoint_id(rng: random.Random) -> str:
    """Draw a 16-byte id, spelled as rmw's csid_to_string does (hex bytes joined by '.')."""
    data = rng.getrandbits(128).to_bytes(16, "little")
    return f"{data[0]:02x}" + "".join(f".{b:x}" for b in data[1:])


def pack(guid: int, seq: int, body_cdr: bytes) -> bytes:
    """Insert the request header after the encapsulation of a serialised struct."""
    split = ENCAPSULATION_BYTES
    return body_cdr[:split] + _HEADER.pack(guid, seq) + body_cdr[split:]


def unpack(data: bytes) -> tuple[int, int, bytes]:
    """(client id, sequence number, the struct's CDR with its encapsulation) of a sample."""
    if len(data) < ENCAPSULATION_BYTES + _HEADER.size:
        raise ValueError(f"service sample of {len(data)} bytes has no request header")
    guid, seq = _HEADER.unpack_from(data, ENCAPSULATION_BYTES)
    body_start = ENCAPSULATION_BYTES + _HEADER.size
    return guid, seq, data[:ENCAPSULATION_BYTES] + data[body_start:]


class Future:
    """rclpy.task.Future's surface used here: done(), result(), add_done_callback()."""

    def __init__(self) -> None:
        self._done = threading.Event()
        self._result = None
        self._exception: BaseException | None = None
        self._callbacks: list[Callable] = []

    def done(self) -> bool:
        return self._done.is_set()

    def result(self):
        if self._exception is not None:
            raise self._exception
        return self._result

    def exception(self):
        return self._exception

    def set_result(self, value) -> None:
        self._result = value
        self._done.set()
        for callback in self._callbacks:
            callback(self)

    def set_exception(self, exc: BaseException) -> None:
        self._exception = exc
        self._done.set()
        for callback in self._callbacks:
            callback(self)

    def add_done_callback(self, callback: Callable) -> None:
        if self.done():
            callback(self)
        else:
            self._callbacks.append(callback)


class Service:
    """The server side: requests in, ``callback(request, response) -> response`` out."""

    def __init__(self, node, srv_type, name: str, callback: Callable) -> None:
        self.node, self.srv_type, self.callback = node, srv_type, callback
        self.srv_name = node.resolve_service_name(name)
        request_topic, reply_topic = wire_names(self.srv_name)
        user_data = f"serviceid={_endpoint_id(node.context_rng)};"
        self._reply = node._create_wire_publisher(wire_type(srv_type.Response), self.srv_name,
                                                  reply_topic, SERVICES_QOS, user_data)
        self._request = node._create_wire_subscription(wire_type(srv_type.Request), self.srv_name,
                                                       request_topic, self._on_request,
                                                       SERVICES_QOS, user_data)
        self.rejected = 0

    def _on_request(self, data: bytes) -> None:
        try:
            guid, seq, body = unpack(data)
            request = self.srv_type.Request.deserialize(body)
        except Exception as exc:  # a malformed request never kills the server
            self.rejected += 1
            self.node.get_logger().warning(f"service {self.srv_name}: dropped a malformed request "
                                           f"({exc})", throttle_duration_sec=1.0)
            return
        try:
            response = self.callback(request, self.srv_type.Response())
        except Exception as exc:  # a failing handler answers nothing, like rclpy, but says why
            self.node.get_logger().error(f"service {self.srv_name}: handler failed: {exc!r}")
            return
        self._wait_for_reply_reader()
        self._reply.publish_raw(pack(guid, seq, response.serialize()))

    def _wait_for_reply_reader(self) -> None:
        deadline = time.monotonic() + REPLY_MATCH_WAIT_S
        while self._reply.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.005)

    def destroy(self) -> None:
        self._request.destroy()
        self._reply.destroy()


class Client:
    """The client side: ``call_async(request) -> Future`` completed when the reply arrives."""

    _ids = itertools.count(1)

    def __init__(self, node, srv_type, name: str) -> None:
        self.node, self.srv_type = node, srv_type
        self.srv_name = node.resolve_service_name(name)
        request_topic, reply_topic = wire_names(self.srv_name)
        self._guid = node.context_rng.getrandbits(63) | 1
        user_data = f"clientid={_endpoint_id(node.context_rng)};"
        self._request = node._create_wire_publisher(wire_type(srv_type.Request), self.srv_name,
                                                    request_topic, SERVICES_QOS, user_data)
        self._reply = node._create_wire_subscription(wire_type(srv_type.Response), self.srv_name,
                                                     reply_topic, self._on_reply, SERVICES_QOS,
                                                     user_data)
        self._pending: dict[int, Future] = {}

    def service_is_ready(self) -> bool:
        return self._request.get_subscription_count() > 0

    def wait_for_service(self, timeout_sec: float | None = None) -> bool:
        deadline = None if timeout_sec is None else time.monotonic() + timeout_sec
        while not self.service_is_ready():
            if deadline is not None and time.monotonic() >= deadline:
                return False
            self.node.context.spin_some(0.01)
        return True

    def call_async(self, request) -> Future:
        seq = next(self._ids)
        future = self._pending[seq] = Future()
        self._request.publish_raw(pack(self._guid, seq, request.serialize()))
        return future

    def _on_reply(self, data: bytes) -> None:
        try:
            guid, seq, body = unpack(data)
        except ValueError:
            return
        if guid != self._guid or seq not in self._pending:
            return  # another client's reply (replies go to every client of the service)
        future = self._pending.pop(seq)
        try:
            future.set_result(self.srv_type.Response.deserialize(body))
        except Exception as exc:
            future.set_exception(exc)

    def destroy(self) -> None:
        self._request.destroy()
        self._reply.destroy()
