"""The wall-clock watchdog (nodes/watchdog.py): holds when sim time stops, off in lockstep."""
import pytest

import prehensile_push.ros as ros
from prehensile_push.nodes.watchdog import WallWatchdog
from prehensile_push.ros.diagnostics import NodeDiagnostics


@pytest.fixture
def inproc():
    context = ros.init([], backend="inproc")
    yield context
    for node in list(context.nodes):
        node.destroy_node()
    ros.shutdown(context)


def _node(context, sim_time: bool):
    args = ["--ros-args", "-p", f"use_sim_time:={'true' if sim_time else 'false'}"]
    return ros.Node("watched", context=context, use_global_arguments=False, cli_args=args)


def test_off_in_lockstep_by_default(inproc):
    node = _node(inproc, sim_time=True)
    watchdog = WallWatchdog(node, lambda reason: None, 0.01)
    assert not watchdog.enabled and not node.timers  # no timer: lockstep runs stay as they were
    watchdog.watch("wrench", lambda: 0.05)()
    assert watchdog.stale_reason() is None


def test_holds_from_its_own_clock_when_sim_time_stops(inproc):
    """The node's sim-time step stops with /clock; the watchdog's timer still holds."""
    node = _node(inproc, sim_time=True)
    holds, steps = [], []
    diagnostics = NodeDiagnostics(node, {"step": 100.0})
    watchdog = WallWatchdog(node, holds.append, 0.01, diagnostics, enabled=True)
    node.create_timer(0.01, lambda: (steps.append(1), watchdog.step_ran()))
    arrived = watchdog.watch("wrench", lambda: 0.08)
    clock_pub = node.create_publisher(ros.ClockMsg, "/clock", 10)
    feeder = ros.Node("feeder", context=inproc, use_global_arguments=False)
    started_ns = inproc.wall_time_ns()

    def feed() -> None:  # sim time and the stream, until 0.5 s of wall time
        if inproc.wall_time_ns() - started_ns < 500_000_000:
            now = inproc.wall_time_ns()
            clock_pub.publish(ros.ClockMsg(clock=ros.Time(nanoseconds=now).to_msg()))
            arrived()
    feeder.create_timer(0.001, feed)
    inproc.spin(timeout_s=0.45)
    assert steps and not holds and watchdog.stale_reason() is None
    inproc.spin(timeout_s=0.5)  # the stream and sim time stopped at 0.5 s
    assert watchdog.hold_reason == "wrench silent over 80 ms (wall clock)"
    onset_after_ms = (watchdog.hold_since_ns - started_ns) * 1e-6 - 499.0  # the last sample
    assert 80.0 < onset_after_ms <= 91.0  # the timeout plus at most one poll
    assert len(steps) <= 51  # the sim-time step stopped with /clock ...
    assert 30 <= len(holds) <= 42  # ... and the hold went on at the step's rate, from the watchdog
    assert diagnostics.values["hold since [ns]"] == watchdog.hold_since_ns


def test_a_slow_but_running_sim_clock_is_left_to_the_sim_time_checks(inproc):
    """A loaded machine: the stream's wall gaps exceed the timeout, sim time still advances."""
    node = _node(inproc, sim_time=True)
    holds = []
    watchdog = WallWatchdog(node, holds.append, 0.01, enabled=True)
    arrived = watchdog.watch("wrench", lambda: 0.08)
    clock_pub = node.create_publisher(ros.ClockMsg, "/clock", 10)
    feeder = ros.Node("feeder", context=inproc, use_global_arguments=False)
    sim = {"ns": 0}

    def slow_feed() -> None:  # every 120 ms of wall time: 36 ms of sim time and a sample
        sim["ns"] += 36_000_000
        clock_pub.publish(ros.ClockMsg(clock=ros.Time(nanoseconds=sim["ns"]).to_msg()))
        arrived()
    feeder.create_timer(0.12, slow_feed)
    inproc.spin(timeout_s=2.0)
    assert watchdog.holds == 0 and not holds


def test_a_process_that_did_not_run_judges_nothing_until_its_backlog_is_taken(inproc):
    """Descheduled 130 ms: the step fired by the backlog's first /clock must not hold."""
    node = _node(inproc, sim_time=True)
    holds = []
    watchdog = WallWatchdog(node, holds.append, 0.01, enabled=True)
    wall, sim = {"ns": 0}, {"ns": 0}
    watchdog.now_ns = lambda: wall["ns"]
    watchdog._node_clock_ns = lambda: sim["ns"]
    arrived = watchdog.watch("estimate", lambda: 0.08)
    arrived()
    for t_ms in (10, 20):  # running: the timer on time
        wall["ns"] = sim["ns"] = t_ms * 1_000_000
        arrived()
        watchdog.check()
    wall["ns"], sim["ns"] = 150_000_000, 21_000_000  # woke: one /clock of the backlog so far
    assert watchdog.stale_reason() is None  # the step, mid-backlog
    watchdog.check()  # the watchdog's own late tick: skipped
    assert watchdog.holds == 0 and watchdog.starved_checks == 1
    sim["ns"] = 150_000_000  # the backlog taken: the samples and /clock are there
    arrived()
    wall["ns"] += 10_000_000
    watchdog.check()
    assert watchdog.holds == 0 and not holds
    # the source dies: the checks on time, nothing arrives, sim time stands still
    for _ in range(9):
        wall["ns"] += 10_000_000
        watchdog.check()
    assert watchdog.hold_reason == "estimate silent over 80 ms (wall clock)" and holds
