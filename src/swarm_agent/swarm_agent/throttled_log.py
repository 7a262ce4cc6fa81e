"""Throttled log lines that cost nothing while they are throttled.

rclpy's logger (7.1.6) finds its caller on every call, throttled or not, through ``inspect`` (it reads the
caller's source and resolves its path): 1.55 ms a call measured here, against 1.5 us for a disabled level. A
warning throttled to one line in 2 s so still cost 1.5 ms for every message it was about: every malformed or
forged message, every overloaded step's braking line (21 % of the simulator's CPU in a 50-agent real-time run
that fell behind, feeding its own delay). ``ThrottledLog`` decides first, on the monotonic clock, per key, and
calls the logger only when a line is due.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


class ThrottledLog:
    """At most one line per ``key`` every ``period_s`` seconds through ``logger`` (an rclpy logger)."""

    def __init__(self, logger: Any, period_s: float, clock: Callable[[], float] = time.monotonic):
        self._logger, self.period_s, self._clock = logger, period_s, clock
        self._last: dict[str, float] = {}  # key -> when its last line went out

    def _due(self, key: str) -> bool:
        now = self._clock()
        if now - self._last.get(key, -float("inf")) < self.period_s:
            return False
        self._last[key] = now
        return True

    def info(self, key: str, line: str) -> None:
        if self._due(key):
            self._logger.info(line)

    def warning(self, key: str, line: str) -> None:
        if self._due(key):
            self._logger.warning(line)

    def error(self, key: str, line: str) -> None:
        if self._due(key):
            self._logger.error(line)
