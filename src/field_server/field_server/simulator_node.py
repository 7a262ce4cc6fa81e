"""The field-and-dynamics simulator node: the ground truth of a ROS run.

Per control step it publishes, for every agent, the measured odometry and
concentration (and for unicycles the proximity sensor's nearby agents, with
an anemometer the wind: field_server.sensor_publishers),
the ground truth on ``ground_truth/odom`` (for recording and analysis only),
what a viewer draws of the truth (``/tf``, the swarm's PoseArray, markers,
metrics and the field grid: field_server.truth_view) and ``/clock``; it integrates each
agent's command. All numbers come from
field_server.truth.TruthSimulator, the same object the batch simulator uses.

Lockstep (default): step k+1 is published only when every agent's command
stamped t_k has arrived, so a run is deterministic and equals the batch run.
An agent that does not answer within ``step_timeout_s`` stops the run with
an error naming it (exit code 3). Real time: the simulator integrates the
latest commands at the control rate of a wall-clock timer, stamps its
messages with the system time (as a robot driver does), publishes no
/clock, and reports the agents' measurement-to-command latency and the
fraction of measurements no command answered. A command older than the
mission's command_timeout_s is stale: that agent's body brakes to a stop
(Model.brake) until fresh commands come, and the simulator logs both.

A second publisher on an agent's command topic (publisher_watch) stops a
lockstep run (exit 5, topic and publishers named) and is reported in real
time. Progress is printed to stdout as JSON lines for the launcher.
"""

from __future__ import annotations

import json
import sys
import time
from functools import partial
from typing import Any

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import OccupancyGrid, Odometry
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from field_server.sensor_publishers import SensorPublishers
from field_server.simulator_options import SimulatorOptions, parse_command_line
from field_server.simulator_schedules import LockstepSimulatorSchedule, RealtimeSimulatorSchedule, SimulatorSchedule
from field_server.truth import TruthSimulator
from field_server.truth_view import TruthView
from swarm_agent import conversions, exit_codes, model_messages, topics, viz_messages
from swarm_agent.cdr_codec import DecodeError, codec
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.models import ModelRangeError
from swarm_agent.core.scenario import load_scenario
from swarm_agent.core.scenario.checks import check_run_mode
from swarm_agent.publisher_watch import PublisherWatch
from swarm_agent.signing import KeyFileError, Signing
from swarm_agent.spinning import init_without_signal_handlers, spin_until
from swarm_agent.throttled_log import ThrottledLog
from swarm_msgs.msg import MissionCommand, SwarmMetrics

# After the last step the node stays until every reliable reader (the recorder) has acknowledged every
# sample, at most this long: a reliable writer's samples go with its node, and exiting 0.5 s after the
# last publish lost a 100-agent run's last 6 steps of ground truth once, behind a recorder that lagged
# (samples that wait for repair are lost with the writer). The run's Fast DDS profile
# (config/fastdds_discovery.xml) sends heartbeats every 0.5 s, so the acknowledgements come within that.
LINGER_LIMIT_S = 8.0
NO_WAIT = Duration(seconds=0)
PROGRESS_PERIOD_S = 0.5
HANDSHAKE_BASE_S, HANDSHAKE_PER_AGENT_S = 60.0, 2.0  # how long the start-up may take: 74 s for 7 agents, 260 s for 100
CLOCK = codec(Clock)


class SimulatorNode(Node):
    def __init__(self, scenario_file: str, context: Context | None = None, overrides: list[Parameter] | None = None):
        """``overrides``: values of the node's parameters (field_server.simulator_options), as the command line's
        flags give them; raises ScenarioError (a bad scenario or parameter) or KeyFileError (a bad key)."""
        super().__init__(
            "field_server", start_parameter_services=False, enable_rosout=False, context=context, parameter_overrides=overrides
        )
        options = SimulatorOptions.declared(self)
        if (problem := options.problem()) is not None:
            raise ScenarioError(problem)
        realtime, expect_recorder = options.realtime, options.expect_recorder
        self.scenario = load_scenario(scenario_file)
        s = self.scenario
        check_run_mode(s.mission, realtime)
        self.truth = TruthSimulator(s)
        self.view = TruthView(s)
        self.n, self.model = s.n_agents, s.mission.model
        self.period_ns = topics.period_ns(s.mission.control_period_s)
        # the mode's bookkeeping (field_server.simulator_schedules): the one branch on it
        self.schedule: SimulatorSchedule = (
            RealtimeSimulatorSchedule(self.n, self.model, s.mission.control_period_s, s.mission.command_timeout_s)
            if realtime
            else LockstepSimulatorSchedule(self.n, self.period_ns, options.step_timeout_s)
        )
        # Every agent must be listening before step 0. Start-up grows with the processes (each imports the
        # stack; simple discovery matches every pair): 50 agent processes took over 60 s here.
        self.handshake_timeout_s = options.handshake_timeout_s or HANDSHAKE_BASE_S + HANDSHAKE_PER_AGENT_S * s.n_agents
        extra = 1 if expect_recorder else 0
        self.exit_code: int | None = None
        self.finished_at = 0.0  # when the run ended (monotonic); errors end at once
        self._frames = [topics.base_frame(s.mission, i) for i in range(1, self.n + 1)]

        self.clock_pub = self.create_publisher(Clock, topics.CLOCK, topics.CLOCK_QOS)
        announces = self.schedule.announces_start
        self.start_pub = self.create_publisher(Time, topics.MISSION_START, topics.MISSION_START_QOS) if announces else None
        # The scenario's schedule of swarm commands (commands:), issued at once: each says when the agents switch.
        self.command_pub = self.create_publisher(MissionCommand, topics.MISSION_COMMAND, topics.MISSION_COMMAND_QOS)
        signing = Signing.from_key_file(options.key_file or None)  # with the swarm key, the schedule is signed
        for command in s.world.commands:
            fields = conversions.mission_command(command)
            self.command_pub.publish(signing.encode(topics.MISSION_COMMAND, conversions.COMMAND, fields))
        self.tf_pub = self.create_publisher(TFMessage, topics.TF, topics.RELIABLE)
        self.poses_pub = self.create_publisher(PoseArray, topics.TRUTH_POSES, topics.RELIABLE)
        self.markers_pub = self.create_publisher(MarkerArray, topics.TRUTH_MARKERS, topics.RELIABLE)
        self.metrics_pub = self.create_publisher(SwarmMetrics, topics.TRUTH_METRICS, topics.RELIABLE)
        self.field_pub = self.create_publisher(OccupancyGrid, topics.TRUTH_FIELD, topics.GRID_QOS)
        self.messages = model_messages.for_mission(s.mission)
        cmd_name, cmd_type = self.messages.command_topic, self.messages.command_type
        self._command_codec = codec(cmd_type)
        self._command_size = self.model.command_size
        self._errors = ThrottledLog(self.get_logger(), 2.0)  # (free while throttled: swarm_agent.throttled_log)
        self._intrusions = ThrottledLog(self.get_logger(), 10.0)
        self.sensors = SensorPublishers(self, s, topics.measurement_qos(realtime), self._odometry)
        control = topics.control_subscription_qos(realtime)
        self.truth_pubs = []
        for i in range(1, self.n + 1):
            name = partial(topics.topic, s.mission, i)
            self.truth_pubs.append(self.create_publisher(Odometry, name(topics.GROUND_TRUTH_ODOM), topics.RELIABLE))
            self.create_subscription(cmd_type, name(cmd_name), partial(self.on_command, i), control, raw=True)
        # Who must be listening before step 0: the agent (measurements) and the recorder (everything). Other
        # readers (a viewer, a second recorder) must not make up an agent's count: its node is named too.
        agent_nodes = [(f"agent_{i}", topics.namespace(s.mission, i)) for i in range(1, self.n + 1)]
        self._expected: list[tuple[Publisher, int, tuple[str, str] | None]] = [
            (p, 1 + extra, agent_nodes[i]) for pubs in self.sensors.read_by_agents for i, p in enumerate(pubs)
        ]
        viewed = [*self.truth_pubs, *self.sensors.wind, self.tf_pub, self.poses_pub, self.markers_pub, self.metrics_pub]
        self._expected += [(p, extra, None) for p in viewed]
        if s.world.commands:  # the schedule: every agent must hold it before step 0 (a command at t = 0 too)
            self._expected += [(self.command_pub, 1, node) for node in agent_nodes]
        self._started_wall = time.monotonic()
        self._run_wall = 0.0
        self._last_step_wall = self._last_progress = 0.0
        self.watch = PublisherWatch(self, [topics.topic(s.mission, i, cmd_name) for i in range(1, self.n + 1)], self.on_intrusion)
        self._handshake = self.create_timer(0.02, self.complete_handshake)
        self._watchdog = self.create_timer(0.5, self.check_progress)

    # -- start-up ----------------------------------------------------------------
    def _readers(self, publisher: Publisher) -> set[tuple[str, str]]:
        """The (name, namespace) of the nodes reading ``publisher``'s topic, as the graph shows them."""
        return {(r.node_name, r.node_namespace) for r in self.get_subscriptions_info_by_topic(publisher.topic_name)}

    def complete_handshake(self) -> None:
        missing = [p.topic_name for p, need, _ in self._expected if p.get_subscription_count() < need]
        if not missing:  # the counts first: a graph query per topic is dearer
            missing = [p.topic_name for p, _, node in self._expected if node and node not in self._readers(p)]
        if not missing and self.scenario.world.commands and not self.command_pub.wait_for_all_acked(NO_WAIT):
            missing = [self.command_pub.topic_name]
        if missing:
            if time.monotonic() - self._started_wall > self.handshake_timeout_s:
                agents = sorted({name.split("/")[1] for name in missing})
                self.fail(
                    exit_codes.AGENT_TIMEOUT,
                    f"not ready after {self.handshake_timeout_s:.0f} s: nobody listens on {missing[:4]} ({', '.join(agents)})",
                )
            return
        self._handshake.cancel()
        self._run_started = time.monotonic()
        self._last_step_wall = self._run_started
        if self.schedule.ticks:
            self.create_timer(self.scenario.mission.control_period_s, self.on_tick)
        self.publish_step()

    # -- stepping ----------------------------------------------------------------
    def publish_step(self) -> None:
        """Publish /clock, the measurements (unless finished), then the truth of the current step.

        Measurements go first: they are on the lockstep's critical path, the
        truth (after this step's disturbances, as the batch run records it) is not.
        """
        schedule, truth = self.schedule, self.truth
        stamp = schedule.stamp(truth.step, self.get_clock().now().nanoseconds)
        if self.start_pub is not None and truth.step == 0:
            self.start_pub.publish(conversions.stamp_from_ns(stamp))  # mission t = 0 for every agent
        if schedule.clocked:
            self.clock_pub.publish(CLOCK.encode({"clock.sec": stamp // 1_000_000_000, "clock.nanosec": stamp % 1_000_000_000}))
        if not truth.done:
            schedule.measured()
            m = truth.measure()
            self.sensors.publish(stamp, m, truth.nearby_agents() if self.scenario.mission.senses_nearby_agents else None)
        shown = truth.shown_positions()  # (x, y, altitude) in a physics world
        odometries = [
            self._odometry(stamp, i, shown[i], truth.velocities[i], truth.headings[i], truth.attitudes[i]) for i in range(self.n)
        ]
        for pub, odom in zip(self.truth_pubs, odometries, strict=True):
            pub.publish(conversions.ODOMETRY.encode(odom))
        self.tf_pub.publish(viz_messages.tf_message(odometries))
        self.poses_pub.publish(viz_messages.swarm_pose_array(stamp, odometries))
        markers = self.view.markers(truth.step, stamp, truth.time, truth.positions, truth.plume)
        if markers is not None:
            self.markers_pub.publish(markers)
        metrics = self.view.metrics(truth.step, stamp, truth.time, truth.positions)
        if metrics is not None:
            self.metrics_pub.publish(metrics)
        grid = self.view.field_grid(truth.step, stamp, truth.time, truth.plume)
        if grid is not None:
            self.field_pub.publish(grid)

    def _odometry(
        self, stamp: int, i: int, position: np.ndarray, velocity: np.ndarray, heading: float, attitude: np.ndarray
    ) -> conversions.Fields:
        return self.messages.odometry_fields(stamp, self._frames[i], position, velocity, heading, attitude)

    def on_command(self, agent_id: int, data: bytes) -> None:
        try:
            msg = self._command_codec.decode(data)
        except DecodeError as exc:
            self._errors.error(f"undecodable {agent_id}", f"agent {agent_id}'s command ignored: {exc}")
            return
        command = self.messages.command_array(msg)
        if not np.all(np.isfinite(command)):
            self._errors.error(
                f"non-finite {agent_id}", f"agent {agent_id} sent a non-finite command {command.tolist()}; holding zero"
            )
            command = np.zeros(self._command_size)
        stamp = conversions.header_ns(msg) if self.messages.stamped else None  # a plain Twist has none
        commands = self.schedule.command(agent_id, stamp, command, self.truth.step, self.get_clock().now().nanoseconds)
        if commands is not None:
            self.advance(commands)

    def on_tick(self) -> None:
        """Real time: fly the newest commands; say who began braking and who commands again (a line each per
        step: a log call costs 1.5 ms, swarm_agent.throttled_log)."""
        if self.exit_code is not None:
            return
        commands, braking = self.schedule.commands_now(self.get_clock().now().nanoseconds, self.truth.state())
        t, timeout = f"t = {self.truth.time:.2f} s", f"{self.scenario.mission.command_timeout_s:g} s"
        if braking.began:
            self.get_logger().warning(
                "; ".join(f"agent {i}: no command for {timeout} at {t}: braking to a stop" for i in braking.began)
            )
        if braking.ended:
            self.get_logger().info("; ".join(f"agent {i}: commands again at {t}" for i in braking.ended))
        self.advance(commands)

    def advance(self, commands: np.ndarray) -> None:
        try:
            self.truth.advance(commands)
        except ModelRangeError as exc:
            self.fail(exit_codes.MODEL_RANGE, str(exc))
            return
        self._last_step_wall = time.monotonic()
        self.publish_step()
        if self.truth.done:
            self._run_wall = time.monotonic() - self._run_started
            self.report(final=True)
            self.exit_code = 0
            self.finished_at = time.monotonic()
        elif self._last_step_wall - self._last_progress >= PROGRESS_PERIOD_S:
            self.report()

    # -- reporting ---------------------------------------------------------------
    def report(self, final: bool = False) -> None:
        self._last_progress = time.monotonic()
        wall = self._last_progress - self._run_started
        centroid = self.truth.positions.mean(axis=0)[:2]
        source = self.truth.field.source_position(self.truth.time)
        line: dict[str, Any] = {
            "t": self.truth.time,
            "duration": self.scenario.world.duration_s,
            "distance": float(np.linalg.norm(centroid - source)) if self.truth.field.has_source else None,
            "realtime_factor": self.truth.time / wall if wall > 0 else None,
            "steps_per_s": self.truth.step / wall if wall > 0 else None,
            "wall_time_s": wall,
            "final": final,
        }
        line |= self.schedule.report(wall, self.truth.time)  # real time: latency, missed steps, braking, the pace
        print(json.dumps(line), flush=True)

    def check_progress(self) -> None:
        if self._handshake.is_canceled() and self.exit_code is None:
            stalled = self.schedule.stalled(time.monotonic() - self._last_step_wall, self.truth.time)
            if stalled is not None:
                self.fail(exit_codes.AGENT_TIMEOUT, stalled)

    def on_intrusion(self, line: str) -> None:
        if not self.schedule.stops_on_intrusion:
            self._intrusions.warning("intrusion", f"intrusion: {line}")
        elif self.exit_code is None:
            self.fail(exit_codes.INTRUSION, f"intrusion: {line}")

    def may_exit(self) -> bool:
        """Done, and (after a complete run) every sample acknowledged by its reliable readers or LINGER_LIMIT_S
        over; an error ends at once."""
        if self.exit_code is None:
            return False
        if self.exit_code != 0 or time.monotonic() > self.finished_at + LINGER_LIMIT_S:
            return True
        return all(pub.wait_for_all_acked(NO_WAIT) for pub in self.publishers)

    def fail(self, code: int, message: str) -> None:
        print(f"field_server: error: {message}", file=sys.stderr, flush=True)
        self.exit_code = code


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    scenario_file, overrides = parse_command_line(args[1:])
    stop = init_without_signal_handlers(argv)
    try:
        node = SimulatorNode(scenario_file, overrides=overrides)
    except (ScenarioError, KeyFileError, InvalidParameterTypeException) as exc:
        print(f"field_server: error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return exit_codes.BAD_INPUT
    spin_until(node, stop, done=node.may_exit)
    if stop.signal_number is not None:
        return 128 + stop.signal_number
    return node.exit_code or 0


if __name__ == "__main__":
    sys.exit(main())
