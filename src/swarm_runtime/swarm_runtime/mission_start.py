"""Starting a mission on real robots: publish mission t = 0 once for the whole swarm.

``scripts/start_mission.sh [--in S]`` publishes the system time (plus S
seconds) on /mission_start (builtin_interfaces/Time, reliable, transient
local) and keeps the node alive until Ctrl-C, so an agent that starts or
restarts later still receives it. In a simulated real-time run the
simulator publishes it at its first step instead. Agents take their mission
time from it, so ``mode: combined`` phases switch at one instant on every
robot (with synchronised clocks: docs/robots.md).
"""

from __future__ import annotations

import argparse
import sys

import rclpy
from builtin_interfaces.msg import Time
from rclpy.node import Node

from swarm_agent import conversions, exit_codes, topics
from swarm_agent.spinning import init_without_signal_handlers, spin_until


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="start_mission", description="Publish the swarm's mission start.")
    parser.add_argument("--in", dest="delay", type=float, default=0.0, help="start this many seconds from now [s]")
    opts = parser.parse_args(args[1:])
    if not 0.0 <= opts.delay <= 3600.0:
        print(f"error: --in {opts.delay}: give a delay between 0 and 3600 s", file=sys.stderr)
        return exit_codes.BAD_INPUT
    stop = init_without_signal_handlers(argv)
    node = Node("mission_start", start_parameter_services=False, enable_rosout=False)
    start = node.get_clock().now().nanoseconds + int(opts.delay * 1e9)
    node.create_publisher(Time, topics.MISSION_START, topics.MISSION_START_QOS).publish(conversions.stamp_from_ns(start))
    print(f"mission start {start / 1e9:.3f} (system time) on {topics.MISSION_START}; Ctrl-C ends it", flush=True)
    spin_until(node, stop)
    return 0


if __name__ == "__main__":
    sys.exit(main())
