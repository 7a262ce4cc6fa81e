"""The agent node's ROS parameters (swarm_agent.agent_node declares each once, with these defaults) and the
command line's flags that set them."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from rclpy.parameter import Parameter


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


def parse_command_line(args: list[str]) -> tuple[str, list[int], list[Parameter], bool] | str:
    """(mission file, agent ids, the flags given as parameter overrides, --fault-control), or what is wrong."""
    parser = argparse.ArgumentParser(prog="agent_node", description="One swarm-seek agent (or several, one node each).")
    parser.add_argument("mission_file", help="a mission file, or a scenario file (its mission is used)")
    parser.add_argument(
        "agent_ids", type=int, nargs="+", metavar="ID", help="the agent's id; several ids run one node each in this process"
    )
    parser.add_argument("--no-recorder", action="store_true", help="parameter expect_recorder:=false")
    parser.add_argument("--realtime", action="store_true", help="parameter realtime:=true")
    parser.add_argument("--max-age", type=float, help="parameter max_age_s: real time, data older than this is missing [s]")
    parser.add_argument("--no-sim-time", action="store_true", help="parameter use_sim_time:=false")
    parser.add_argument(
        "--receive-delay", type=float, help="parameter receive_delay_s: real time, use a neighbour's state this late [s]"
    )
    parser.add_argument("--key", help="parameter key_file: the swarm key (signed messages)")
    parser.add_argument("--managed", action="store_true", help="parameter autostart:=false: a bring-up configures and activates")
    parser.add_argument(
        "--fault-control",
        action="store_true",
        help="read 'kill ID', 'stop ID', 'continue ID' lines on stdin: a fault on one agent of this process (the launcher's)",
    )
    opts = parser.parse_args(args)
    if len(set(opts.agent_ids)) != len(opts.agent_ids):
        return f"agent ids {opts.agent_ids}: each id once"
    overrides = [  # the flags given, as parameters; a flag wins over the same parameter from --ros-args
        Parameter(name, value=value)
        for name, value in (
            ("expect_recorder", False if opts.no_recorder else None),
            ("realtime", True if opts.realtime else None),
            ("max_age_s", opts.max_age),
            ("use_sim_time", False if opts.no_sim_time else None),
            ("receive_delay_s", opts.receive_delay),
            ("key_file", opts.key),
            ("autostart", False if opts.managed else None),
        )
        if value is not None
    ]
    return opts.mission_file, opts.agent_ids, overrides, opts.fault_control
