"""`ros2 param set` on each node: gains and limits change the running node, the rest is refused."""
import pytest

import prehensile_push.ros as ros
from prehensile_push.ros import srv_types as srv
from prehensile_push.ros.messages import ParameterMsg
from prehensile_push.ros.parameter_services import to_value_msg
from prehensile_push.system import node_spec
from prehensile_push.launching.run import _load_class

#: (node, a live parameter, a new in-range value, a start-up-only parameter)
CASES = [
    ("admittance_controller", "max_speed_m_per_s", 0.02, "rate_hz"),
    ("grasp_controller", "P1.k_p", 2.5, "filter_gamma_per_s"),
    ("state_estimator", "wrench_timeout_s", 0.2, "measurement_variance_m2"),
    ("trajectory_planner", "tolerance_theta_deg", 0.5, "primitive"),
    ("ft_compensator", None, None, "calibration_tilt_deg"),
    ("sim_bridge", None, None, "ati_noise_scale"),
]


@pytest.fixture
def context():
    ctx = ros.init([], backend="inproc")
    yield ctx
    ros.shutdown(ctx)


def _set(client_node, node_name, name, value):
    client = client_node.create_client(srv.SetParameters, f"/{node_name}/set_parameters")
    future = client.call_async(srv.SetParameters.Request(
        parameters=[ParameterMsg(name=name, value=to_value_msg(value))]))
    ros.spin_until_future_complete(client_node, future, timeout_sec=1.0)
    return future.result().results[0]


@pytest.mark.parametrize("executable, live, value, startup", CASES)
def test_live_and_startup_parameters(context, executable, live, value, startup):
    spec = node_spec(executable)
    node = _load_class(spec)(context=context, use_global_arguments=False,
                             cli_args=spec.ros_arguments())
    tester = ros.Node("tester", context=context)
    if live is not None:
        result = _set(tester, executable, live, value)
        assert result.successful, result.reason
        assert node.p[live] == value  # the node's own values, which its loops read
        assert node.get_parameter(live).value == value
        out_of_range = _set(tester, executable, live, -1.0)
        assert not out_of_range.successful and node.p[live] == value
    before = node.get_parameter(startup).value
    refused = _set(tester, executable, startup, before)
    assert not refused.successful and "restart" in refused.reason


def test_grasp_limits_must_stay_ordered(context):
    spec = node_spec("grasp_controller")
    node = _load_class(spec)(context=context, use_global_arguments=False,
                             cli_args=spec.ros_arguments())
    tester = ros.Node("tester", context=context)
    n_max = node.p["P1.n_max_n"]
    result = _set(tester, "grasp_controller", "P1.n_min_n", n_max + 1.0)
    assert not result.successful and "below" in result.reason
    assert node.p["P1.n_min_n"] < n_max
