"""When an agent node shares and acts: the lockstep schedule and the real-time schedule.

The node converts messages and hands each measurement and each neighbour's state to its schedule, which
keeps its own bookkeeping and calls back ``share`` (the own state of a step, published) and ``act`` (the
step's command, published) when a step is complete. No rclpy calls here: time comes from the ``now`` callable
the node passes (its clock, [ns]), logging through the node's logger.

Lockstep: step k starts when its own odom and concentration stamped t_k arrive (and, for models with a
proximity sensor, the nearby agents; for a plume search, the wind); it shares its state, waits for every
neighbour's state of step k, then acts, stamped t_k. Real time, event-driven: the agent acts as soon as
its own measurement is in (no timer), with the newest neighbour states; measurements and neighbour states
older than the max age are left out (docs/robots.md).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from swarm_agent.core.agent import SharedState
from swarm_agent.core.scenario import FIELD_DIMENSION
from swarm_agent.model_messages import OdometryReading  # a plain record of the odometry's numbers
from swarm_agent.throttled_log import ThrottledLog

MISSION_START = "/mission_start"  # topics.MISSION_START, for the log lines
LOCKSTEP_STAMP_WINDOW = 2  # lockstep: a neighbour's state is for the step being acted on (or the next)
NO_NEARBY = np.zeros((0, FIELD_DIMENSION))
WAITING_WARNED_AFTER = 10  # real time: measurements held up for want of another own sensor before it is said
WAITED_FOR = {  # what a real-time measurement may wait for besides odometry and concentration, and why
    "nearby_agents": "the proximity sensor's nearby_agents within half a period of the odometry (unicycles, and own "
    "searches with controller.k_a > 0)",
    "wind": "a wind no older than the max age (the mission steers by the wind)",
}

# share(stamp [ns], step k, odometry, concentration) -> the own state of the step (the node publishes it)
Share = Callable[[int, int, OdometryReading, float], SharedState]


@dataclass(frozen=True)
class Sensed:
    """A step's own sensors beside odometry and concentration."""

    nearby: np.ndarray  # (m, 2) offsets r_i - r_j the proximity sensor sees; NO_NEARBY without one
    wind: np.ndarray | None  # (2,) the anemometer [m/s] (a plume search's); None without one


# act(stamp [ns], mission time [s], own state, neighbours' states, odometry, the other own sensors)
Act = Callable[[int, float, SharedState, list[SharedState], OdometryReading, Sensed], None]


class Schedule(Protocol):
    stops_on_intrusion: bool  # lockstep: a second publisher ends the run; real time: it is reported

    def odometry(self, stamp: int, reading: OdometryReading) -> None: ...
    def concentration(self, stamp: int, value: float) -> None: ...
    def nearby(self, stamp: int, offsets: np.ndarray) -> None: ...
    def wind(self, stamp: int, velocity: np.ndarray) -> None: ...
    def neighbour_state(self, stamp: int, state: SharedState) -> None: ...
    def stamp_problem(self, stamp: int) -> str | None: ...


class LockstepSchedule:
    """Step k: own measurements of t_k -> share -> every neighbour's state of step k -> act."""

    stops_on_intrusion = True

    def __init__(
        self, period_ns: int, neighbour_ids: tuple[int, ...], senses_nearby: bool, share: Share, act: Act, *, senses_wind: bool
    ):
        self.period_ns, self.neighbour_ids, self.senses_nearby = period_ns, neighbour_ids, senses_nearby
        self.senses_wind = senses_wind
        self._share, self._act = share, act
        self._last_acted = -period_ns  # stamp of the last step acted on
        # Keyed by stamp [ns]
        self._odom: dict[int, OdometryReading] = {}
        self._concentration: dict[int, float] = {}
        self._nearby: dict[int, np.ndarray] = {}
        self._wind: dict[int, np.ndarray] = {}
        self._own: dict[int, SharedState] = {}
        self._neighbours: dict[int, dict[int, SharedState]] = {}

    def odometry(self, stamp: int, reading: OdometryReading) -> None:
        self._odom[stamp] = reading
        self._start(stamp)

    def concentration(self, stamp: int, value: float) -> None:
        self._concentration[stamp] = value
        self._start(stamp)

    def nearby(self, stamp: int, offsets: np.ndarray) -> None:
        self._nearby[stamp] = offsets
        self._start(stamp)

    def wind(self, stamp: int, velocity: np.ndarray) -> None:
        self._wind[stamp] = velocity
        self._start(stamp)

    def neighbour_state(self, stamp: int, state: SharedState) -> None:
        self._neighbours.setdefault(stamp, {})[state.agent_id] = state
        self._try_act(stamp)

    def stamp_problem(self, stamp: int) -> str | None:
        if stamp % self.period_ns or not 0 < stamp - self._last_acted <= LOCKSTEP_STAMP_WINDOW * self.period_ns:
            return "a stamp that is no step being acted on"
        return None

    def _start(self, stamp: int) -> None:
        """Share the own state of a step once all its measurements are in."""
        if stamp not in self._odom or stamp not in self._concentration or stamp in self._own:
            return
        if (self.senses_nearby and stamp not in self._nearby) or (self.senses_wind and stamp not in self._wind):
            return
        self._own[stamp] = self._share(stamp, stamp // self.period_ns, self._odom[stamp], self._concentration[stamp])
        self._try_act(stamp)

    def _try_act(self, stamp: int) -> None:
        own, states = self._own.get(stamp), self._neighbours.get(stamp, {})
        if own is None or len(states) < len(self.neighbour_ids):
            return
        neighbours = [states[j] for j in self.neighbour_ids]
        sensed = Sensed(self._nearby.get(stamp, NO_NEARBY), self._wind.get(stamp))
        self._act(stamp, stamp / 1e9, own, neighbours, self._odom[stamp], sensed)
        self._last_acted = stamp
        for book in (self._odom, self._concentration, self._nearby, self._wind, self._own, self._neighbours):
            for old in [s for s in book if s <= stamp]:
                del book[old]


class RealtimeSchedule:
    """Act once per own measurement, with the newest neighbour states younger than the max age."""

    stops_on_intrusion = False

    def __init__(
        self,
        period_ns: int,
        neighbour_ids: tuple[int, ...],
        senses_nearby: bool,
        share: Share,
        act: Act,
        *,
        senses_wind: bool,
        max_age_ns: int,
        receive_delay_ns: int,
        fallback: str,
        now: Callable[[], int],
        logger: Any,
    ):
        self.period_ns, self.neighbour_ids, self.senses_nearby = period_ns, neighbour_ids, senses_nearby
        self.senses_wind = senses_wind
        self._share, self._act = share, act
        self.max_age_ns, self.receive_delay_ns, self.fallback = max_age_ns, receive_delay_ns, fallback
        self._now, self._logger = now, logger
        self._stale_log = ThrottledLog(logger, 2.0)
        self._last_acted = -period_ns
        self.stale_measurements = 0  # own measurements dropped as older than the max age
        self._odom: tuple[int, OdometryReading] | None = None  # the newest of each, with its stamp
        self._concentration: tuple[int, float] | None = None
        self._nearby: tuple[int, np.ndarray] | None = None
        self._wind: tuple[int, np.ndarray] | None = None  # the newest anemometer reading (any rate; max age)
        self._waiting: dict[str, tuple[int, int]] = {}  # sensor -> (the last measurement it held up, how many in a row)
        self._latest_neighbour: dict[int, tuple[int, SharedState]] = {}
        # receive_delay (real time): a neighbour's state is used only this long after it arrived, the delay of a
        # link where the kernel cannot make one (no netem here); held meanwhile as (arrival, stamp, state).
        self._arriving: deque[tuple[int, int, SharedState]] = deque()
        self._lost: set[int] = set()  # neighbours lost and not back yet
        # Mission start [ns]: the swarm's /mission_start, or until one comes (robots started without it) this
        # agent's first measurement.
        self._t0: int | None = None
        self._t0_shared = False

    def mission_start(self, start: int) -> None:
        if self._t0 is not None and not self._t0_shared:
            self._logger.info(f"mission time from {MISSION_START} (shifted by {(self._t0 - start) / 1e9:+.3f} s)")
        elif self._t0 != start:
            self._logger.info(f"mission time from {MISSION_START}")
        self._t0, self._t0_shared = start, True

    def odometry(self, stamp: int, reading: OdometryReading) -> None:
        if self._odom is None or stamp >= self._odom[0]:
            self._odom = (stamp, reading)
        self._step()

    def concentration(self, stamp: int, value: float) -> None:
        if self._concentration is None or stamp >= self._concentration[0]:
            self._concentration = (stamp, value)
        self._step()

    def nearby(self, stamp: int, offsets: np.ndarray) -> None:
        if self._nearby is None or stamp >= self._nearby[0]:
            self._nearby = (stamp, offsets)
        self._step()

    def wind(self, stamp: int, velocity: np.ndarray) -> None:
        if self._wind is None or stamp >= self._wind[0]:
            self._wind = (stamp, velocity)

    def neighbour_state(self, stamp: int, state: SharedState) -> None:
        if self.receive_delay_ns:
            self._arriving.append((self._now(), stamp, state))
        else:
            self._latest_neighbour[state.agent_id] = (stamp, state)

    def stamp_problem(self, stamp: int) -> str | None:
        return "a stamp in the future" if stamp - self._now() > self.max_age_ns else None

    def _step(self) -> None:
        """The odometry and concentration (and, for models with a proximity sensor, the nearby agents) count as
        one measurement when their stamps are within half a period; the step is stamped with the odometry's. A
        plume search takes the newest wind no older than the max age (an anemometer has a rate of its own).
        Measurements older than the max age (queued while the agent was paused, say) are dropped, never acted on."""
        if self._odom is None or self._concentration is None:
            return
        (stamp, odom), (psi_stamp, psi) = self._odom, self._concentration
        window = self.period_ns // 2
        if abs(stamp - psi_stamp) > window or max(stamp, psi_stamp) <= self._last_acted:
            return
        if self.senses_nearby and (self._nearby is None or abs(self._nearby[0] - stamp) > window):
            self._waits_for("nearby_agents", stamp)
            return
        if self.senses_wind and (self._wind is None or abs(self._wind[0] - stamp) > self.max_age_ns):
            self._waits_for("wind", stamp)
            return
        self._waiting.clear()
        wind = self._wind[1] if self._wind is not None else None
        nearby = self._nearby[1] if self._nearby is not None else NO_NEARBY
        self._last_acted = max(stamp, psi_stamp)
        self._nearby = None
        now = self._now()
        if now - stamp > self.max_age_ns:
            self.stale_measurements += 1
            line = f"dropped {self.stale_measurements} measurement(s) older than {self.max_age_ns / 1e9:g} s so far"
            self._stale_log.warning("stale", line)
            return
        if self._t0 is None:
            self._t0 = stamp
            self._logger.warning(
                f"no {MISSION_START} yet: mission time starts at this agent's first measurement (docs/robots.md)"
            )
        step = max(0, (stamp - self._t0) // self.period_ns)  # a clock offset between hosts may put it before t = 0
        own = self._share(stamp, step, odom, psi)
        while self._arriving and now - self._arriving[0][0] >= self.receive_delay_ns:
            _, delivered, state = self._arriving.popleft()
            self._latest_neighbour[state.agent_id] = (delivered, state)
        fresh = [s for j, (t, s) in self._latest_neighbour.items() if now - t <= self.max_age_ns and j in self.neighbour_ids]
        fresh.sort(key=lambda s: s.agent_id)
        self._report_neighbours({s.agent_id for s in fresh})
        self._act(stamp, (stamp - self._t0) / 1e9, own, fresh, odom, Sensed(nearby, wind))

    def _waits_for(self, sensor: str, stamp: int) -> None:
        """A measurement (odometry stamped ``stamp`` and its concentration) held up for want of ``sensor``: no step
        is taken without it, so no command goes out. Said (every 2 s) once WAITING_WARNED_AFTER measurements in a
        row have waited: a driver that does not publish the sensor would otherwise leave the agent silent."""
        last, count = self._waiting.get(sensor, (None, 0))
        if stamp != last:
            self._waiting[sensor] = (stamp, count := count + 1)
        if count >= WAITING_WARNED_AFTER:
            self._stale_log.warning(
                sensor, f"{count} measurements in a row wait for {WAITED_FOR[sensor]}: no step without it (docs/robots.md)"
            )

    def _report_neighbours(self, usable: set[int]) -> None:
        """Say when neighbours are lost (heard from, but their newest state is older than the max age: silent, or
        late by a link's delay or a clock offset) or come back, and what the agent does with fewer (docs/robots.md,
        "When robots fail")."""
        lost, back = set(self._latest_neighbour) - usable - self._lost, usable & self._lost
        if not lost and not back:
            return
        self._lost = (self._lost | lost) - back
        events = []
        if lost:
            events.append(f"neighbour(s) {sorted(lost)} lost (no state newer than {self.max_age_ns / 1e9:g} s)")
        if back:
            events.append(f"neighbour(s) {sorted(back)} back")
        if not usable:
            what = (
                "no usable neighbour left, cut off from the swarm; without a formation term or a gradient estimate "
                "the agent comes to rest and holds until a neighbour is back"
            )
        elif len(usable) < FIELD_DIMENSION:
            what = (
                f"{len(usable)} usable neighbour(s) {sorted(usable)}, fewer than the {FIELD_DIMENSION} the gradient "
                f"estimate needs; gradient by the fallback {self.fallback!r} (estimator.fallback), "
                "formation with the ones left"
            )
        else:
            what = f"acting with {sorted(usable)}"
        line = f"{', '.join(events)}: {what}"
        if lost or len(usable) < FIELD_DIMENSION:  # (rclpy wants one severity per call site)
            self._logger.warning(line)
        else:
            self._logger.info(line)
