"""The agent's rule for a non-finite measurement (docs/topics.md, "Bad data")."""

from __future__ import annotations

from typing import Any, Generic, TypeVar

from swarm_agent.throttled_log import ThrottledLog

T = TypeVar("T")


class HoldLastValid(Generic[T]):
    """The rule for a non-finite measurement (docs/topics.md): hold the last valid one; before any, skip the step."""

    def __init__(self, what: str, logger: Any):
        self.what, self.log = what, ThrottledLog(logger, 2.0)
        self.last: T | None = None

    def hold(self, reading: T, finite: bool) -> T | None:
        """The reading to use (this one, or the last valid one), or None to skip the step."""
        if finite:
            self.last = reading
        elif self.last is None:
            self.log.warning("skipped", f"non-finite {self.what} before any valid one: step skipped")
        else:
            self.log.warning("held", f"non-finite {self.what}: holding the last valid one")
        return self.last
