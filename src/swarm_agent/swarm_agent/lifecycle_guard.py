"""A lifecycle node's ChangeState service that answers a transition its state does not allow, instead of dying.

The rclpy of ROS 2 Jazzy (7.1.6) triggers whatever transition a ChangeState request names; rcl_lifecycle
refuses one the current state does not offer, and rclpy raises that refusal (RCLError "Transition is not
registered") out of the executor's spin, which ends the node's process and every node composed in it
(ros2/rclpy#1209; the fix, ros2/rclpy#1319, is not in the Jazzy wheel). One standard service call from any node
on the domain (a bring-up that sends ``configure`` again after a slow answer, ``ros2 lifecycle set``) could kill
an agent. ``guard_change_state`` puts a check in front of the service: a request is triggered only if its
transition (by label if it names one, else by id, as rclpy resolves it) is among the node's available
transitions; any other answers ``success=false``, leaves the state as it is and is logged (throttled).
Transitions the node triggers itself (``trigger_configure`` ...) do not pass through the service.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from lifecycle_msgs.srv import ChangeState
from rclpy.lifecycle import LifecycleNode

from swarm_agent.throttled_log import ThrottledLog

Handler = Callable[[ChangeState.Request, ChangeState.Response], ChangeState.Response]
LOG_THROTTLE_S = 5.0


class GuardedChangeState:
    """The ChangeState handler of ``node``: rclpy's own for an allowed transition, a refusal for any other."""

    def __init__(self, node: LifecycleNode, triggered: Handler):
        self._node, self._triggered = node, triggered
        self.refused = 0  # requests refused so far
        self._log = ThrottledLog(node.get_logger(), LOG_THROTTLE_S)

    def allowed(self, request: ChangeState.Request) -> bool:
        """Whether the current state offers the transition ``request`` names (rclpy: a label wins over the id)."""
        wanted = request.transition
        available: list[tuple[Any, ...]] = self._node._state_machine.available_transitions
        if wanted.label:
            return any(t[1] == wanted.label for t in available)
        return any(t[0] == wanted.id for t in available)

    def __call__(self, request: ChangeState.Request, response: ChangeState.Response) -> ChangeState.Response:
        if self.allowed(request):
            return self._triggered(request, response)
        self.refused += 1
        state_id, state = self._node._state_machine.current_state
        wanted = request.transition
        named = f"{wanted.label!r}" if wanted.label else f"id {wanted.id}"
        self._log.warning(
            "refused",
            f"refused transition {named} in state {state!r} ({self.refused} refused so far): "
            "the state does not allow it; the state is unchanged",
        )
        response.success = False
        return response


def guard_change_state(node: LifecycleNode) -> GuardedChangeState:
    """Put the check in front of ``node``'s ChangeState service (made by LifecycleNode.__init__); the guard."""
    service = node._service_change_state
    guard = GuardedChangeState(node, service.callback)
    service.callback = guard
    return guard
