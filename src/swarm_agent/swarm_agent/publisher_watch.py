"""Who publishes on a node's run topics, from the ROS graph.

The topic contract (docs/topics.md) gives every run topic exactly one
publisher: the simulator or robot driver for measurements, ``/clock`` and the
ground truth, agent i for its consensus state and command. A second
publisher is an intrusion: a forged or stray peer on the run's domain, which
would otherwise change the outcome without a trace. The node that owns the
watch decides what an intrusion does (lockstep: stop the run; real time:
report it).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

CHECK_PERIOD_S = 1.0
# A publisher's endpoint can be discovered before its node's name: the graph then says
# _NODE_NAME_UNKNOWN_. Its report waits for the name this many checks at most.
UNNAMED_CHECKS = 3
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"


def publisher_names(node: Node, topic: str) -> list[str]:
    """Fully qualified names of the nodes publishing on ``topic``."""
    return sorted(f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in node.get_publishers_info_by_topic(topic))


class PublisherWatch:
    """Checks, every CHECK_PERIOD_S on the steady clock, that each topic has at most one publisher."""

    def __init__(self, node: Node, topics: Iterable[str], on_intrusion: Callable[[str], None]):
        self.node, self.topics, self.on_intrusion = node, list(topics), on_intrusion
        self._unnamed: dict[str, tuple[int, str]] = {}  # topic -> (checks without a node name, the line so far)
        self.timer = node.create_timer(CHECK_PERIOD_S, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def intrusions(self) -> list[str]:
        """One line per topic with more than one publisher, naming them."""
        found = []
        for topic in self.topics:
            # the count first: naming the publishers costs about 20 times as much (measured: 10 % of an agent's CPU
            # in a 50-agent run when every check named them)
            names = publisher_names(self.node, topic) if self.node.count_publishers(topic) > 1 else []
            if len(names) <= 1:
                if topic in self._unnamed:  # gone before its name came: report it as it was seen
                    found.append(self._unnamed.pop(topic)[1])
                continue
            line = f"{topic} has {len(names)} publishers ({', '.join(names)}); the topic contract allows one"
            if any(UNKNOWN_NODE in name for name in names):
                checks = self._unnamed.get(topic, (0, line))[0] + 1
                if checks < UNNAMED_CHECKS:
                    self._unnamed[topic] = (checks, line)
                    continue  # name it once discovery has caught up
            self._unnamed.pop(topic, None)
            found.append(line)
        return found

    def check(self) -> None:
        for line in self.intrusions():
            self.on_intrusion(line)
