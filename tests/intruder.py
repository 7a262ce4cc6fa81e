"""A hostile peer on a run's domain (tests only): publishes on one run topic.

Usage: intruder.py TOPIC KIND COUNT
KIND: forged_state  - ConsensusState claiming another agent's id, then huge values, then a far-future stamp
      odometry      - plausible Odometry of a robot that is elsewhere
      clock_flood   - /clock messages as fast as it can, for COUNT seconds (a busy peer)
Waits until the topic's subscribers are matched (the flood does not wait), publishes COUNT
messages (10 ms apart) and prints ``sent N``. ROS_DOMAIN_ID comes from the environment.
"""

from __future__ import annotations

import sys
import time

import rclpy
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from swarm_msgs.msg import ConsensusState

QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE
)


def forged_state(k: int) -> ConsensusState:
    msg = ConsensusState()
    msg.header.stamp.sec = 0
    if k % 3 == 0:
        msg.agent_id = 3  # not the agent whose topic this is
    elif k % 3 == 1:
        msg.agent_id = 2
        msg.position_state.x = 1e300
    else:
        msg.agent_id = 2
        msg.header.stamp.sec = 2_000_000_000
    return msg


def odometry(_k: int) -> Odometry:
    msg = Odometry()
    msg.pose.pose.position.x, msg.pose.pose.position.y = 500.0, -500.0
    msg.pose.pose.orientation.w = 1.0
    return msg


def main() -> int:
    topic, kind, count = sys.argv[1], sys.argv[2], int(sys.argv[3])
    rclpy.init()
    node = rclpy.create_node("intruder")
    make, msg_type = {
        "forged_state": (forged_state, ConsensusState),
        "odometry": (odometry, Odometry),
        "clock_flood": (lambda _k: Clock(), Clock),
    }[kind]
    pub = node.create_publisher(msg_type, topic, QOS)
    deadline = time.monotonic() + (0 if kind == "clock_flood" else 30)  # a busy peer does not wait for readers
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    if kind == "clock_flood":
        sent, end = 0, time.monotonic() + count
        while time.monotonic() < end:
            pub.publish(Clock())
            sent += 1
        print(f"sent {sent}", flush=True)
    else:
        for k in range(count):
            pub.publish(make(k))
            time.sleep(0.01)
        print(f"sent {count}", flush=True)
    time.sleep(3.0)  # stay on the graph long enough to be seen
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
