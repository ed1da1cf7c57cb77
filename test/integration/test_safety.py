"""If a node dies mid-task the others hold safely: the rod is never dropped, the grip never goes
below N_min, nothing commands the gripping point below the minimum clearance."""
import pytest

from prehensile_push.launching.run import RunOptions, run_inproc
from prehensile_push.paths import scenario_file
from prehensile_push.scenarios import load_scenario, with_overrides

from .phases import phase_at as _phase_at

N_MIN_P1 = 5.0
MIN_CLEARANCE_M = 0.02


#: P1 runs from about 10.7 s (calibration ≈ 5.3 s, re-tare, estimation ≈ 5 s at its two press
#: levels) to about 19 s.
KILL_S = 13.0


def run_with_kill(node: str, at_s: float, timeout_s: float = 20.0):
    path = scenario_file("p1_to_minus45")
    scenario = with_overrides(load_scenario(path), timeout_s=timeout_s)
    return run_inproc(scenario, str(path), RunOptions(kill_at_s={node: at_s}))


@pytest.mark.parametrize("node", ["state_estimator",
                                  pytest.param("trajectory_planner", marks=pytest.mark.long),
                                  pytest.param("ft_compensator", marks=pytest.mark.long)])
def test_losing_a_node_mid_pivot_holds_the_rod(node):
    result, monitor = run_with_kill(node, KILL_S)
    assert _phase_at(result, KILL_S) == ("executing", "P1"), "the kill comes during the pivot"
    assert not result["object_dropped"]
    assert result["min_grip_n"] >= N_MIN_P1 - 1e-9
    assert result["min_commanded_clearance_m"] >= MIN_CLEARANCE_M - 1e-6
    # Without an estimate, set points or a wrench the grasp clamps to N_max: rigid, no slip.
    late = [g for t, g in monitor.series["grip"] if t > KILL_S + 0.4]
    assert late and all(g == pytest.approx(120.0) for g in late[-20:])
    truth = [th for t, _l, th in monitor.series["true"] if t > KILL_S + 0.9]
    assert max(truth) - min(truth) < 0.02  # rad: the rod stays put once held


def test_losing_the_admittance_controller_keeps_the_arm_where_it_was():
    result, monitor = run_with_kill("admittance_controller", KILL_S)
    assert _phase_at(result, KILL_S) == ("executing", "P1"), "the kill comes during the pivot"
    assert not result["object_dropped"]
    assert result["min_grip_n"] >= N_MIN_P1 - 1e-9
    commands_after = [t for t, _h in monitor.series["command_height"] if t > KILL_S + 0.1]
    assert not commands_after  # nobody else commands the arm
