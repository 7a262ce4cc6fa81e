"""Several agent nodes in one process (``agent_node MISSION 1 2 3 ...``, as ROS 2 composes nodes in a container: one
context, one executor, each node its own name, namespace, topics and lifecycle), and faults on one of them, as on
one robot (``run_group``).

With ``--fault-control`` the process reads lines on its stdin (the launcher's pipe, swarm_runtime.run_watch):

- ``kill ID``: agent ID's node shuts down (its lifecycle shutdown destroys its publishers, subscriptions and
  timers while it is still spun, as a deactivate does), then leaves the executor and is destroyed: gone from the
  graph, as a killed process. (Removed from the executor first and destroyed, its queued events ran on the
  destroyed handles and the exception ended the whole process: seen in a 50-agent run.)
- ``stop ID``: it leaves the executor and stays on the graph, its callbacks no longer run (a frozen computer);
- ``continue ID``: it rejoins the executor and takes what queued meanwhile (SIGCONT).

The other agents of the process fly on. A line that names no agent of the process, or no action, is logged
and ignored.
"""

from __future__ import annotations

import queue
import sys
import threading
import time
from collections.abc import Callable
from typing import IO, Any, Generic, TypeVar

import rclpy
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from swarm_agent import exit_codes
from swarm_agent.core.errors import ScenarioError
from swarm_agent.spinning import NodeExecutor, StopFlag, spin_until

ACTIONS = ("kill", "stop", "continue")
DRAIN_S = 0.3  # after a node leaves the executor, the events it had queued are run before it is destroyed
AgentNodeT = TypeVar("AgentNodeT", bound=LifecycleNode)


class FaultControl(Generic[AgentNodeT]):
    """Fault lines from ``stream`` (stdin) applied between two spins to ``group``, the process's agent nodes by id.

    ``nodes`` is the list the process spins (spinning.spin_until); a killed node is taken out of it. Without a
    ``stream``, lines come only through ``apply`` (tests/in_process.py: the same kill and stop in one process)."""

    def __init__(self, group: dict[int, AgentNodeT], nodes: list[AgentNodeT], stream: IO[str] | None = sys.stdin):
        self.group, self.nodes = group, nodes
        self.stopped: set[int] = set()
        self.killed: set[int] = set()
        self._lines: queue.SimpleQueue[str] = queue.SimpleQueue()
        if stream is not None:
            threading.Thread(target=self._read, args=(stream,), name="fault_control", daemon=True).start()

    def _read(self, stream: IO[str]) -> None:
        for line in stream:
            self._lines.put(line)

    def __call__(self, executor: NodeExecutor) -> None:
        while not self._lines.empty():
            self.apply(self._lines.get(), executor)

    def apply(self, line: str, executor: NodeExecutor) -> None:
        words = line.split()
        agent = int(words[1]) if len(words) == 2 and words[1].isdigit() else -1
        node = self.group.get(agent)
        if node is None or words[0] not in ACTIONS or agent in self.killed:
            print(f"fault control: ignored {line.strip()!r} (write kill|stop|continue ID of a live agent here)", file=sys.stderr)
            return
        action = words[0]
        if action == "continue":
            if agent in self.stopped:
                self.stopped.discard(agent)
                executor.add_node(node)
        elif action == "stop":
            if agent not in self.stopped:
                executor.remove_node(node)
                self.stopped.add(agent)
                _run_queued(executor)
        else:  # kill
            if agent in self.stopped:  # spun again for its shutdown
                self.stopped.discard(agent)
                executor.add_node(node)
            node.trigger_shutdown()
            _run_queued(executor)
            executor.remove_node(node)
            _run_queued(executor)
            self.killed.add(agent)
            self.nodes.remove(node)
            node.destroy_node()
        print(f"fault control: {action} agent {agent}", file=sys.stderr, flush=True)


def _run_queued(executor: NodeExecutor) -> None:
    """Run what the executor has queued (a removed node's events would otherwise run on a destroyed node)."""
    until = time.monotonic() + DRAIN_S
    while time.monotonic() < until:
        executor.spin_once(timeout_sec=0.0)


def run_group(make_node: Callable[[int], Any], agent_ids: list[int], stop: StopFlag, fault_control: bool) -> int:
    """Make the agent nodes ``make_node(id)`` (swarm_agent.agent_node.AgentNode) of this process, configure and
    activate those with ``autostart`` (the default; else a bring-up does, lifecycle_msgs), spin them until one
    ends the run or a stop signal; the first exit code (exit_codes.BAD_INPUT for a node that cannot be made)."""
    nodes: list[Any] = []
    for agent_id in agent_ids:
        try:
            node = make_node(agent_id)
            nodes.append(node)
            if node.autostart and node.trigger_configure() != TransitionCallbackReturn.SUCCESS:
                raise ScenarioError(node.configure_error or "configure failed")
            if node.autostart:
                node.trigger_activate()
        except ScenarioError as exc:
            print(f"agent {agent_id}: error: {exc}", file=sys.stderr)
            for made in nodes:
                made.destroy_node()
            rclpy.try_shutdown()
            return exit_codes.BAD_INPUT

    def first_exit_code() -> int | None:
        return next((n.exit_code for n in nodes if n.exit_code is not None), None)

    spun = [*nodes]  # (a fault's kill takes a node out of it)
    control = FaultControl({n.config.agent_id: n for n in nodes}, spun) if fault_control else None
    spin_until(spun, stop, done=lambda: first_exit_code() is not None, between=control)
    return first_exit_code() or 0
