"""The real-time schedule (swarm_agent.schedules.RealtimeSchedule) when a driver leaves out a sensor the mission
needs: the agent takes no step and holds, and says what it waits for instead of going silent."""

from __future__ import annotations

from typing import Any

import numpy as np

from swarm_agent.model_messages import OdometryReading
from swarm_agent.schedules import WAITING_WARNED_AFTER, RealtimeSchedule, Sensed

PERIOD_NS = 50_000_000


class Lines:
    """The node's logger as the schedule uses it: what it said, per level."""

    def __init__(self) -> None:
        self.said: dict[str, list[str]] = {"info": [], "warning": [], "error": []}

    def __getattr__(self, level: str) -> Any:
        return self.said[level].append


def schedule(logger: Lines, acted: list[tuple[int, Sensed]], now: list[int], *, nearby: bool, wind: bool) -> RealtimeSchedule:
    return RealtimeSchedule(
        PERIOD_NS,
        (),
        nearby,
        lambda stamp, step, odom, psi: stamp,  # type: ignore[arg-type,return-value]  # the own state: its stamp
        lambda stamp, t, own, fresh, odom, sensed: acted.append((stamp, sensed)),
        senses_wind=wind,
        max_age_ns=500_000_000,
        receive_delay_ns=0,
        fallback="average",
        now=lambda: now[0],
        logger=logger,
    )


def measure(s: RealtimeSchedule, stamp: int) -> None:
    s.odometry(stamp, OdometryReading(np.zeros(2), np.zeros(2), 0.0, None))
    s.concentration(stamp, 1.0)


def test_a_missing_proximity_sensor_holds_the_agent_and_is_said() -> None:
    """A mission whose agents read nearby_agents (an own search with controller.k_a > 0, or unicycles) on a driver
    that publishes only odometry and concentration: no step, and after WAITING_WARNED_AFTER measurements a warning
    naming the topic and why; once the sensor comes, the agent steps with it."""
    logger, now = Lines(), [0]
    acted: list[tuple[int, Sensed]] = []
    s = schedule(logger, acted, now, nearby=True, wind=False)
    for k in range(WAITING_WARNED_AFTER - 1):
        now[0] = k * PERIOD_NS
        measure(s, now[0])
    assert not acted and not logger.said["warning"]  # the sensor may be a message behind: nothing said yet
    now[0] = (WAITING_WARNED_AFTER - 1) * PERIOD_NS
    measure(s, now[0])
    assert not acted
    (line,) = logger.said["warning"]
    assert f"{WAITING_WARNED_AFTER} measurements in a row wait for the proximity sensor's nearby_agents" in line
    assert "controller.k_a > 0" in line and "no step without it" in line
    now[0] += PERIOD_NS
    s.nearby(now[0], np.array([[0.4, 0.0]]))
    measure(s, now[0])
    assert [stamp for stamp, _ in acted] == [now[0]]
    assert np.array_equal(acted[0][1].nearby, [[0.4, 0.0]])


def test_a_missing_anemometer_holds_the_agent_and_is_said() -> None:
    logger, now = Lines(), [0]
    acted: list[tuple[int, Sensed]] = []
    s = schedule(logger, acted, now, nearby=False, wind=True)
    for k in range(WAITING_WARNED_AFTER):
        now[0] = k * PERIOD_NS
        measure(s, now[0])
    assert not acted
    (line,) = logger.said["warning"]
    assert "wait for a wind no older than the max age (the mission steers by the wind)" in line
    s.wind(now[0], np.array([1.0, 0.0]))
    now[0] += PERIOD_NS
    measure(s, now[0])
    assert len(acted) == 1 and not logger.said["error"]
