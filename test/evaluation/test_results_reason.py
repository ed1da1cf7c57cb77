"""A run that reached its time limit mid-task says so (launching/results.py)."""
from types import SimpleNamespace

from prehensile_push.launching.results import _unfinished_reason


def _case(phase, primitive, now_s, dropped=False):
    scenario = SimpleNamespace(timeout_s=150.0)
    monitor = SimpleNamespace(dropped=dropped, now_s=lambda: now_s)
    return scenario, monitor, SimpleNamespace(phase=phase, primitive=primitive)


def test_a_task_still_running_at_the_runs_limit_gets_that_reason():
    assert _unfinished_reason(*_case("executing", "G", 150.0)) == \
        "run ended at its 150 s limit with the task still executing, G"
    assert _unfinished_reason(*_case("estimating", "P1", 150.2)) == \
        "run ended at its 150 s limit with the task still estimating"


def test_ended_dropped_or_early_runs_keep_their_own_reason():
    assert _unfinished_reason(*_case("failed", "G", 150.0)) == ""
    assert _unfinished_reason(*_case("executing", "S", 150.0, dropped=True)) == ""
    assert _unfinished_reason(*_case("executing", "S", 20.0)) == ""
