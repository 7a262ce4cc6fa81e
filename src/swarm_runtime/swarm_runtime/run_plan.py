"""A run, planned once from the launcher's command line: one frozen RunPlan (validated: a bad one is refused
before anything starts, with one line naming the option or the scenario's key), and the processes it is made
of, as specifications the supervisor starts (swarm_runtime.supervisor)."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Scenario, load_mission, load_scenario
from swarm_agent.core.scenario.checks import check_run_mode, mission_differences
from swarm_agent.signing import KeyFileError, read_key
from swarm_runtime import live_address
from swarm_runtime.bringup import wait_limit_s as bringup_limit_s
from swarm_runtime.faults import Fault, FaultError, parse_fault
from swarm_runtime.live_address import LiveAddress
from swarm_runtime.supervisor import ProcessSpec

Placement = Callable[[str], list[str]]  # a process's command prefix by its name (multihost: ip netns exec HOST)


class PlanRefused(ValueError):
    """The command line does not make a run (exit 2); the message names the option or the key and the fix."""


@dataclass(frozen=True)
class RunPlan:
    scenario: Scenario
    scenario_path: Path
    out: Path
    mission_path: Path | None = None  # the agents read it (as robots do), else the scenario file
    realtime: bool = False
    domain_id: int | None = None  # None: a free one
    step_timeout_s: float = 10.0
    sim_time: bool = True  # lockstep: the nodes run with use_sim_time under the simulator's /clock
    faults: tuple[Fault, ...] = ()
    receive_delay_s: float = 0.0
    agents_per_process: int = 1
    live: LiveAddress | None = None
    agent_view: bool = False
    figures: bool = True
    key_path: Path | None = None  # the swarm key: agents and simulator sign and verify (swarm_agent.signing)
    mission_server: bool = False  # also serve the mission action (swarm_runtime.mission_server)

    @property
    def key_options(self) -> list[str]:
        return ["--key", str(self.key_path)] if self.key_path else []

    @property
    def agent_source(self) -> Path:
        return self.mission_path or self.scenario_path

    @property
    def records_faults(self) -> bool:
        """The summary carries the faults and the agents lost (real time, or a run with --fault)."""
        return self.realtime or bool(self.faults)

    def agent_spec(self, ids: list[int], placement: Placement, log_name: str | None = None, managed: bool = True) -> ProcessSpec:
        """One process for the agents ``ids`` (one node each): 'agent_3' alone, 'agents_1-4' as a group; ``managed``:
        they wait unconfigured for the bring-up (a restarted agent configures and activates itself)."""
        name = f"agent_{ids[0]}" if len(ids) == 1 else f"agents_{ids[0]}-{ids[-1]}"
        options = ["--realtime"] if self.realtime else []
        options += ["--managed"] if managed else []
        control = bool(self.faults) and len(ids) > 1  # a fault acts on one agent of the group (swarm_agent.agent_group)
        options += ["--fault-control"] if control else []
        options += ["--receive-delay", repr(self.receive_delay_s)] if self.receive_delay_s else []
        options += self.key_options
        # ROS convention: under a simulator's /clock the nodes run with use_sim_time (lockstep; agents only read stamps).
        options += ["--ros-args", "-p", "use_sim_time:=true"] if self.sim_time and not self.realtime else []
        argv = [sys.executable, "-m", "swarm_agent.agent_node", str(self.agent_source), *map(str, ids), *options]
        return ProcessSpec(name, (*placement(name), *argv), log_name or f"{name}.log", agent_ids=tuple(ids), control_pipe=control)

    def process_specs(self, placement: Placement) -> list[ProcessSpec]:
        """The run's processes in start order: the recorder (ready once it subscribes), the viewers (not
        watched), the agents (managed), the bring-up that configures and activates them (ready once they are
        active), then the simulator (whose progress lines the launcher reads)."""
        py, mode = sys.executable, ["--realtime"] if self.realtime else []
        recorder = [py, "-m", "swarm_runtime.recorder_node", str(self.scenario_path), str(self.out / "run.mcap"), *mode]
        recorder += [f"--fault={f.label()}" for f in self.faults]
        specs = [ProcessSpec("recorder", (*placement("recorder"), *recorder), "recorder.log", "ready", stdout_pipe=True)]
        if self.agent_view:  # the agents' own view (swarm_agent.viz_node), as beside robots
            viz = [py, "-m", "swarm_agent.viz_node", str(self.agent_source)]
            viz += ["--ros-args", "-p", "use_sim_time:=true"] if self.sim_time and not self.realtime else []
            specs.append(ProcessSpec("swarm_viz", (*placement("swarm_viz"), *viz), "swarm_viz.log", watched=False))
        if self.live is not None:
            view = self.live.view_command(str(self.scenario_path), self.realtime)
            specs.append(ProcessSpec("live_view", tuple(view), "live_view.log", "ready", stdout_pipe=True, watched=False))
        if self.mission_server:
            server = [py, "-m", "swarm_runtime.mission_server", str(self.agent_source), *self.key_options]
            specs.append(
                ProcessSpec("mission_server", (*placement("mission_server"), *server), "mission_server.log", watched=False)
            )
        ids = list(range(1, self.scenario.n_agents + 1))
        per = self.agents_per_process
        specs += [self.agent_spec(ids[k : k + per], placement) for k in range(0, len(ids), per)]
        bringup = (*placement("bringup"), py, "-m", "swarm_runtime.bringup", str(self.agent_source))
        wait_s = bringup_limit_s(self.scenario.n_agents) + 10.0  # its own limits, and its start
        specs.append(
            ProcessSpec("bringup", bringup, "bringup.log", "ready", stdout_pipe=True, watched=False, ready_timeout_s=wait_s)
        )
        simulator = [py, "-m", "field_server.simulator_node", str(self.scenario_path), "--step-timeout", str(self.step_timeout_s)]
        simulator += self.key_options
        specs.append(
            ProcessSpec("field_server", (*placement("field_server"), *simulator, *mode), "field_server.log", stdout_pipe=True)
        )
        return specs


# Real time: up to this many agents run one per process, as each robot runs its own; a larger swarm is composed into
# REALTIME_PROCESSES_PER_CORE processes per core. Measured on 2 cores, 50 agents at 20 Hz: one per process (50
# processes) took 198 s to start and kept a factor of 0.30; 5 per process (10 processes) 0.88-0.95, p99 162-249
# ms; 10 (5 processes) 0.993-0.999, missed 0-0.1 %, p99 136-189 ms; 25 (2 processes) 0.94, missed 27 %.
REALTIME_ONE_EACH_UP_TO = 10
REALTIME_PROCESSES_PER_CORE = 2.5


def default_agents_per_process(n_agents: int, realtime: bool, faults: bool) -> int:
    """Lockstep: the agents split evenly over the CPU cores, one process per core (measured on 2 cores, 7 agents:
    60-75 steps/s one per process, 116-131 four per process, 95 all seven in one; 20 agents: 23, 39 with four,
    53 with ten, 33 with twenty; docs/design.md); with faults one per process (a lost agent ends a lockstep run
    anyway). Real time: one per process up to REALTIME_ONE_EACH_UP_TO agents, else split evenly over
    REALTIME_PROCESSES_PER_CORE processes per core (a fault then acts on one agent of its process,
    swarm_agent.agent_group)."""
    cores = os.cpu_count() or 1
    if realtime:
        if n_agents <= REALTIME_ONE_EACH_UP_TO:
            return 1
        return math.ceil(n_agents / max(1, round(REALTIME_PROCESSES_PER_CORE * cores)))
    return 1 if faults else math.ceil(n_agents / cores)


def argument_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="run_swarm.sh", description="Run a swarm: simulator, agents (one node each), recorder.")
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", help="output directory (default runs/<scenario>/<date-time>)")
    parser.add_argument("--realtime", action="store_true", help="integrate against the wall clock instead of lockstep")
    parser.add_argument("--domain-id", type=int, help="ROS_DOMAIN_ID to use (default: a free one in 10..100)")
    parser.add_argument("--step-timeout", type=float, default=10.0, help="lockstep: seconds to wait for an agent's command")
    parser.add_argument(
        "--no-sim-time",
        action="store_true",
        help="agents do not subscribe to /clock (about 20%% more steps/s; logs show wall time)",
    )
    parser.add_argument("--no-figures", action="store_true", help="skip trajectories.png and states.png (batch jobs)")
    parser.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="FAULT",
        help="inject a fault: kill:AGENT@T, stop:AGENT@T+D (SIGSTOP for D s), restart:AGENT@T (docs/robots.md)",
    )
    parser.add_argument(
        "--agents-per-process",
        type=int,
        metavar="K",
        help="run K agents (one node each) per process (default: lockstep, the agents split over the CPU cores "
        "(fastest measured); real time, 1, as on robots, so faults act per agent)",
    )
    parser.add_argument(
        "--delay",
        type=float,
        default=0.0,
        metavar="S",
        help="real time: each agent uses a neighbour's state S seconds after it arrived (a link's delay; docs/robots.md)",
    )
    parser.add_argument(
        "--mission",
        metavar="FILE",
        help="the agents read this mission file, as robots do; it must be the scenario's mission (names may differ)",
    )
    parser.add_argument(
        "--agent-view",
        action="store_true",
        help="also run the agents' view (swarm_viz: formation targets, gradient arrows; about 10%% fewer steps/s)",
    )
    parser.add_argument("--key", metavar="FILE", help="the swarm key: signed states and commands (docs/topics.md)")
    parser.add_argument(
        "--mission-server", action="store_true", help="also serve the mission action and services (docs/robots.md)"
    )
    live_address.add_arguments(parser, "the run")
    return parser


def plan_from_arguments(argv: list[str] | None) -> RunPlan:
    """The run the command line asks for, validated; raises PlanRefused."""
    opts = argument_parser().parse_args(argv)
    path = Path(opts.scenario).resolve()
    mission_path = Path(opts.mission).resolve() if opts.mission else None
    try:
        scenario = load_scenario(path)
        check_run_mode(scenario.mission, opts.realtime)
        if mission_path is not None:
            differences = mission_differences(load_mission(mission_path), scenario.mission)
            if differences:
                raise ScenarioError(
                    f"{mission_path}: this mission differs from the one of {path} in {', '.join(differences)}; "
                    "the simulator and the recorder describe the scenario's mission, so the agents must fly the same"
                )
        faults = tuple(parse_fault(text, scenario.n_agents, scenario.world.duration_s) for text in opts.fault)
        per_process = opts.agents_per_process or default_agents_per_process(scenario.n_agents, opts.realtime, bool(faults))
        if not 1 <= per_process <= scenario.n_agents:
            raise ScenarioError(f"--agents-per-process {per_process}: between 1 and the {scenario.n_agents} agents")
        if opts.delay and not (opts.realtime and 0.0 < opts.delay <= 10.0):
            raise ScenarioError(f"--delay {opts.delay:g}: a delay of 0..10 s, in real time only (--realtime)")
        live = live_address.from_arguments(opts)
        if live is not None and (problem := live.problem()):
            raise ScenarioError(problem)
        key_path = Path(opts.key).resolve() if opts.key else None
        if key_path is not None:
            read_key(key_path)
    except (ScenarioError, FaultError, KeyFileError) as exc:
        raise PlanRefused(str(exc)) from None
    return RunPlan(
        scenario=scenario,
        scenario_path=path,
        out=Path(opts.out) if opts.out else Path("runs") / path.stem / time.strftime("%Y%m%d-%H%M%S"),
        mission_path=mission_path,
        realtime=opts.realtime,
        domain_id=opts.domain_id,
        step_timeout_s=opts.step_timeout,
        sim_time=not opts.no_sim_time,
        faults=faults,
        receive_delay_s=opts.delay,
        agents_per_process=per_process,
        live=live,
        agent_view=opts.agent_view,
        figures=not opts.no_figures,
        key_path=key_path,
        mission_server=opts.mission_server,
    )
