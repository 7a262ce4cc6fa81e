"""The agent node's ROS parameters (swarm_agent.agent_node declares each once, with these defaults)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class AgentOptions:
    """The node's ROS parameters (each declared once, with this default), validated together."""

    realtime: bool = False  # act on the wall clock (else lockstep with the simulator)
    max_age_s: float = 0.5  # real time: neighbour data and measurements older than this are missing [s]
    receive_delay_s: float = 0.0  # real time: use a neighbour's state this long after it arrived (models a link) [s]
    expect_recorder: bool = True  # wait for a recorder's subscriptions before the first step
    key_file: str = ""  # the swarm key: sign what it shares and commands, take only signed ones (swarm_agent.signing)

    def problems(self, sim_time: bool) -> str | None:
        """What is wrong with these values (naming the parameter and the fix), or None."""
        if self.realtime and sim_time:
            return "parameter use_sim_time: true in real time; real time follows the system clock (set it false)"
        if not self.max_age_s > 0:
            return f"parameter max_age_s: {self.max_age_s} must be positive [s]"
        if not 0.0 <= self.receive_delay_s <= 10.0 or (self.receive_delay_s and not self.realtime):
            return (
                f"parameter receive_delay_s: {self.receive_delay_s} must be 0..10 s, and is for real time only (it models a link)"
            )
        return None
