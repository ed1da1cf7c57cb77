"""rclpy's logger for our two backends: Python logging on the node's clock, and /rosout."""
import logging
import sys
from typing import Any, Callable

from .time import Clock


class Logger:
    """rclpy's logger surface.

    debug/info/warning/error/fatal, with ``throttle_duration_sec`` and ``once``.
    """

    def __init__(self, name: str, clock: Clock) -> None:
        self.name = name
        self._log = logging.getLogger(name)
        self._clock = clock
        self._last_emit: dict[tuple, float] = {}
        self._once: set = set()
        self.sink: Callable | None = None  # the node's /rosout publisher

    def get_child(self, suffix: str) -> "Logger":
        child = Logger(f"{self.name}.{suffix}", self._clock)
        child.sink = self.sink
        return child

    def _emit(self, level: int, message: str, throttle_duration_sec: float = 0.0,
              once: bool = False, skip_first: bool = False, **_: Any) -> bool:
        key = (level, sys._getframe(2).f_code.co_filename, sys._getframe(2).f_lineno)
        if once:
            if key in self._once:
                return False
            self._once.add(key)
        if throttle_duration_sec:
            now = self._clock.now_ns() * 1e-9
            last = self._last_emit.get(key)
            if last is None and skip_first:
                self._last_emit[key] = now
                return False
            if last is not None and now - last < throttle_duration_sec:
                return False
            self._last_emit[key] = now
        sec, nsec = divmod(self._clock.now_ns(), 1_000_000_000)
        self._log.log(level, "[%d.%09d] [%s]: %s", sec, nsec, self.name, message)
        if self.sink is not None:
            frame = sys._getframe(2)
            self.sink(level, self.name, message, frame.f_code.co_filename, frame.f_code.co_name,
                      frame.f_lineno)
        return True

    def debug(self, message: str, **kw: Any) -> bool:
        return self._emit(logging.DEBUG, message, **kw)

    def info(self, message: str, **kw: Any) -> bool:
        return self._emit(logging.INFO, message, **kw)

    def warning(self, message: str, **kw: Any) -> bool:
        return self._emit(logging.WARNING, message, **kw)

    warn = warning

    def error(self, message: str, **kw: Any) -> bool:
        return self._emit(logging.ERROR, message, **kw)

    def fatal(self, message: str, **kw: Any) -> bool:
        return self._emit(logging.CRITICAL, message, **kw)
