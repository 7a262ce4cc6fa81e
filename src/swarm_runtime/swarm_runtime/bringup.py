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
from collections.abc import Callable
from functools import partial

import rclpy
from lifecycle_msgs.msg import State, Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState
from rclpy.node import Node
from rclpy.task import Future

from swarm_agent import exit_codes, topics
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Mission, load_mission
from swarm_agent.spinning import init_without_signal_handlers

# (run_plan waits for the ready line as long as these limits add up to)
SERVICE_WAIT_S = 30.0  # for the agents' lifecycle services to be discovered, plus 0.5 s per agent
TRANSITION_LIMIT_S = 30.0  # for every agent to make one transition
RESEND_S = 3.0  # ask an agent again after this long without its answer or its transition event


def change_state_service(mission: Mission, agent_id: int) -> str:
    return f"{topics.namespace(mission, agent_id)}/agent_{agent_id}/change_state"


class BringUp(Node):
    """Lifecycle clients for agents ``ids`` of ``mission``, and the state each one's transition events announced."""

    def __init__(self, mission: Mission, ids: list[int]):
        super().__init__("bringup", start_parameter_services=False, enable_rosout=False)
        self.lifecycle = {i: self.create_client(ChangeState, change_state_service(mission, i)) for i in ids}
        self.announced: dict[int, int] = {}  # agent id -> the State id its newest transition event reached
        for i in ids:
            topic = change_state_service(mission, i).replace("change_state", "transition_event")
            self.create_subscription(TransitionEvent, topic, partial(self._announce, i), 10)

    def _announce(self, agent_id: int, event: TransitionEvent) -> None:
        self.announced[agent_id] = event.goal_state.id

    def spin_for(self, limit_s: float, done: Callable[[], bool]) -> None:
        deadline = time.monotonic() + limit_s
        while not done() and time.monotonic() < deadline:
            rclpy.spin_once(self, timeout_sec=0.05)

    def transition(self, transition_id: int, goal: int, limit_s: float) -> list[int]:
        """Ask every agent for one transition; the ids that did not reach ``goal`` (a lifecycle_msgs State id).

        An agent's state counts from its service's answer or from its transition event: Fast DDS may drop a
        service response whose reader is not matched yet ("failed to send response"), so an agent that neither
        answers nor announces within RESEND_S is asked again (a repeat of a transition it made fails harmlessly).
        """
        reached: set[int] = set()
        asked: dict[int, tuple[float, Future]] = {}

        def progress() -> bool:
            for i, client in self.lifecycle.items():
                if i in reached:
                    continue
                answer = asked[i][1].result() if i in asked and asked[i][1].done() else None
                if (answer is not None and answer.success) or self.announced.get(i) == goal:
                    reached.add(i)
                elif i not in asked or time.monotonic() - asked[i][0] > RESEND_S:
                    request = ChangeState.Request(transition=Transition(id=transition_id))
                    asked[i] = (time.monotonic(), client.call_async(request))
            return len(reached) == len(self.lifecycle)

        self.spin_for(limit_s, progress)
        return sorted(set(self.lifecycle) - reached)

    def run(self) -> str | None:
        """Configure then activate every agent; what went wrong, or None."""
        wait_s = SERVICE_WAIT_S + 0.5 * len(self.lifecycle)
        self.spin_for(wait_s, lambda: all(c.service_is_ready() for c in self.lifecycle.values()))
        unseen = [i for i, c in self.lifecycle.items() if not c.service_is_ready()]
        if unseen:
            return f"agent(s) {unseen} offer no lifecycle service after {wait_s:.0f} s"
        steps = (
            ("configure", Transition.TRANSITION_CONFIGURE, State.PRIMARY_STATE_INACTIVE),
            ("activate", Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_ACTIVE),
        )
        for name, transition_id, goal in steps:
            failed = self.transition(transition_id, goal, TRANSITION_LIMIT_S)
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
    node = BringUp(mission, opts.ids or list(range(1, mission.n_agents + 1)))
    problem = node.run()
    if problem is None:
        print("ready", flush=True)
    else:
        print(f"bringup: error: {problem}", file=sys.stderr, flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if problem is None else 1


if __name__ == "__main__":
    sys.exit(main())
