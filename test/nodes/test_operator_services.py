"""Operator tools in the closed loop: every node's /diagnostics, the F/T re-tare, recalibration."""
import numpy as np
import pytest

import prehensile_push.ros as ros
from prehensile_push.launching.monitor import RunMonitor
from prehensile_push.launching.run import RunOptions, _load_class, scenario_parameters
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario
from prehensile_push.system import SYSTEM

pytestmark = pytest.mark.slow


@pytest.fixture
def system():
    path = scenario_file("p1_to_minus45")
    scenario = load_scenario(path)
    params = scenario_parameters(scenario, str(path), RunOptions(seed=1))
    context = ros.init([], backend="inproc")
    nodes = {spec.executable: _load_class(spec)(
        context=context, use_global_arguments=False,
        cli_args=spec.ros_arguments(params.get(spec.executable))) for spec in SYSTEM}
    # the run monitor sends the goal, as in a launched run
    nodes["monitor"] = RunMonitor(scenario, context=context, use_global_arguments=False)
    operator = ros.Node("operator", context=context)
    yield context, nodes, operator
    for node in list(context.nodes):
        node.destroy_node()
    ros.shutdown(context)


def _call(operator, client):
    future = client.call_async(ros.Trigger.Request())
    ros.spin_until_future_complete(operator, future, timeout_sec=1.0)
    return future.result()


def test_diagnostics_retare_and_recalibrate(system):
    context, nodes, operator = system
    diagnostics = {}

    def on_diagnostics(message):
        for status in message.status:
            diagnostics[status.name] = status
    operator.create_subscription(ros.DiagnosticArray, "/diagnostics", on_diagnostics, 50)
    compensator = nodes["ft_compensator"]
    context.spin(until=lambda: compensator.calibration is not None, timeout_s=30.0)
    assert compensator.calibration is not None
    retare = operator.create_client(ros.Trigger, "/ft_compensator/retare")
    recalibrate = operator.create_client(ros.Trigger, "/ft_compensator/recalibrate")
    before = compensator.calibration.force_bias_n.copy()
    reply = _call(operator, retare)
    assert reply.success, reply.message
    assert not _call(operator, retare).success  # one at a time
    context.spin(until=lambda: compensator.tare is None, timeout_s=2.0)
    assert compensator.tare is None
    change = np.linalg.norm(compensator.calibration.force_bias_n - before)
    # the start-up fit leaves a residual of the noisy raw signal; a re-tare moves it a little
    assert 0.0 < change < 0.5
    context.spin(timeout_s=1.5)
    states = {name.split(":")[0]: status for name, status in diagnostics.items()}
    assert set(states) == {spec.executable for spec in SYSTEM}  # every node reports
    rates = {k.key: k.value for k in states["sim_bridge"].values}
    assert float(rates["physics step rate [Hz]"].split()[0]) == pytest.approx(1000.0, rel=0.02)
    assert "last re-tare change [N]" in {k.key for k in states["ft_compensator"].values}
    # the planner is estimating by now: a calibration would turn the wrist under the task
    context.spin(until=lambda: nodes["trajectory_planner"].phase in ("estimating", "executing"),
                 timeout_s=10.0)
    refused = _call(operator, recalibrate)
    assert not refused.success and "refused" in refused.message
