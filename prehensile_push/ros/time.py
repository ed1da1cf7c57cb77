"""rclpy-shaped Time, Duration and Clock.

A node's clock is ROS time: the backend's wall clock, or, with ``use_sim_time``, the last value
received on ``/clock``. Timers created with ``Node.create_timer`` run on that clock.
"""
from dataclasses import dataclass
from typing import Callable

from . import messages as msg

NS_PER_S = 1_000_000_000


@dataclass(frozen=True, order=True)
class Duration:
    nanoseconds: int = 0

    @classmethod
    def from_seconds(cls, seconds: float) -> "Duration":
        return cls(int(round(seconds * NS_PER_S)))

    def to_msg(self) -> msg.Duration:
        sec, nanosec = divmod(self.nanoseconds, NS_PER_S)
        return msg.Duration(sec=sec, nanosec=nanosec)


class Time:
    """A point in time on one clock, in integer nanoseconds (like rclpy.time.Time)."""

    __slots__ = ("nanoseconds",)

    def __init__(self, *, seconds: float = 0, nanoseconds: int = 0) -> None:
        self.nanoseconds = int(round(seconds * NS_PER_S)) + int(nanoseconds)

    @classmethod
    def from_msg(cls, stamp: msg.Time) -> "Time":
        return cls(nanoseconds=stamp.sec * NS_PER_S + stamp.nanosec)

    def to_msg(self) -> msg.Time:
        sec, nanosec = divmod(self.nanoseconds, NS_PER_S)
        return msg.Time(sec=sec, nanosec=nanosec)

    def seconds_nanoseconds(self) -> tuple[int, int]:
        return divmod(self.nanoseconds, NS_PER_S)

    def __sub__(self, other: "Time") -> Duration:
        return Duration(self.nanoseconds - other.nanoseconds)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Time) and other.nanoseconds == self.nanoseconds

    def __lt__(self, other: "Time") -> bool:
        return self.nanoseconds < other.nanoseconds

    def __repr__(self) -> str:
        return f"Time(nanoseconds={self.nanoseconds})"


class Clock:
    """ROS time for one node: wall time from the backend, or sim time once ``/clock`` is used."""

    def __init__(self, wall_time_ns: Callable[[], int]) -> None:
        self._wall_time_ns = wall_time_ns
        self._sim_time_ns: int | None = None
        self.ros_time_is_active = False

    def use_sim_time(self, active: bool) -> None:
        # rclpy: with sim time on and no /clock yet, now() is 0.
        self.ros_time_is_active = active
        if active and self._sim_time_ns is None:
            self._sim_time_ns = 0

    def set_sim_time(self, nanoseconds: int) -> None:
        self._sim_time_ns = nanoseconds

    def now_ns(self) -> int:
        if self.ros_time_is_active:
            return self._sim_time_ns or 0
        return self._wall_time_ns()

    def now(self) -> Time:
        return Time(nanoseconds=self.now_ns())
