"""Reporting an overloaded run: field_server.realtime_pace (a real-time run that falls behind the wall clock for a
while is said to be, though its overall factor stays high) and swarm_agent.throttled_log (its lines cost nothing
while throttled)."""

from __future__ import annotations

import pytest

from field_server.realtime_pace import Pace
from swarm_agent.throttled_log import ThrottledLog


def test_a_stretch_below_the_wall_clock_is_behind_for_as_long_as_it_lasts() -> None:
    pace = Pace(window_s=5.0, behind_factor=0.9)
    sim, factors = 0.0, []
    for k in range(1, 61):  # 30 s of progress reports every 0.5 s: full pace, 10 s at 0.6, full pace again
        sim += 0.5 * (0.6 if 10 <= k * 0.5 < 20 else 1.0)
        factors.append(pace.sample(k * 0.5, sim))
    assert factors[:10] == [None] * 10 and factors[10] == pytest.approx(1.0)  # a full window first
    assert pace.lowest == pytest.approx(0.6) and not pace.behind  # caught up by the end
    # behind while the 5-s window holds more than 1.25 s of the slow stretch (1 - 0.4 x 1.25 / 5 = 0.9): from 11.25 s
    # to 23.75 s, 12.5 s
    assert pace.behind_s == pytest.approx(12.5, abs=0.5), pace.behind_s
    overall = sim / 30.0
    assert overall > 0.85  # what the overall factor alone would have said


def test_a_throttled_log_line_goes_out_once_a_period_per_key_and_costs_nothing_meanwhile() -> None:
    """swarm_agent.throttled_log: rclpy's logger inspects its caller on every call, throttled or not (1.5 ms
    here); ThrottledLog decides first, per key."""
    lines: list[str] = []

    class Logger:  # what of an rclpy logger it calls
        def warning(self, line: str) -> None:
            lines.append(line)

    now = [0.0]
    log = ThrottledLog(Logger(), 2.0, clock=lambda: now[0])
    for k in range(100):  # 100 bad messages over 5 s, two reasons
        now[0] = 0.05 * k
        log.warning("a", f"a {k}")
        log.warning("b", f"b {k}")
    assert lines == ["a 0", "b 0", "a 40", "b 40", "a 80", "b 80"]
