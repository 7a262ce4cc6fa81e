"""The live view: a run's viewer topics served to Foxglove over its WebSocket protocol (``--live``).

``python -m swarm_runtime.live_view SCENARIO_OR_BAG [--host H] [--port P] [--realtime]``
(run_swarm.sh and replay.sh start it with ``--live``). It subscribes, raw,
to LIVE_TOPICS and passes each CDR payload unchanged to a foxglove-sdk
channel that carries the type's ``ros2msg`` schema (the text rosbag2 stores
in a bag), so Foxglove decodes the stream as it decodes our bags: no
re-encoding. Log time: in lockstep the simulated time of the newest /clock
(the stamps the messages carry), in real time the receive time.

It never slows the run: it subscribes best effort (a reliable publisher
never waits for it), the server queues at most BACKLOG messages per client
and drops the oldest for one that cannot keep up, and a client that goes
away costs nothing. A port in use is an error before it subscribes (exit 2;
the launcher checks it before it starts anything). Prints ``ready`` on
stdout once serving.
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partial

import foxglove
import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from swarm_agent import exit_codes, model_messages, topics
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import load_scenario
from swarm_agent.spinning import init_without_signal_handlers, spin_until
from swarm_runtime.bag_reader import BagError, bag_file, bag_scenario
from swarm_runtime.live_address import DEFAULT_HOST, DEFAULT_PORT, LiveAddress
from swarm_runtime.ros2msg import clock_time_ns, full_type_name, schema_text

BACKLOG = 256  # messages queued per client before the oldest are dropped
LIVE_TOPICS = (
    topics.TF,
    topics.TRUTH_POSES,
    topics.TRUTH_MARKERS,
    topics.TRUTH_METRICS,
    topics.TRUTH_FIELD,
    topics.SWARM_POSES,
    topics.SWARM_MARKERS,
)
VIEW_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE
)


class LiveView(Node):
    def __init__(self, topic_types: dict[str, type], realtime: bool):
        super().__init__("live_view", start_parameter_services=False, enable_rosout=False)
        self.realtime = realtime
        self.sim_time_ns = 0
        self.channels: dict[str, foxglove.Channel] = {}
        for topic, msg_type in topic_types.items():
            name = full_type_name(msg_type)
            schema = foxglove.Schema(name=name, encoding="ros2msg", data=schema_text(name).encode())
            self.channels[topic] = foxglove.Channel(topic, message_encoding="cdr", schema=schema)
            qos = topics.LATCHED.get(topic, VIEW_QOS)
            self.create_subscription(msg_type, topic, partial(self.on_message, topic), qos, raw=True)

    def on_message(self, topic: str, data: bytes) -> None:
        if topic == topics.CLOCK:
            self.sim_time_ns = clock_time_ns(data)
        log_time = time.time_ns() if self.realtime else self.sim_time_ns
        self.channels[topic].log(data, log_time=log_time)


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="live_view", description="Serve a run's viewer topics to Foxglove.")
    parser.add_argument("source", help="the run's scenario file, or the bag being replayed (its scenario)")
    parser.add_argument("--host", default=DEFAULT_HOST, help=f"address to serve on (default {DEFAULT_HOST}: this machine only)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT)
    parser.add_argument("--realtime", action="store_true", help="a real-time run: no /clock; log time = receive time")
    opts = parser.parse_args(args[1:])
    try:
        given = bag_file(opts.source)
        scenario = bag_scenario(given) if given.suffix == ".mcap" else load_scenario(opts.source)
    except (ScenarioError, BagError) as exc:
        print(f"live_view: error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    problem = LiveAddress(opts.host, opts.port).problem()
    if problem:
        print(f"live_view: error: {problem}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    run_topics = model_messages.run_topics(scenario.mission, not opts.realtime, scenario.world.sensors.has_anemometer)
    wanted = [*LIVE_TOPICS, topics.MISSION_START if opts.realtime else topics.CLOCK]
    stop = init_without_signal_handlers(argv)
    node = LiveView({t: run_topics[t] for t in wanted}, opts.realtime)
    server = foxglove.start_server(
        name=f"swarm-seek {scenario.name}", host=opts.host, port=opts.port, message_backlog_size=BACKLOG
    )
    print("ready", flush=True)
    try:
        spin_until(node, stop)
    finally:
        server.stop()
    return exit_codes.OK


if __name__ == "__main__":
    sys.exit(main())
