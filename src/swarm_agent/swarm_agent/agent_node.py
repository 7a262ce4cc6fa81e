"""The agent node: one swarm agent as a ROS 2 node (lockstep or real time).

It subscribes only to its own measurement topics (odom, concentration, for
unicycles nearby_agents, for a plume search wind) and to its neighbours' consensus topics; it
publishes its consensus state and its command. Everything it computes comes
from swarm_agent.core.agent.AgentController (the one step of core.step on
its star); when it shares and acts is its schedule's (swarm_agent.schedules:
lockstep or real time); this module only converts messages.

Configuration: the mission file and the agent's id (the command line: they
name the node), and the ROS parameters below, declared once; the command
line's flags (--realtime, --max-age, ...) set those parameters, as
``--ros-args -p`` and ``--params-file`` do (docs/robots.md); a flag wins over
the same parameter given both ways.

Peers are screened: a neighbour's state counts only if it comes on that
neighbour's own topic with its own id, finite, of plausible size and with a
stamp the step can use; anything else is ignored, counted and reported
(throttled). A second publisher on any topic the agent reads stops a
lockstep run (exit 5, the topic and the publishers named) and is reported in
real time (publisher_watch). With the swarm key (parameter key_file), what it
shares is signed and only signed states and commands count
(swarm_agent.signing).
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections import Counter
from functools import partial
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription

from swarm_agent import conversions, exit_codes, model_messages, topics
from swarm_agent.agent_group import run_group
from swarm_agent.agent_options import AgentOptions, parse_command_line
from swarm_agent.cdr_codec import Codec, DecodeError
from swarm_agent.core import swarm_command
from swarm_agent.core.agent import AgentConfig, AgentController, SharedState
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.gradient import GradientStatus
from swarm_agent.core.scenario import load_mission
from swarm_agent.core.scenario.checks import check_run_mode
from swarm_agent.lifecycle_guard import guard_change_state
from swarm_agent.measurement_hold import HoldLastValid
from swarm_agent.model_messages import OdometryReading
from swarm_agent.publisher_watch import PublisherWatch
from swarm_agent.schedules import LockstepSchedule, RealtimeSchedule, Schedule, Sensed
from swarm_agent.signing import KeyFileError, Signing
from swarm_agent.spinning import init_without_signal_handlers
from swarm_agent.throttled_log import ThrottledLog
from swarm_msgs.msg import Concentration, ConsensusState, MissionCommand

HANDSHAKE_PERIOD_S = 0.02


class AgentNode(LifecycleNode):
    """Agent ``agent_id`` of the mission in ``mission_file``, a managed (lifecycle) node.

    Everything else (neighbours, offsets, model, gains, mode, filters) comes
    from the mission: a mission file (what a robot carries) or a scenario
    file (its mission; the simulator reads the same file); how it runs from
    its parameters (AgentOptions; ``overrides`` as the command line's flags give them).
    Created unconfigured; configure checks the mission against the parameters and makes its publishers and
    subscriptions; activate starts the handshake, after which it subscribes to its measurements and commands;
    deactivate drops those subscriptions (no more commands: the driver's command timeout brakes the base);
    cleanup and shutdown destroy what configure made (lifecycle_msgs services; main's autostart does the two).
    A ChangeState request the state does not allow answers success=false (swarm_agent.lifecycle_guard).
    """

    def __init__(
        self, mission_file: str, agent_id: int, overrides: list[Parameter] | None = None, context: Context | None = None
    ):
        mission = load_mission(mission_file)  # before the node: the mission names its namespace (robots.namespace)
        self.config = AgentConfig.from_mission(mission, agent_id)
        super().__init__(
            f"agent_{agent_id}",
            namespace=topics.namespace(mission, agent_id),
            start_parameter_services=False,
            enable_rosout=False,
            parameter_overrides=overrides,
            context=context,
        )
        self.lifecycle_guard = guard_change_state(self)  # a transition the state does not allow is refused, not raised
        # The mission file and the id name the node and its namespace, so they come from the command line only.
        for name, given in (("mission_file", mission_file), ("agent_id", agent_id)):
            if self.declare_parameter(name, given).value != given:
                raise ScenarioError(
                    f"parameter {name}: {self.get_parameter(name).value} differs from the command line's {given}, "
                    "which names the node and its namespace; give it on the command line only"
                )
        for name, default in dataclasses.asdict(AgentOptions()).items():
            self.declare_parameter(name, default)
        self.autostart = bool(self.declare_parameter("autostart", True).value)
        self.exit_code: int | None = None
        self.configure_error: str | None = None
        self._ignored: Counter[str] = Counter()  # reason -> messages ignored
        self._warnings = ThrottledLog(self.get_logger(), 2.0)  # (a line per reason every 2 s; throttled ones are free)
        self._intrusions = ThrottledLog(self.get_logger(), 10.0)
        self._made: list[Any] = []  # what configure made (publishers, subscriptions, timers), for cleanup
        self._measurements: list[Any] = []  # the measurement subscriptions of the active state
        self._handshake: Any = None
        # Events an executor queued before a transition destroyed their entities still run (rclpy's EventsExecutor):
        # a measurement after a deactivate must not act, a message after a cleanup or shutdown must not publish on
        # a destroyed publisher (the exception would end the process and every agent composed in it).
        self._configured = False  # its publishers exist
        self._acting = False  # it takes measurements and commands

    # -- lifecycle ---------------------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            self._configure()
        except ScenarioError as exc:
            self.configure_error = str(exc)
            self.get_logger().error(f"configure: {exc}")
            self._destroy(self._made)
            return TransitionCallbackReturn.FAILURE
        self._configured = True
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        # A steady clock: under use_sim_time a ROS-time timer would wait for /clock forever.
        self._handshake = self.create_timer(
            HANDSHAKE_PERIOD_S, self.complete_handshake, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._acting = False
        self._destroy([self._handshake, *self._measurements])
        self._handshake, self._measurements = None, []
        self.get_logger().info("inactive: no more commands (the driver's command timeout brakes the base)")
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._configured = False
        self._destroy(self._made)
        self._made = []
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._configured = self._acting = False
        self._destroy([self._handshake, *self._measurements, *self._made])
        self._handshake, self._measurements, self._made = None, [], []
        return TransitionCallbackReturn.SUCCESS

    def _destroy(self, entities: list[Any]) -> None:
        for entity in entities:
            if isinstance(entity, Publisher):
                self.destroy_publisher(entity)
            elif isinstance(entity, Subscription):
                self.destroy_subscription(entity)
            elif entity is not None:
                self.destroy_timer(entity)

    def _configure(self) -> None:
        """Check the mission against the parameters; make the publishers, the subscriptions but the measurements'."""
        config, mission = self.config, self.config.mission
        values = {name: self.get_parameter(name).value for name in dataclasses.asdict(AgentOptions())}
        options = AgentOptions(**values)
        sim_time = bool(self.get_parameter("use_sim_time").value)
        problem = options.problems(sim_time)
        if problem is not None:
            raise ScenarioError(problem)
        check_run_mode(mission, options.realtime)
        try:
            self.signing = Signing.from_key_file(options.key_file)
        except KeyFileError as exc:
            raise ScenarioError(f"parameter key_file: {exc}") from exc
        self.options = options
        self.controller = AgentController(config)
        self.model = mission.model
        period_ns = topics.period_ns(mission.control_period_s)
        self.frame = topics.base_frame(mission, config.agent_id)
        extra = 1 if options.expect_recorder else 0
        self._expected_consensus_subs = len(config.neighbour_ids) + extra
        self._neighbour_nodes = {(f"agent_{j}", topics.namespace(mission, j)) for j in config.neighbour_ids}
        self._expected_cmd_subs = 1 + extra
        made = self._made
        senses_wind = mission.steers_by_wind
        # the own sensors beside odometry and concentration: (type, topic, callback)
        self._own_sensors = [(PoseArray, topics.NEARBY_AGENTS, self.on_nearby)] if mission.senses_nearby_agents else []
        self._own_sensors += [(Vector3Stamped, topics.WIND, self.on_wind)] if senses_wind else []
        self.schedule: Schedule
        if options.realtime:
            self.schedule = realtime = RealtimeSchedule(
                period_ns,
                config.neighbour_ids,
                mission.senses_nearby_agents,
                self._share,
                self._act,
                senses_wind=senses_wind,
                max_age_ns=int(options.max_age_s * 1e9),
                receive_delay_ns=int(options.receive_delay_s * 1e9),
                fallback=mission.estimator.fallback,
                now=lambda: self.get_clock().now().nanoseconds,
                logger=self.get_logger(),
            )
            start = partial(self.on_mission_start, realtime)
            made.append(self.create_subscription(Time, topics.MISSION_START, start, topics.MISSION_START_QOS))
        else:
            self.schedule = LockstepSchedule(
                period_ns, config.neighbour_ids, mission.senses_nearby_agents, self._share, self._act, senses_wind=senses_wind
            )

        control = topics.control_subscription_qos(options.realtime)
        self.consensus_pub = self.create_publisher(ConsensusState, topics.CONSENSUS, topics.RELIABLE)
        self.messages = model_messages.for_mission(mission)
        self.cmd_pub = self.create_publisher(self.messages.command_type, self.messages.command_topic, topics.RELIABLE)
        # Swarm commands: heard from anyone, relayed once each (so an agent that restarts hears them from its
        # neighbours' relays if their issuer is gone).
        self.command_relay = self.create_publisher(MissionCommand, topics.MISSION_COMMAND, topics.MISSION_COMMAND_QOS)
        made += [self.consensus_pub, self.cmd_pub, self.command_relay]
        made.append(
            self.create_subscription(
                MissionCommand, topics.MISSION_COMMAND, self.on_mission_command, topics.MISSION_COMMAND_QOS, raw=True
            )
        )
        self._neighbour_topics = {j: topics.topic(mission, j, topics.CONSENSUS) for j in config.neighbour_ids}
        for j in config.neighbour_ids:
            on_state = partial(self.on_neighbour_state, j)
            made.append(self.create_subscription(ConsensusState, self._neighbour_topics[j], on_state, control, raw=True))
        watched = [topics.ODOM, topics.CONCENTRATION] + [topic for _, topic, _ in self._own_sensors]
        watched += [topics.topic(mission, j, topics.CONSENSUS) for j in config.neighbour_ids]
        watched += [topics.CLOCK] if sim_time else []
        self.watch = PublisherWatch(self, [self.resolve_topic_name(t) for t in watched], self.on_intrusion)
        made.append(self.watch.timer)
        self._warned_fallback = False
        self._odom_hold: HoldLastValid[OdometryReading] = HoldLastValid("odometry", self.get_logger())
        self._concentration_hold: HoldLastValid[float] = HoldLastValid("concentration", self.get_logger())

    def complete_handshake(self) -> None:
        """Subscribe to the measurements only once everyone who needs our output is listening.

        The simulator waits for these subscriptions before its first step, so
        no message of step 0 can be lost on a reliable, volatile topic. The count alone could be made up by
        other readers of our state (a viewer, a second recorder, ``ros2 topic echo``) before a neighbour's
        subscription is matched, whose step-0 state would then be lost (lockstep would wait for it forever):
        every neighbour's node must be among the readers too.
        """
        if self._handshake is None or not self._configured or self._acting:  # a late tick after a transition
            return
        if self.consensus_pub.get_subscription_count() < self._expected_consensus_subs:
            return
        readers = {(r.node_name, r.node_namespace) for r in self.get_subscriptions_info_by_topic(self.consensus_pub.topic_name)}
        if not self._neighbour_nodes <= readers:
            return
        if self.cmd_pub.get_subscription_count() < self._expected_cmd_subs:
            return
        self._handshake.cancel()
        sensors = topics.measurement_qos(self.options.realtime)
        self._measurements = [
            self.create_subscription(Odometry, topics.ODOM, self.on_odom, sensors, raw=True),
            self.create_subscription(Concentration, topics.CONCENTRATION, self.on_concentration, sensors, raw=True),
        ]
        self._measurements += [self.create_subscription(*sensor, sensors, raw=True) for sensor in self._own_sensors]
        self._acting = True
        mode = "real time" if self.options.realtime else "lockstep"
        self.get_logger().info(f"ready: neighbours {list(self.config.neighbour_ids)}, {mode}")

    # -- messages in (raw CDR bytes, decoded by swarm_agent.cdr_codec) ---------------------
    def _decoded(self, codec: Codec, data: bytes) -> conversions.Fields | None:
        """A raw message's fields, or None (counted and reported, throttled) for bytes that do not decode."""
        try:
            return codec.decode(data)
        except DecodeError as exc:
            self._ignored["undecodable"] += 1
            self._warnings.warning("undecodable", f"ignored {self._ignored['undecodable']} message(s) so far: {exc}")
            return None

    def on_mission_start(self, schedule: RealtimeSchedule, msg: Time) -> None:
        if self._configured:
            schedule.mission_start(conversions.ns_from_stamp(msg))

    def on_odom(self, data: bytes) -> None:
        if not self._acting:
            return
        fields = self._decoded(conversions.ODOMETRY, data)
        if fields is None:
            return
        reading = self.messages.odometry_reading(fields)
        held = self._odom_hold.hold(reading, reading.finite())
        if held is not None:
            self.schedule.odometry(conversions.header_ns(fields), held)

    def on_concentration(self, data: bytes) -> None:
        if not self._acting:
            return
        fields = self._decoded(conversions.CONCENTRATION, data)
        if fields is None:
            return
        value = fields["value"]
        held = self._concentration_hold.hold(value, math.isfinite(value))
        if held is not None:
            self.schedule.concentration(conversions.header_ns(fields), held)

    def on_nearby(self, data: bytes) -> None:
        if not self._acting:
            return
        fields = self._decoded(conversions.POSE_ARRAY, data)
        if fields is None:
            return
        self.schedule.nearby(conversions.header_ns(fields), conversions.nearby_offsets(fields))

    def on_wind(self, data: bytes) -> None:
        if not self._acting:
            return
        fields = self._decoded(conversions.WIND, data)
        if fields is not None:
            self.schedule.wind(conversions.header_ns(fields), conversions.wind_velocity(fields))

    def on_mission_command(self, data: bytes) -> None:
        """A swarm command (core.swarm_command): kept and relayed if the mission can fly it (and, with a key, it is
        signed), else ignored (said why)."""
        if not self._configured:
            return
        fields = self._decoded(conversions.COMMAND, data)
        if fields is None:
            return
        command = conversions.swarm_command(fields)
        reason = self.signing.problem(topics.MISSION_COMMAND, conversions.COMMAND, fields, replay_check=False)
        reason = reason or (command if isinstance(command, str) else swarm_command.problem(command, self.controller.mission))
        if isinstance(command, str) or reason is not None:
            self._ignore(f"swarm command: {reason}")
            return
        if self.controller.commands.add(command):
            self.command_relay.publish(data)  # as received: its issuer's signature still holds
            level = f" psi_ref {command.psi_ref:g}" if command.psi_ref is not None else ""
            self.get_logger().info(f"swarm command {command.sequence}: {command.kind}{level} from t = {command.switch_s:.3f} s")

    def _ignore(self, reason: str) -> None:
        self._ignored[reason] += 1
        self._warnings.warning(reason, f"ignored {self._ignored[reason]} message(s) so far: {reason}")

    def on_intrusion(self, line: str) -> None:
        if not self.schedule.stops_on_intrusion:
            self._intrusions.warning("intrusion", f"intrusion: {line}")
        elif self.exit_code is None:
            self.get_logger().error(f"intrusion: {line}; stopping this lockstep run")
            self.exit_code = exit_codes.INTRUSION

    def on_neighbour_state(self, sender: int, data: bytes) -> None:
        if not self._configured:
            return
        msg = self._decoded(conversions.CONSENSUS, data)
        if msg is None:
            return
        stamp = conversions.header_ns(msg)
        reason = self.signing.problem(self._neighbour_topics[sender], conversions.CONSENSUS, msg)
        reason = reason or conversions.implausible_state(sender, msg) or self.schedule.stamp_problem(stamp)
        if reason is not None:
            self._ignore(f"neighbour state: {reason}")
            return
        self.schedule.neighbour_state(stamp, conversions.shared_state(msg, self.controller.dimension))

    # -- messages out (the schedule's callbacks) ---------------------------------------
    def _share(self, stamp: int, step: int, odom: OdometryReading, concentration: float) -> SharedState:
        own = self.controller.share(step, odom.position, odom.velocity, concentration)
        fields = conversions.consensus_state(stamp, own)
        self.consensus_pub.publish(self.signing.encode(self.consensus_pub.topic_name, conversions.CONSENSUS, fields))
        return own

    def _act(self, stamp: int, t: float, own: SharedState, nbrs: list[SharedState], odom: OdometryReading, more: Sensed) -> None:
        out = self.controller.act(t, own, odom.heading, nbrs, more.nearby, odom.attitude, more.wind)
        if out.status != GradientStatus.OK and not self._warned_fallback:
            self._warned_fallback = True
            self.get_logger().warning(f"gradient not determined at t = {t:.3f} s; fallback {out.status.name} (reported once)")
        self.cmd_pub.publish(self.messages.command_message(stamp, self.frame, out.command))


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    command_line = parse_command_line(args[1:])
    if isinstance(command_line, str):
        print(f"agent_node: error: {command_line}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    mission_file, agent_ids, overrides, fault_control = command_line
    stop = init_without_signal_handlers(argv)
    return run_group(partial(AgentNode, mission_file, overrides=overrides), agent_ids, stop, fault_control)


if __name__ == "__main__":
    sys.exit(main())
