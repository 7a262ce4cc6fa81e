"""The agent node: one swarm agent as a ROS 2 node (lockstep or real time).

It subscribes only to its own measurement topics (odom, concentration, and
for unicycles nearby_agents) and to its neighbours' consensus topics; it
publishes its consensus state and its command. Everything it computes comes
from swarm_agent.core.agent.AgentController; this module only converts
messages and keeps the step bookkeeping.

Lockstep: step k starts when its own odom and concentration stamped t_k
arrive; it shares its state, waits for every neighbour's state of step k,
then publishes its command stamped t_k. Real time, event-driven: the agent
acts as soon as its own measurement is in (no timer), with the newest
neighbour states; measurements and neighbour states older than
``max_age_s`` are left out.

Peers are screened: a neighbour's state counts only if it comes on that
neighbour's own topic with its own id, finite, of plausible size and with a
stamp the step can use; anything else is ignored, counted and reported
(throttled). A second publisher on any topic the agent reads stops a
lockstep run (exit 5, the topic and the publishers named) and is reported in
real time (publisher_watch).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter, deque
from functools import partial
from typing import Any, Generic, TypeVar

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from swarm_agent import conversions, exit_codes, model_messages, topics
from swarm_agent.core.agent import AgentConfig, AgentController, SharedState
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.gradient import GradientStatus
from swarm_agent.core.scenario import FIELD_DIMENSION, load_mission
from swarm_agent.core.scenario.checks import check_run_mode
from swarm_agent.model_messages import OdometryReading
from swarm_agent.publisher_watch import PublisherWatch
from swarm_agent.spinning import init_without_signal_handlers, spin_until
from swarm_msgs.msg import Concentration, ConsensusState

T = TypeVar("T")

HANDSHAKE_PERIOD_S = 0.02
PLAUSIBLE_MAGNITUDE = 1e9  # a shared state component beyond this is not a measurement of this world
LOCKSTEP_STAMP_WINDOW = 2  # lockstep: a neighbour's state is for the step being acted on (or the next)


class HoldLastValid(Generic[T]):
    """The rule for a non-finite measurement (docs/topics.md): hold the last valid one; before any, skip the step."""

    def __init__(self, what: str, logger: Any):
        self.what, self.logger = what, logger
        self.last: T | None = None

    def hold(self, reading: T, finite: bool) -> T | None:
        """The reading to use (this one, or the last valid one), or None to skip the step."""
        if finite:
            self.last = reading
        elif self.last is None:
            self.logger.warning(f"non-finite {self.what} before any valid one: step skipped", throttle_duration_sec=2.0)
        else:
            self.logger.warning(f"non-finite {self.what}: holding the last valid one", throttle_duration_sec=2.0)
        return self.last


class AgentNode(Node):
    """Agent ``agent_id`` of the mission in ``mission_file``.

    Everything else (neighbours, offsets, model, gains, mode, filters) comes
    from the mission: a mission file (what a robot carries) or a scenario
    file (its mission; the simulator reads the same file). Command line:
    ``agent_node MISSION_OR_SCENARIO ID [--realtime] [--no-recorder] [--max-age S] [--no-sim-time]``.
    """

    def __init__(
        self,
        mission_file: str,
        agent_id: int,
        expect_recorder: bool = True,
        realtime: bool = False,
        max_age_s: float = 0.5,
        sim_time: bool | None = None,
        receive_delay_s: float = 0.0,
        context: Context | None = None,
    ):
        mission = load_mission(mission_file)  # before the node: the mission names its namespace (robots.namespace)
        config = AgentConfig.from_mission(mission, agent_id)
        super().__init__(
            f"agent_{agent_id}",
            namespace=topics.namespace(mission, agent_id),
            start_parameter_services=False,
            enable_rosout=False,
            # use_sim_time is a ROS parameter (default false, as in ROS; the launcher sets it in lockstep, where
            # the agent still only reads stamps); --no-sim-time (sim_time=False) forces it off.
            parameter_overrides=[Parameter("use_sim_time", value=False)] if sim_time is False else None,
            context=context,
        )
        # ROS parameters: the command line's values are the defaults; --ros-args -p NAME:=V and
        # --ros-args --params-file FILE override them (docs/robots.md). The mission file and the id name the
        # node and its namespace, so they come from the command line only.
        for name, given in (("mission_file", mission_file), ("agent_id", agent_id)):
            if self.declare_parameter(name, given).value != given:
                raise ScenarioError(
                    f"parameter {name}: {self.get_parameter(name).value} differs from the command line's {given}, "
                    "which names the node and its namespace; give it on the command line only"
                )
        realtime = bool(self.declare_parameter("realtime", realtime).value)
        max_age_s = float(self.declare_parameter("max_age_s", max_age_s).value)
        receive_delay_s = float(self.declare_parameter("receive_delay_s", receive_delay_s).value)
        expect_recorder = bool(self.declare_parameter("expect_recorder", expect_recorder).value)
        sim_time = bool(self.get_parameter("use_sim_time").value)
        if realtime and sim_time:
            raise ScenarioError("parameter use_sim_time: true in real time; real time follows the system clock (set it false)")
        if not max_age_s > 0:
            raise ScenarioError(f"parameter max_age_s: {max_age_s} must be positive [s]")
        if not 0.0 <= receive_delay_s <= 10.0 or (receive_delay_s and not realtime):
            raise ScenarioError(
                f"parameter receive_delay_s: {receive_delay_s} must be 0..10 s, and is for real time only (it models a link)"
            )
        check_run_mode(mission, realtime)
        self.config = config
        self.controller = AgentController(self.config)
        self.model = self.config.model
        self.period_ns = topics.period_ns(self.config.control_period_s)
        self.frame = topics.base_frame(mission, agent_id)
        self.realtime, self.max_age_ns = realtime, int(max_age_s * 1e9)
        extra = 1 if expect_recorder else 0
        self._expected_consensus_subs = len(self.config.neighbour_ids) + extra
        self._expected_cmd_subs = 1 + extra

        control = topics.control_subscription_qos(self.realtime)
        self.consensus_pub = self.create_publisher(ConsensusState, topics.CONSENSUS, topics.RELIABLE)
        self.messages = model_messages.for_mission(mission)
        self.cmd_pub = self.create_publisher(self.messages.command_type, self.messages.command_topic, topics.RELIABLE)
        for j in self.config.neighbour_ids:
            self.create_subscription(
                ConsensusState, topics.topic(mission, j, topics.CONSENSUS), partial(self.on_neighbour_state, j), control
            )
        self.exit_code: int | None = None
        self._ignored: Counter[str] = Counter()  # reason -> neighbour states ignored
        self._last_acted = -self.period_ns  # stamp of the last step acted on
        self.stale_measurements = 0  # real time: own measurements dropped as older than the max age
        watched = [topics.ODOM, topics.CONCENTRATION] + ([topics.NEARBY_AGENTS] if self.model.senses_nearby_agents else [])
        watched += [topics.topic(mission, j, topics.CONSENSUS) for j in self.config.neighbour_ids]
        watched += [topics.CLOCK] if sim_time else []
        self.watch = PublisherWatch(self, [self.resolve_topic_name(t) for t in watched], self.on_intrusion)
        # Step bookkeeping, keyed by stamp [ns].
        self._odom: dict[int, OdometryReading] = {}
        self._concentration: dict[int, float] = {}
        self._nearby: dict[int, np.ndarray] = {}
        self._own: dict[int, SharedState] = {}
        self._neighbours: dict[int, dict[int, SharedState]] = {}
        self._latest_neighbour: dict[int, tuple[int, SharedState]] = {}
        # receive_delay_s (real time): a neighbour's state is used only this long after it arrived, the delay of a
        # link where the kernel cannot make one (no netem here); held meanwhile as (arrival, stamp, state).
        self.receive_delay_ns = int(receive_delay_s * 1e9)
        self._arriving: deque[tuple[int, int, SharedState]] = deque()
        self._lost: set[int] = set()  # real time: neighbours lost and not back yet
        self._warned_fallback = False
        self._odom_hold: HoldLastValid[OdometryReading] = HoldLastValid("odometry", self.get_logger())
        self._concentration_hold: HoldLastValid[float] = HoldLastValid("concentration", self.get_logger())
        # Mission start [ns]: 0 in lockstep; in real time the swarm's /mission_start, or until one comes (robots
        # started without it) this agent's first measurement.
        self._t0: int | None = None
        self._t0_shared = False
        if realtime:
            self.create_subscription(Time, topics.MISSION_START, self.on_mission_start, topics.MISSION_START_QOS)
        # A steady clock: under use_sim_time a ROS-time timer would wait for /clock forever.
        self._handshake = self.create_timer(
            HANDSHAKE_PERIOD_S, self.complete_handshake, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    def complete_handshake(self) -> None:
        """Subscribe to the measurements only once everyone who needs our output is listening.

        The simulator waits for these subscriptions before its first step, so
        no message of step 0 can be lost on a reliable, volatile topic.
        """
        if self.consensus_pub.get_subscription_count() < self._expected_consensus_subs:
            return
        if self.cmd_pub.get_subscription_count() < self._expected_cmd_subs:
            return
        self._handshake.cancel()
        sensors = topics.measurement_qos(self.realtime)
        self.create_subscription(Odometry, topics.ODOM, self.on_odom, sensors)
        self.create_subscription(Concentration, topics.CONCENTRATION, self.on_concentration, sensors)
        if self.model.senses_nearby_agents:
            self.create_subscription(PoseArray, topics.NEARBY_AGENTS, self.on_nearby, sensors)
        mode = "real time" if self.realtime else "lockstep"
        self.get_logger().info(f"ready: neighbours {list(self.config.neighbour_ids)}, {mode}")

    # -- measurements ------------------------------------------------------
    def on_odom(self, msg: Any) -> None:
        reading = self.messages.odometry_reading(msg)
        held = self._odom_hold.hold(reading, reading.finite())
        if held is not None:
            stamp = conversions.ns_from_stamp(msg.header.stamp)
            self._odom[stamp] = held
            self._start_step(stamp)

    def on_concentration(self, msg: Concentration) -> None:
        held = self._concentration_hold.hold(msg.value, bool(np.isfinite(msg.value)))
        if held is not None:
            stamp = conversions.ns_from_stamp(msg.header.stamp)
            self._concentration[stamp] = held
            self._start_step(stamp)

    def on_nearby(self, msg: Any) -> None:
        stamp = conversions.ns_from_stamp(msg.header.stamp)
        self._nearby[stamp] = conversions.nearby_offsets(msg)
        self._start_step(stamp)

    def on_mission_start(self, msg: Time) -> None:
        start = conversions.ns_from_stamp(msg)
        if self._t0 is not None and not self._t0_shared:
            self.get_logger().info(f"mission time from {topics.MISSION_START} (shifted by {(self._t0 - start) / 1e9:+.3f} s)")
        elif self._t0 != start:
            self.get_logger().info(f"mission time from {topics.MISSION_START}")
        self._t0, self._t0_shared = start, True

    def _start_step(self, stamp: int) -> None:
        """Share the own state of a step once all its measurements are in (lockstep; real time: _realtime_step)."""
        if self.realtime:
            self._realtime_step()
            return
        if stamp not in self._odom or stamp not in self._concentration:
            return
        if self.model.senses_nearby_agents and stamp not in self._nearby:
            return
        odom = self._odom[stamp]
        own = self.controller.share(stamp // self.period_ns, odom.position, odom.velocity, self._concentration[stamp])
        self._own[stamp] = own
        self.consensus_pub.publish(conversions.consensus_state(stamp, own))
        self._try_act(stamp)

    def on_intrusion(self, line: str) -> None:
        if self.realtime:
            self.get_logger().warning(f"intrusion: {line}", throttle_duration_sec=10.0)
        elif self.exit_code is None:
            self.get_logger().error(f"intrusion: {line}; stopping this lockstep run")
            self.exit_code = exit_codes.INTRUSION

    def _implausible(self, sender: int, msg: ConsensusState, stamp: int) -> str | None:
        """Why a neighbour's state cannot be used, or None."""
        if msg.agent_id != sender:
            return f"agent_id {msg.agent_id} on agent {sender}'s topic"
        values = (
            msg.concentration_input,
            msg.concentration_state,
            msg.position_input.x,
            msg.position_input.y,
            msg.position_input.z,
            msg.position_state.x,
            msg.position_state.y,
            msg.position_state.z,
            msg.velocity.x,
            msg.velocity.y,
            msg.velocity.z,
            msg.gradient.x,
            msg.gradient.y,
            msg.formation_scale,
        )
        if not all(np.isfinite(v) and abs(v) <= PLAUSIBLE_MAGNITUDE for v in values):
            return "non-finite or implausibly large values"
        if self.realtime:
            if stamp - self.get_clock().now().nanoseconds > self.max_age_ns:
                return "a stamp in the future"
        elif stamp % self.period_ns or not 0 < stamp - self._last_acted <= LOCKSTEP_STAMP_WINDOW * self.period_ns:
            return "a stamp that is no step being acted on"
        return None

    def on_neighbour_state(self, sender: int, msg: ConsensusState) -> None:
        stamp = conversions.ns_from_stamp(msg.header.stamp)
        reason = self._implausible(sender, msg, stamp)
        if reason is not None:
            self._ignored[reason] += 1
            self.get_logger().warning(
                f"ignored {self._ignored[reason]} neighbour state(s) so far: {reason}", throttle_duration_sec=2.0
            )
            return
        state = conversions.shared_state(msg, self.controller.dimension)
        if self.receive_delay_ns:
            self._arriving.append((self.get_clock().now().nanoseconds, stamp, state))
            return
        self._latest_neighbour[sender] = (stamp, state)
        if not self.realtime:
            self._neighbours.setdefault(stamp, {})[sender] = state
            self._try_act(stamp)

    # -- acting ---------------------------------------------------------------
    def _try_act(self, stamp: int) -> None:
        own, states = self._own.get(stamp), self._neighbours.get(stamp, {})
        if own is None or len(states) < len(self.config.neighbour_ids):
            return
        neighbours = [states[j] for j in self.config.neighbour_ids]
        self._act(stamp, own, neighbours)
        self._last_acted = stamp
        for book in (self._odom, self._concentration, self._nearby, self._own, self._neighbours):
            for old in [s for s in book if s <= stamp]:
                del book[old]

    def _act(self, stamp: int, own: SharedState, neighbours: list[SharedState]) -> None:
        odom = self._odom[stamp]
        nearby = self._nearby.get(stamp, np.zeros((0, 2)))
        t = (stamp - (self._t0 or 0)) / 1e9
        out = self.controller.act(t, own, odom.heading, neighbours, nearby, odom.attitude)
        if out.status != GradientStatus.OK and not self._warned_fallback:
            self._warned_fallback = True
            self.get_logger().warning(f"gradient not determined at t = {t:.3f} s; fallback {out.status.name} (reported once)")
        self.cmd_pub.publish(self.messages.command_message(stamp, self.frame, out.command))

    def _realtime_step(self) -> None:
        """Real time: act once per own measurement, as soon as its odometry and concentration are in.

        The two (and, for models with a proximity sensor, the nearby agents)
        count as one measurement when their stamps are within half a period;
        the step is stamped with the odometry's. Measurements older than the
        max age (queued while the agent was paused, say) are dropped, never
        acted on; neighbours whose newest state is older than that are left out.
        """
        if not self._odom or not self._concentration:
            return
        stamp, psi_stamp = max(self._odom), max(self._concentration)
        window = self.period_ns // 2
        if abs(stamp - psi_stamp) > window or max(stamp, psi_stamp) <= self._last_acted:
            return
        nearby_stamp = max(self._nearby, default=None)
        if self.model.senses_nearby_agents and (nearby_stamp is None or abs(nearby_stamp - stamp) > window):
            return
        self._last_acted = max(stamp, psi_stamp)
        odom, psi = self._odom[stamp], self._concentration[psi_stamp]
        nearby = self._nearby[nearby_stamp] if nearby_stamp is not None else np.zeros((0, 2))
        self._odom, self._concentration, self._nearby = {stamp: odom}, {psi_stamp: psi}, {}
        if nearby_stamp is not None:
            self._nearby[stamp] = nearby
        now = self.get_clock().now().nanoseconds
        if now - stamp > self.max_age_ns:
            self.stale_measurements += 1
            self.get_logger().warning(
                f"dropped {self.stale_measurements} measurement(s) older than {self.max_age_ns / 1e9:g} s so far",
                throttle_duration_sec=2.0,
            )
            return
        if self._t0 is None:
            self._t0 = stamp
            self.get_logger().warning(
                f"no {topics.MISSION_START} yet: mission time starts at this agent's first measurement (docs/robots.md)"
            )
        step = max(0, (stamp - self._t0) // self.period_ns)  # a clock offset between hosts may put it before t = 0
        own = self.controller.share(step, odom.position, odom.velocity, psi)
        self.consensus_pub.publish(conversions.consensus_state(stamp, own))
        while self._arriving and now - self._arriving[0][0] >= self.receive_delay_ns:
            _, delivered, state = self._arriving.popleft()
            self._latest_neighbour[state.agent_id] = (delivered, state)
        fresh = [
            s for j, (t, s) in self._latest_neighbour.items() if now - t <= self.max_age_ns and j in self.config.neighbour_ids
        ]
        fresh.sort(key=lambda s: s.agent_id)
        self._report_neighbours({s.agent_id for s in fresh})
        self._act(stamp, own, fresh)

    def _report_neighbours(self, usable: set[int]) -> None:
        """Real time: say when neighbours are lost (heard from, but their newest state is older than the max age:
        silent, or late by a link's delay or a clock offset) or come back, and what the agent does with fewer
        (docs/robots.md, "When robots fail")."""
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
                f"estimate needs; gradient by the fallback {self.config.mission.estimator.fallback!r} (estimator.fallback), "
                "formation with the ones left"
            )
        else:
            what = f"acting with {sorted(usable)}"
        line = f"{', '.join(events)}: {what}"
        if lost or len(usable) < FIELD_DIMENSION:  # (rclpy wants one severity per call site)
            self.get_logger().warning(line)
        else:
            self.get_logger().info(line)


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="agent_node", description="One swarm-seek agent (or several, one node each).")
    parser.add_argument("mission_file", help="a mission file, or a scenario file (its mission is used)")
    parser.add_argument(
        "agent_ids", type=int, nargs="+", metavar="ID", help="the agent's id; several ids run one node each in this process"
    )
    parser.add_argument("--no-recorder", action="store_true", help="do not wait for a recorder's subscriptions")
    parser.add_argument("--realtime", action="store_true")
    parser.add_argument("--max-age", type=float, default=0.5, help="real time: neighbour data older than this is missing [s]")
    parser.add_argument("--no-sim-time", action="store_true", help="force the use_sim_time parameter off")
    parser.add_argument(
        "--receive-delay", type=float, default=0.0, help="real time: use a neighbour's state this long after it arrived [s]"
    )
    opts = parser.parse_args(args[1:])
    if len(set(opts.agent_ids)) != len(opts.agent_ids):
        print(f"agent_node: error: agent ids {opts.agent_ids}: each id once", file=sys.stderr)
        return exit_codes.BAD_INPUT
    stop = init_without_signal_handlers(argv)
    nodes: list[AgentNode] = []
    for agent_id in opts.agent_ids:  # one node per agent, as in ROS composition: own name, namespace and topics
        try:
            nodes.append(
                AgentNode(
                    opts.mission_file,
                    agent_id,
                    not opts.no_recorder,
                    opts.realtime,
                    opts.max_age,
                    False if opts.no_sim_time else None,
                    opts.receive_delay,
                )
            )
        except ScenarioError as exc:
            print(f"agent {agent_id}: error: {exc}", file=sys.stderr)
            for node in nodes:
                node.destroy_node()
            rclpy.try_shutdown()
            return exit_codes.BAD_INPUT

    def first_exit_code() -> int | None:
        return next((n.exit_code for n in nodes if n.exit_code is not None), None)

    group: list[Node] = [*nodes]
    spin_until(group, stop, done=lambda: first_exit_code() is not None)
    return first_exit_code() or 0


if __name__ == "__main__":
    sys.exit(main())
