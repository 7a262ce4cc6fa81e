"""The recorder node: every topic of a run into one MCAP bag (rosbag2 layout).

Subscribes, raw (no deserialisation), to the run's topics (computed from the
scenario, so it is listening before the first step) and writes each message
through BagWriter with its receive time: as log time on the simulated clock
in lockstep (the newest /clock, as ``ros2 bag record --use-sim-time`` does),
on the wall clock in real time; as publish time on the wall clock. SIGINT/SIGTERM
finalise the bag. Prints ``ready`` on stdout once subscribed.

A stop (SIGINT/SIGTERM) finalises the bag once the run's last step is in
(the last ground truth of every agent), or once nothing has arrived for
0.5 s (an interrupted run), at most 6 s after the signal (spinning.py).

It sees every run topic, so it watches who publishes on them
(publisher_watch): in lockstep a second publisher on a run topic finalises
the bag and exits 5 with the topic and the publishers named; with
``--realtime`` it is logged, and /clock (which a real-time run does not
have) is not recorded.

A bag it cannot write (disk full, I/O error) stops it at once with the cause
and the path named (exit 6); what was written stays readable
(bag_reader streams an unfinished bag, scripts/repair_bag.sh finishes it).
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partial
from pathlib import Path

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

from field_server.fields import ScalarField
from field_server.truth_view import FIELD_PERIOD_S, MARKER_PERIOD_S, METRICS_PERIOD_S, publications
from swarm_agent import exit_codes, model_messages, topics
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Scenario, load_scenario
from swarm_agent.publisher_watch import PublisherWatch
from swarm_agent.spinning import init_without_signal_handlers, spin_until
from swarm_agent.throttled_log import ThrottledLog
from swarm_runtime.bag_reader import SCENARIO_METADATA
from swarm_runtime.bag_writer import BagWriter, QosDescription
from swarm_runtime.ros2msg import clock_time_ns, full_type_name


def report(line: str) -> None:
    """An error line on stderr, which may itself be a log on the disk that just filled up."""
    try:
        print(line, file=sys.stderr, flush=True)
    except OSError:
        pass


RECORD_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)
# A best-effort subscription matches reliable and best-effort publishers alike (a reliable one only reliable
# publishers): the real-time measurement topics are recorded with it, whatever their drivers offer.
RECORD_ANY_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE
)
BEST_EFFORT_IN_REAL_TIME = (
    topics.ODOM,
    topics.CONCENTRATION,
    topics.NEARBY_AGENTS,
    topics.WIND,
    topics.CONSENSUS,
    *topics.COMMANDS,
)


def offered_qos(node: Node, topic: str) -> list[QosDescription]:
    """The QoS its publishers offer, as discovered (rosbag2 records the same)."""
    out = []
    for info in node.get_publishers_info_by_topic(topic):
        q = info.qos_profile
        out.append(
            QosDescription(
                history=HistoryPolicy(q.history).name.lower(),
                depth=q.depth,
                reliability=ReliabilityPolicy(q.reliability).name.lower(),
                durability=DurabilityPolicy(q.durability).name.lower(),
                liveliness=LivelinessPolicy(q.liveliness).name.lower(),
            )
        )
    return out or [QosDescription()]


class RecorderNode(Node):
    def __init__(
        self,
        topic_types: dict[str, type],
        bag: BagWriter,
        stop_on_intrusion: bool = False,
        end: dict[str, int] | None = None,
        any_qos: set[str] | None = None,
        context: rclpy.context.Context | None = None,
    ):
        """``end``: the run's end, as the number of messages each of some topics holds then; ``any_qos``: topics
        recorded from reliable and best-effort publishers alike (RECORD_ANY_QOS)."""
        super().__init__("recorder", start_parameter_services=False, enable_rosout=False, context=context)
        self._intrusions = ThrottledLog(self.get_logger(), 10.0)  # (free while throttled: swarm_agent.throttled_log)
        self.bag = bag
        self._end = dict(end or {})
        self.stop_on_intrusion = stop_on_intrusion
        self.exit_code: int | None = None
        # Lockstep: the newest /clock (0 before the first, the simulation's start); None in real time.
        self.sim_time_ns: int | None = 0 if topics.CLOCK in topic_types else None
        watched = [t for t in topic_types if t not in topics.MANY_WRITERS]
        self.watch = PublisherWatch(self, watched, self.on_intrusion)
        self._type_names = {t: full_type_name(c) for t, c in topic_types.items()}
        for topic, msg_type in topic_types.items():
            # partial, not a lambda with a default: rclpy counts parameters to decide on message info.
            qos = RECORD_ANY_QOS if topic in (any_qos or set()) else topics.LATCHED.get(topic, RECORD_QOS)
            self.create_subscription(msg_type, topic, partial(self.on_message, topic), qos, raw=True)

    def run_end_recorded(self) -> bool:
        """Every end topic holds its last message (a complete run's last step is in the bag)."""
        return bool(self._end) and all(self.bag.topic_count(t) >= n for t, n in self._end.items())

    def on_intrusion(self, line: str) -> None:
        if not self.stop_on_intrusion:
            self._intrusions.warning("intrusion", f"intrusion: {line}")
        elif self.exit_code is None:
            report(f"recorder: error: intrusion: {line}; the bag is closed here")
            self.exit_code = exit_codes.INTRUSION

    def finish(self) -> int:
        """Close the bag (what reached the disk stays, if it cannot be finished); the recorder's exit code."""
        try:
            self.bag.close()
        except OSError as exc:
            report(f"recorder: error: cannot finish {self.bag.path}: {exc.strerror}; it stays unfinished")
            self.exit_code = self.exit_code or exit_codes.WRITE_FAILED
        return self.exit_code or 0

    def on_message(self, topic: str, data: bytes) -> None:
        # Log time: the receive time on the recorder's clock, simulated under /clock (lockstep), as
        # `ros2 bag record --use-sim-time` records. rosbag2 takes publish_time from the message info's source
        # timestamp; rclpy 7.1.6's EventsExecutor fails on callbacks that take the info, so publish time =
        # the wall-clock receive time here.
        if self.exit_code is not None:
            return
        received = time.time_ns()
        if topic == topics.CLOCK and self.sim_time_ns is not None:
            # Never backwards: a foreign /clock (an intrusion, reported) must not make the bag's log times
            # go back, which readers refuse.
            self.sim_time_ns = max(self.sim_time_ns, clock_time_ns(data))
        try:
            if not self.bag.has_topic(topic):
                self.bag.add_topic(topic, self._type_names[topic], offered_qos(self, topic))
            self.bag.write(topic, data, received if self.sim_time_ns is None else self.sim_time_ns, received)
        except OSError as exc:
            report(f"recorder: error: cannot write {self.bag.path}: {exc.strerror}")
            self.exit_code = exit_codes.WRITE_FAILED


def run_recorder(
    scenario: Scenario,
    scenario_file: Path,
    bag_path: Path,
    realtime: bool,
    faults: list[str],
    context: rclpy.context.Context | None = None,
) -> RecorderNode:
    """The recorder of a run of ``scenario`` (read from ``scenario_file``, stored in the bag's metadata) into a new
    bag at ``bag_path``: its topics, their QoS, the run's end; in lockstep an intrusion stops it."""
    bag = BagWriter(bag_path)
    metadata = {"scenario_file": str(scenario_file), "scenario_yaml": scenario_file.read_text()}
    bag.add_metadata(SCENARIO_METADATA, metadata | ({"faults": " ".join(faults)} if faults else {}))
    # The run's end: the simulator's last ground truth of every agent and its last view of it.
    end = {
        topics.topic(scenario.mission, i, topics.GROUND_TRUTH_ODOM): scenario.steps + 1 for i in range(1, scenario.n_agents + 1)
    }
    end |= {topics.TF: scenario.steps + 1, topics.TRUTH_POSES: scenario.steps + 1}
    periodic = [(topics.TRUTH_MARKERS, MARKER_PERIOD_S), (topics.TRUTH_METRICS, METRICS_PERIOD_S)]
    if ScalarField(scenario.world.field).has_source:  # the field's grid, last published at the last step too
        periodic.append((topics.TRUTH_FIELD, FIELD_PERIOD_S))
    for topic, period_s in periodic:
        end[topic] = publications(period_s, scenario.mission.control_period_s, scenario.steps)
    run_topics = model_messages.run_topics(scenario.mission, not realtime, scenario.world.sensors.has_anemometer)
    any_qos = {t for t in run_topics if t.rsplit("/", 1)[-1] in BEST_EFFORT_IN_REAL_TIME} if realtime else set()
    return RecorderNode(run_topics, bag, stop_on_intrusion=not realtime, end=end, any_qos=any_qos, context=context)


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="recorder", description="Record a swarm-seek run to MCAP.")
    parser.add_argument("scenario_file")
    parser.add_argument("bag", help="output .mcap file")
    parser.add_argument(
        "--realtime", action="store_true", help="a real-time run: no /clock; a second publisher is logged, not an error"
    )
    parser.add_argument("--fault", action="append", default=[], help="a fault the launcher injects (kept in the metadata)")
    opts = parser.parse_args(args[1:])
    try:
        scenario = load_scenario(opts.scenario_file)
    except ScenarioError as exc:
        print(f"recorder: error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    stop = init_without_signal_handlers(argv)
    node = run_recorder(scenario, Path(opts.scenario_file), Path(opts.bag), opts.realtime, opts.fault)
    bag = node.bag
    print("ready", flush=True)
    try:
        spin_until(
            node,
            stop,
            done=lambda: node.exit_code is not None,
            activity=lambda: bag.message_count,
            drained=node.run_end_recorded,
        )
    finally:
        code = node.finish()
    return code


if __name__ == "__main__":
    sys.exit(main())
