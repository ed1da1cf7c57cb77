"""rclpy's Timer for our two backends: periodic on a node's clock, missed periods skipped."""
from typing import Callable

from .time import Clock


class Timer:
    """A periodic timer on a node's clock. Missed periods are skipped, as rcl does."""

    def __init__(self, period_ns: int, callback: Callable[[], None], clock: Clock) -> None:
        if period_ns <= 0:
            raise ValueError(f"timer period must be positive, got {period_ns} ns")
        self.timer_period_ns = period_ns
        self.callback = callback
        self.clock = clock
        self.next_call_ns = clock.now_ns() + period_ns
        self.canceled = False
        self.call_count = 0

    def is_ready(self, now_ns: int | None = None) -> bool:
        now = self.clock.now_ns() if now_ns is None else now_ns
        return not self.canceled and now >= self.next_call_ns

    def call(self) -> None:
        now = self.clock.now_ns()
        self.next_call_ns += self.timer_period_ns
        if now >= self.next_call_ns:  # fell behind by more than a period: skip, don't burst
            missed = (now - self.next_call_ns) // self.timer_period_ns + 1
            self.next_call_ns += missed * self.timer_period_ns
        self.call_count += 1
        self.callback()

    def rearm(self) -> None:
        """After a clock jump backwards (e.g. bag loop), restart from the current time."""
        self.next_call_ns = self.clock.now_ns() + self.timer_period_ns

    def cancel(self) -> None:
        self.canceled = True

    def reset(self) -> None:
        self.canceled = False
        self.rearm()

    def is_canceled(self) -> bool:
        return self.canceled

    def destroy(self) -> None:
        self.cancel()
