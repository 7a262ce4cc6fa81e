"""Bringing a swarm's managed agents up: configure every agent, then activate every agent.

``python -m swarm_runtime.bringup MISSION_FILE [ID ...]``: the launcher runs it after the agent processes
(started ``--managed``, so they wait unconfigured); a robot's own bring-up can do the same, or call the
standard lifecycle_msgs services itself (``/agent_<i>/agent_<i>/change_state``). Prints ``ready`` once every
agent is active; exit 1 naming the agents that are not. Uses the caller's ROS_DOMAIN_ID and discovery.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from rclpy.client import Client
from rclpy.node import Node

from swarm_agent import exit_codes, topics
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Mission, load_mission
from swarm_agent.spinning import init_without_signal_handlers

SERVICE_WAIT_S = 30.0  # for the agents' lifecycle services to be discovered, plus 0.5 s per agent


def change_state_service(mission: Mission, agent_id: int) -> str:
    return f"{topics.namespace(mission, agent_id)}/agent_{agent_id}/change_state"


def transition(node: Node, clients: dict[int, Client], transition_id: int, limit_s: float) -> list[int]:
    """Ask every agent for one transition at once; the ids that did not succeed."""
    futures = {i: c.call_async(ChangeState.Request(transition=Transition(id=transition_id))) for i, c in clients.items()}
    deadline = time.monotonic() + limit_s
    while not all(f.done() for f in futures.values()) and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    return [i for i, f in futures.items() if not (f.done() and f.result() is not None and f.result().success)]


def bring_up(node: Node, mission: Mission, ids: list[int]) -> str | None:
    """Configure then activate agents ``ids``; what went wrong, or None."""
    clients = {i: node.create_client(ChangeState, change_state_service(mission, i)) for i in ids}
    wait_s = SERVICE_WAIT_S + 0.5 * len(ids)
    deadline = time.monotonic() + wait_s
    while not all(c.service_is_ready() for c in clients.values()) and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    unseen = [i for i, c in clients.items() if not c.service_is_ready()]
    if unseen:
        return f"agent(s) {unseen} offer no lifecycle service after {wait_s:.0f} s"
    for name, transition_id in (("configure", Transition.TRANSITION_CONFIGURE), ("activate", Transition.TRANSITION_ACTIVATE)):
        failed = transition(node, clients, transition_id, 30.0)
        if failed:
            return f"agent(s) {failed} did not {name} (see their logs)"
    return None


def main(argv: list[str] | None = None) -> int:
    args = rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)
    parser = argparse.ArgumentParser(prog="bringup", description=__doc__.splitlines()[0])
    parser.add_argument("mission_file")
    parser.add_argument("ids", type=int, nargs="*", help="the agents (default: all of the mission's)")
    opts = parser.parse_args(args[1:])
    try:
        mission = load_mission(opts.mission_file)
    except ScenarioError as exc:
        print(f"bringup: error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    init_without_signal_handlers(argv)
    node = Node("bringup", start_parameter_services=False, enable_rosout=False)
    problem = bring_up(node, mission, opts.ids or list(range(1, mission.n_agents + 1)))
    if problem is None:
        print("ready", flush=True)
    else:
        print(f"bringup: error: {problem}", file=sys.stderr, flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if problem is None else 1


if __name__ == "__main__":
    sys.exit(main())
