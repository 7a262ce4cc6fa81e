"""Issuing a swarm command from a shell: ``scripts/swarm_cmd.sh seek | track PSI | pause | resume | abort``.

A swarm command (swarm_msgs/MissionCommand, core.swarm_command) goes to every agent on /mission_command. The
commander takes the swarm's mission time from /mission_start (real time) or /clock (lockstep), numbers its
command one above the newest it hears on /mission_command (the agents relay every command, transient local,
so a second commander's command preempts the first's), sets the switch instant a lead time ahead, publishes
and waits until its readers acknowledged it. It is not in the control loop: once the agents hold the
command it may go (they fly on with it). Uses the caller's ROS_DOMAIN_ID and discovery, as the agents do.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from builtin_interfaces.msg import Time
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from swarm_agent import conversions, exit_codes, topics
from swarm_agent.core.scenario import COMMAND_KINDS, SwarmCommand
from swarm_agent.spinning import init_without_signal_handlers
from swarm_msgs.msg import MissionCommand

DEFAULT_LEAD_S = 0.5  # from issue to switch: time for every agent to hear it [s]
HEAR_TIMEOUT_S = 10.0  # to hear the swarm's mission time


class Commander(Node):
    """Hears the swarm's mission time and its newest command; ``issue`` sends the next one."""

    def __init__(self, context: Context | None = None, name: str = "swarm_cmd"):
        super().__init__(name, start_parameter_services=False, enable_rosout=False, context=context)
        self._start_ns: int | None = None  # real time: mission t = 0 on the system clock
        self._sim_ns: int | None = None  # lockstep: the newest /clock
        self.newest = 0
        self.create_subscription(Time, topics.MISSION_START, self._on_start, topics.MISSION_START_QOS)
        self.create_subscription(Clock, topics.CLOCK, self._on_clock, topics.CLOCK_QOS)
        self.create_subscription(MissionCommand, topics.MISSION_COMMAND, self._on_command, topics.MISSION_COMMAND_QOS)
        self.publisher = self.create_publisher(MissionCommand, topics.MISSION_COMMAND, topics.MISSION_COMMAND_QOS)

    def _on_start(self, msg: Time) -> None:
        self._start_ns = conversions.ns_from_stamp(msg)

    def _on_clock(self, msg: Clock) -> None:
        self._sim_ns = conversions.ns_from_stamp(msg.clock)

    def _on_command(self, msg: MissionCommand) -> None:
        self.newest = max(self.newest, msg.sequence)

    def mission_time(self) -> float | None:
        """The swarm's mission time now [s], None before it is heard."""
        if self._sim_ns is not None:
            return self._sim_ns / 1e9
        if self._start_ns is not None:
            return (time.time_ns() - self._start_ns) / 1e9
        return None

    def issue(self, kind: str, psi_ref: float | None = None, lead_s: float = DEFAULT_LEAD_S) -> SwarmCommand:
        """Publish the next command, switching ``lead_s`` from now (the mission time must be known)."""
        now = self.mission_time()
        if now is None:
            raise RuntimeError("the swarm's mission time is not known yet")
        command = SwarmCommand(self.newest + 1, kind, max(0.0, now) + lead_s, psi_ref)
        self.newest = command.sequence
        self.publisher.publish(conversions.mission_command(command))
        return command


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="swarm_cmd.sh", description=__doc__.splitlines()[0])
    parser.add_argument("kind", choices=COMMAND_KINDS)
    parser.add_argument("psi_ref", nargs="?", type=float, help="track: the level to track")
    parser.add_argument("--lead", type=float, default=DEFAULT_LEAD_S, help="seconds from now to the switch [s]")
    opts = parser.parse_args(args[1:])
    if (opts.kind == "track") != (opts.psi_ref is not None):
        parser.error("track takes the level PSI (swarm_cmd.sh track 1.0); the other commands take none")
    if not 0.0 <= opts.lead <= 60.0:
        parser.error(f"--lead {opts.lead}: give 0..60 s")
    init_without_signal_handlers(argv)
    node = Commander()
    deadline = time.monotonic() + HEAR_TIMEOUT_S
    while node.mission_time() is None and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    if node.mission_time() is None:
        print(
            f"error: no swarm heard within {HEAR_TIMEOUT_S:.0f} s (neither {topics.MISSION_START} nor {topics.CLOCK}); "
            "is ROS_DOMAIN_ID the swarm's?",
            file=sys.stderr,
        )
        return exit_codes.BAD_INPUT
    settle = time.monotonic() + 1.0  # the relays' history: the newest sequence so far
    while time.monotonic() < settle:
        rclpy.spin_once(node, timeout_sec=0.1)
    command = node.issue(opts.kind, opts.psi_ref, opts.lead)
    acked = node.publisher.wait_for_all_acked(Duration(seconds=5.0))
    readers = node.publisher.get_subscription_count()
    level = f" psi_ref {command.psi_ref:g}" if command.psi_ref is not None else ""
    print(
        f"swarm command {command.sequence}: {command.kind}{level} at mission t = {command.switch_s:.2f} s, "
        f"{'acknowledged by' if acked else 'not yet acknowledged by all of'} {readers} reader(s)",
        flush=True,
    )
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if readers else 1


if __name__ == "__main__":
    sys.exit(main())
