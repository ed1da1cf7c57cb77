"""A wall-clock watchdog beside a node's sim-time staleness checks.

The controllers judge their inputs' age on the node's clock, which is sim time when
``use_sim_time`` is on. If the sim bridge (on a robot: the clock source) dies, sim time stops:
no input ever looks stale, and the sim-time timers that would hold stop firing too. A
:class:`WallWatchdog` records when each watched stream last arrived on a clock that keeps
running (rclpy: ``ClockType.STEADY_TIME``; our DDS layer: the system clock) and checks them on a
timer of that clock, so a node goes to its safe hold within ``period_s`` of a stream's own
timeout (the node's ``*_timeout_s`` parameters, read live) whatever sim time does.

It judges a stream silent on the wall clock only while the node's own clock stands still (sim
time advanced less than ``SIM_STALLED_FRACTION`` of the wall time since the stream's last sample):
that is the clock source's death. While sim time runs, the node's sim-time checks hold as they
did; on a machine too loaded to keep up, a live stream's wall-clock gaps are not holds (measured:
at load 20–28 on 2 cores a wall-only watchdog held so often that a pivot never finished in 40 s).
With the node on wall time the two clocks agree and its own checks are the whole story.
Nor does it judge right after its own process has not run (its timer ``STARVED_PERIODS`` late):
then the streams' samples and ``/clock`` may be waiting undelivered in the process's queue, and
a step fired by the first ``/clock`` of that backlog saw every input silent and its clock still
(measured: 51–100 spurious holds a run at load 9, the grasp controller's rate 64 Hz of 50).

Two ways it holds: the node's control step calls :meth:`stale_reason` and holds like on a stale
sim-time input; and when the step itself has stopped (sim time stopped), the watchdog's timer
calls the node's ``hold`` callback at the step's rate. The onset of a hold is published on
``/diagnostics`` at once (``hold since [ns]`` on the watchdog's clock, and the reason), also for
the holds the sim-time checks decide (``note_hold``): ``prehensile-push faults`` measures the
time from a kill to the hold from it.

In the lockstep backend (inproc) wall time is the executor's virtual time, and sim time stops
only when the whole simulated world does: the watchdog is off there (``enabled=None``), so
lockstep runs stay exactly as deterministic as before.
"""
import time
from typing import Callable

import prehensile_push.ros as ros
from prehensile_push.ros.convert import clock_ns_function
from prehensile_push.ros.declare import Param

#: Poll period of the watchdog [s]: the hold comes at most this long after a timeout.
DEFAULT_PERIOD_S = 0.01
#: /diagnostics key of a hold's onset on the node's own clock (sim time in simulation) [ns]
HOLD_SINCE_NODE_CLOCK = "hold since, node clock [ns]"
#: The node's clock "stands still" when it advanced less than this share of the wall time since
#: a stream's last sample. A dead clock source leaves it at most one /clock tick (1 ms: the
#: bridge publishes a step's data, then its /clock) past that sample: at the 80 ms timeout 2.5 %
#: allows 2 ms. 0.1 took a live run at 0.05× real time (real rclpy at load 16 here) for a dead
#: one and held it every period, so that the task never got past its estimation; 0.025 leaves
#: runs down to 0.025× real time to the sim-time checks.
SIM_STALLED_FRACTION = 0.025
#: A check this many poll periods after the previous one finds a process that was not running
#: (descheduled on a loaded machine): its inputs may be waiting undelivered in its queue, so it
#: judges nothing until the executor has taken them (the next, timely check).
STARVED_PERIODS = 3.0

#: The wall-clock timeout of the fast streams (1 kHz wrench, 100 Hz estimate), declared by each
#: node that has a watchdog: 80 ms + the 10 ms poll keeps the hold within 100 ms of the
#: stream's end. Separate from the sim-time timeouts, which a slow (loaded) run stretches.
WATCHDOG_PARAM = Param(
    "watchdog_timeout_s", 0.08, "hold when a 1 kHz / 100 Hz input has been silent this long on "
    "the wall clock, whatever sim time does (nodes/watchdog.py) [s]", 0.01, 5.0)


def wall_clock(node) -> "ros.Clock":
    """Return a clock that runs whatever sim time does (rclpy: steady; ours: the context's)."""
    if ros.BACKEND == "rclpy":
        from rclpy.clock import Clock, ClockType
        return Clock(clock_type=ClockType.STEADY_TIME)
    return ros.Clock(node.context.wall_time_ns)


def wall_time_ns_function(node) -> Callable[[], int]:
    """Return a plain function reading :func:`wall_clock`'s time [ns] (no Time object).

    The arrival stamp runs at 1 kHz in four nodes: rclpy's STEADY_TIME is CLOCK_MONOTONIC
    (rcutils_steady_time_now), ours the context's system clock.
    """
    if ros.BACKEND == "rclpy":
        return time.monotonic_ns
    return node.context.wall_time_ns


def _lockstep(node) -> bool:
    return bool(getattr(getattr(node, "context", None), "lockstep", False))


class WallWatchdog:
    """Wall-clock ages of a node's input streams, and a hold driven by a wall-clock timer.

    ``hold(reason)``: the node's safe-hold action (publish the held command); called from the
    watchdog's timer only while the node's own step (``step_ran``) has not run for two of its
    periods. ``step_period_s``: the node's control period [s].
    """

    def __init__(self, node, hold: Callable[[str], None], step_period_s: float,
                 diagnostics=None, period_s: float = DEFAULT_PERIOD_S,
                 enabled: bool | None = None) -> None:
        self.node = node
        self.hold = hold
        self.step_period_s = step_period_s
        self.period_s = period_s
        self._last_check_ns: int | None = None
        self.starved_checks = 0  # checks skipped because the process had not been running
        self.diagnostics = diagnostics
        self.enabled = (not _lockstep(node)) if enabled is None else enabled
        self.clock = wall_clock(node)
        self.now_ns = wall_time_ns_function(node) if self.enabled else self._clock_now_ns
        self._node_clock_ns = clock_ns_function(node.get_clock())
        self._timeouts: dict[str, Callable[[], float]] = {}
        self._last_ns: dict[str, int] = {}
        self._last_clock_ns: dict[str, int] = {}  # the node's clock at the same arrivals
        self._step_ns: int | None = None
        self._last_hold_ns: int | None = None
        self.hold_reason: str | None = None
        self.hold_since_ns: int | None = None
        self._held_since_ns: int | None = None  # the node's hold (any cause), for note_hold
        self.holds = 0
        self._logged_ns: int | None = None  # the last hold line's time (watchdog clock)
        if self.enabled:
            node.create_timer(period_s, self.check, clock=self.clock)

    def _clock_now_ns(self) -> int:
        return self.clock.now().nanoseconds

    def watch(self, name: str, timeout_s: Callable[[], float],
              callback: Callable | None = None) -> Callable:
        """Watch stream ``name`` (stale after ``timeout_s()`` s); return its subscription callback.

        The returned callable stamps the arrival and then calls ``callback`` (if given). A
        stream that never arrived is not stale here: the node's own checks cover "missing".
        """
        self._timeouts[name] = timeout_s

        def arrived(message=None) -> None:
            self._last_ns[name] = self.now_ns()
            self._last_clock_ns[name] = self._node_clock_ns()
            if callback is not None:
                callback(message)
        return arrived

    def note_hold(self, reason: str) -> None:
        """Report the onset of a safe hold, whatever judged it (the sim-time checks too).

        ``hold since [ns]`` (this watchdog's clock: wall time over our DDS layer) goes on
        /diagnostics at once; ``prehensile-push faults`` measures a kill's time to hold from it.
        """
        if not self.enabled or self._held_since_ns is not None or self.diagnostics is None:
            return  # lockstep: nothing extra on /diagnostics, runs stay as they were
        self._held_since_ns = self.now_ns()
        self.diagnostics.values["hold since [ns]"] = self._held_since_ns
        # the same onset on the node's clock (sim time in simulation): what the simulated rod
        # lives in, when the simulation runs slower than the wall clock
        self.diagnostics.values[HOLD_SINCE_NODE_CLOCK] = self._node_clock_ns()
        self.diagnostics.values["hold reason"] = reason
        self.diagnostics.publish()  # the onset now, not up to a second later

    def note_released(self) -> None:
        """Note that the node runs normally again (the next hold is a new onset)."""
        self._held_since_ns = None
        if self.diagnostics is not None:
            self.diagnostics.values.pop("hold since [ns]", None)
            self.diagnostics.values.pop(HOLD_SINCE_NODE_CLOCK, None)
            self.diagnostics.values.pop("hold reason", None)

    def step_ran(self) -> None:
        """Call from the node's control step: while it runs, it does the holding itself."""
        self._step_ns = self.now_ns()

    def stale_reason(self) -> str | None:
        """Return why an input is silent while the node's clock stands still (None: fresh, off)."""
        if not self.enabled:
            return None
        now = self.now_ns()
        if self._starved(now):
            return None  # called mid-batch after a stall: the samples may be right behind
        clock_now = self._node_clock_ns()
        for name, timeout_s in self._timeouts.items():
            last = self._last_ns.get(name)
            if last is None or (now - last) * 1e-9 <= timeout_s():
                continue
            if clock_now - self._last_clock_ns[name] < SIM_STALLED_FRACTION * (now - last):
                return f"{name} silent over {timeout_s() * 1e3:.0f} ms (wall clock)"
        return None

    def _starved(self, now_ns: int) -> bool:
        """Return whether this watchdog's timer has not run for STARVED_PERIODS (it slept)."""
        return self._last_check_ns is not None \
            and (now_ns - self._last_check_ns) * 1e-9 > STARVED_PERIODS * self.period_s

    def check(self) -> None:
        """Note a hold's onset; hold when the node's step has stopped (the watchdog's timer)."""
        now = self.now_ns()
        starved = self._starved(now)
        self._last_check_ns = now
        if starved and self.hold_reason is None:
            self.starved_checks += 1
            return
        reason = self.stale_reason()
        if reason is None:
            if self.hold_reason is not None:
                self.hold_reason = self.hold_since_ns = None
                if self.diagnostics is not None:
                    self.diagnostics.values.pop("watchdog hold", None)
            return
        if self.hold_reason is None:
            self.hold_reason, self.hold_since_ns = reason, now
            self.holds += 1
            # once a second at most: under load a stream flickers around its timeout and the
            # hold begins and ends every poll (seen: a line every 10 ms); the count says how often
            if self._logged_ns is None or (now - self._logged_ns) * 1e-9 >= 1.0:
                self._logged_ns = now
                self.node.get_logger().warning(f"watchdog: {reason}: safe hold "
                                               f"({self.holds} holds so far)")
            if self.diagnostics is not None:
                self.diagnostics.values["watchdog hold"] = reason
                self.diagnostics.values["watchdog holds"] = self.holds
            self.note_hold(reason)
        step_stopped = self._step_ns is None \
            or (now - self._step_ns) * 1e-9 > 2.0 * self.step_period_s
        due = self._last_hold_ns is None \
            or (now - self._last_hold_ns) * 1e-9 >= 0.999 * self.step_period_s
        if step_stopped and due:
            self._last_hold_ns = now
            self.hold(reason)
