"""Services, parameter services, live updates, /parameter_events and /rosout on our layer."""
import json
import time

import pytest

import prehensile_push.ros as ros
from prehensile_push.ros import messages as msg
from prehensile_push.ros import srv_types as srv
from prehensile_push.ros.parameter_services import from_value_msg, to_value_msg
from prehensile_push.ros.services import pack, unpack


def _value(v):
    return msg.ParameterMsg(name="gain", value=to_value_msg(v))


def test_request_header_layout():
    body = srv.GetParameters.Request(names=["a"]).serialize()
    wire = pack(0x1122334455667788, 5, body)
    assert wire[:4] == body[:4] and wire[4:12] == bytes.fromhex("8877665544332211")
    assert unpack(wire) == (0x1122334455667788, 5, body)
    with pytest.raises(ValueError):
        unpack(wire[:10])


@pytest.mark.parametrize("value", [True, 3, 2.5, "x", [1, 2], [1.0, 2.0], ["a"], [True]])
def test_parameter_value_round_trip(value):
    assert from_value_msg(to_value_msg(value)) == value


@pytest.fixture
def inproc():
    context = ros.init([], backend="inproc")
    yield context
    ros.shutdown(context)


def _call(node, client, request):
    future = client.call_async(request)
    ros.spin_until_future_complete(node, future, timeout_sec=2.0)
    assert future.done()
    return future.result()


def test_parameter_services_in_process(inproc):
    server = ros.Node("server", context=inproc)
    server.declare_parameter("gain", 1.0, ros.ParameterDescriptor(
        floating_point_range=[ros.FloatingPointRange(from_value=0.0, to_value=10.0)]))
    server.declare_parameter("frame", "world", ros.ParameterDescriptor(read_only=True))
    seen = []

    def on_set(params):
        seen.extend((p.name, p.value) for p in params)
        ok = all(p.value != 7.0 for p in params)
        return ros.SetParametersResult(successful=ok, reason="" if ok else "7 is unlucky")
    server.add_on_set_parameters_callback(on_set)
    client_node = ros.Node("client", context=inproc)
    events = []
    client_node.create_subscription(msg.ParameterEvent, "/parameter_events", events.append, 100)
    setter = client_node.create_client(srv.SetParameters, "/server/set_parameters")
    getter = client_node.create_client(srv.GetParameters, "/server/get_parameters")
    lister = client_node.create_client(srv.ListParameters, "/server/list_parameters")
    describer = client_node.create_client(srv.DescribeParameters, "/server/describe_parameters")

    results = _call(client_node, setter, srv.SetParameters.Request(
        parameters=[_value(2.5), _value(7.0), _value(11.0), _value(3)])).results
    assert [r.successful for r in results] == [True, False, False, False]
    assert "unlucky" in results[1].reason and "range" in results[2].reason
    assert "DOUBLE" in results[3].reason
    assert server.get_parameter("gain").value == 2.5
    ro = _call(client_node, setter, srv.SetParameters.Request(parameters=[
        msg.ParameterMsg(name="frame", value=to_value_msg("base"))])).results[0]
    assert not ro.successful and "read-only" in ro.reason
    assert ("gain", 2.5) in seen and ("gain", 11.0) not in seen  # range checked before callbacks
    values = _call(client_node, getter, srv.GetParameters.Request(names=["gain", "nope"])).values
    assert from_value_msg(values[0]) == 2.5 and values[1].type == 0
    names = _call(client_node, lister, srv.ListParameters.Request()).result.names
    assert {"gain", "frame", "use_sim_time"} <= set(names)
    descriptor = _call(client_node, describer,
                       srv.DescribeParameters.Request(names=["gain"])).descriptors[0]
    assert descriptor.floating_point_range[0].to_value == 10.0
    inproc.run_until_idle()
    changed = [p.name for e in events if e.node == "/server" for p in e.changed_parameters]
    assert changed == ["gain"]  # only the successful set is announced


def test_rosout_carries_log_lines(inproc):
    node = ros.Node("talky", context=inproc)
    lines = []
    listener = ros.Node("listener", context=inproc)
    listener.create_subscription(msg.Log, "/rosout", lines.append,
                                 ros.QoSProfile(depth=100,
                                                durability=ros.DurabilityPolicy.TRANSIENT_LOCAL))
    node.get_logger().warning("wrist wrench stale")
    inproc.run_until_idle()
    mine = [line for line in lines if line.name == "talky"]
    assert mine and mine[-1].msg == "wrist wrench stale" and mine[-1].level == msg.Log.WARN


def test_parameter_set_and_trigger_across_processes(peer, dds_context):
    proc = peer("param_node", 8.0)
    node = ros.Node("tester")
    setter = node.create_client(srv.SetParameters, "/peer_params/set_parameters")
    trigger = node.create_client(ros.Trigger, "/peer_params/retare")
    assert setter.wait_for_service(timeout_sec=5.0), "peer's set_parameters never appeared"
    assert trigger.wait_for_service(timeout_sec=5.0)
    results = _call(node, setter, srv.SetParameters.Request(parameters=[_value(4.0)])).results
    assert results[0].successful
    rejected = _call(node, setter, srv.SetParameters.Request(parameters=[_value(7.0)])).results
    assert not rejected[0].successful and rejected[0].reason == "7 is unlucky"
    reply = _call(node, trigger, ros.Trigger.Request())
    assert reply.success and reply.message == "triggered 1"
    time.sleep(0.3)
    proc.kill()
    out, _ = proc.communicate()
    last = json.loads(out.strip().splitlines()[-1])
    assert last == {"gain": 4.0, "triggers": 1}  # the node's own state took the live update
