"""Launching a swarm run: ``scripts/run_swarm.sh [SCENARIO] [--out DIR] [--realtime] ...``.

The run is planned once from the command line (swarm_runtime.run_plan: a bad scenario or option is one error
line, exit 2, nothing started). Then, on a ROS domain of its own (swarm_runtime.run_resources) and
localhost-only discovery, the supervisor (swarm_runtime.supervisor) starts the plan's processes: the recorder
(and waits for its ``ready``), with ``--agent-view`` the agents' view for viewers (swarm_agent.viz_node), with
``--live`` a live view (swarm_runtime.live_view: the run served to Foxglove; its port is checked before
anything starts), neither watched, so they cannot end the run; the agents (one node each; in lockstep by
default split over one process per CPU core, in real time one process each, ``--agents-per-process K``) and
the simulator. It shows a progress line and injects the faults (swarm_runtime.run_watch); when the simulator
finishes it stops the agents and the recorder (SIGINT: the bag is finalised) and writes DIR/run.mcap,
DIR/metadata.yaml, DIR/summary.json, DIR/trajectories.png and DIR/states.png from the bag, and prints the
summary (swarm_runtime.run_results).

Every process it started is stopped, by PID, on every exit path: normal end,
Ctrl-C / SIGTERM (exit 130 / 143; summary.json then covers what ran, ``interrupted: true``), an agent or the recorder that dies
(reported by name, exit 1), a simulator error (its message, exit 1). Children
also get SIGTERM if the launcher itself is killed (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from swarm_agent import exit_codes
from swarm_runtime.run_plan import Placement, PlanRefused, RunPlan, plan_from_arguments
from swarm_runtime.run_resources import DomainLock, LaunchRefused, bag_note, claim_output, disk_note
from swarm_runtime.run_results import print_summary, write_interrupted_summary, write_results
from swarm_runtime.run_watch import Interrupted, RunFaults, agent_name, watch
from swarm_runtime.supervisor import STOP_GRACE_S, Child, ProcessSet, RunError, exit_reason, last_error


def config_file(name: str) -> Path:
    """A file of the package's config/ (Fast DDS profiles): beside the sources (editable install) or in the
    package's share directory (colcon)."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "config", here.parents[3] / "share" / "swarm_runtime" / "config"):
        if (candidate / name).is_file():
            return candidate / name
    raise FileNotFoundError(f"{name} is missing from the swarm_runtime package")


# On loopback a participant finds the others through unicast to the ports of the first 32 participant ids
# (measured: the 40th of 40 processes saw 32 of them); a run of more processes gets a profile whose UDP transport
# tries 120, which costs each participant 0.7 % of a core in announcements (so only those runs have it).
PARTICIPANTS_OF_THE_DEFAULT_PROFILE = 30


def discovery_profile(participants: int = 0) -> Path:
    """The Fast DDS profile with quicker discovery announcements (config/fastdds_discovery.xml), or for a run
    of more than PARTICIPANTS_OF_THE_DEFAULT_PROFILE processes the one whose peers range covers them
    (config/fastdds_discovery_large.xml)."""
    if participants > PARTICIPANTS_OF_THE_DEFAULT_PROFILE:
        return config_file("fastdds_discovery_large.xml")
    return config_file("fastdds_discovery.xml")


def run_environment(domain: int, participants: int = 0) -> dict:
    """The environment of every process of a run on ``domain`` with ``participants`` processes."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    # Each node is one numerical thread on small matrices; BLAS thread pools in ten processes on a
    # few cores only contend (a quadrotor run's start-up, with its H-infinity synthesis, took 3x longer).
    for pool in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(pool, "1")
    if not (env.get("FASTRTPS_DEFAULT_PROFILES_FILE") or env.get("FASTDDS_DEFAULT_PROFILES_FILE")):
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(discovery_profile(participants))
    return env


def run(plan: RunPlan, interrupted: list[int], placement: Placement | None = None) -> tuple[dict, list[dict]]:
    """Start, watch and stop one run in the claimed ``plan.out``; returns the simulator's final progress record
    and the agents lost in real time: [{"id", "time_s", "why"}] (a lost agent ends a lockstep run).
    ``placement`` gives each process's command prefix by name (multihost: ``ip netns exec HOST``)."""
    launched = time.monotonic()
    logs = plan.out / "logs"
    where = placement or (lambda name: [])
    lock = DomainLock(plan.domain_id)
    specs = plan.process_specs(where)
    env = run_environment(lock.domain, len(specs))
    procs = ProcessSet(env, logs, interrupted)
    viewers = ProcessSet(env, logs, interrupted)  # stopped with the rest; their death does not end the run
    final: dict = {}
    lost: list[dict] = []
    try:
        print(
            f"run {plan.scenario.name}: ROS_DOMAIN_ID={lock.domain}, {plan.scenario.n_agents} agents, logs in {logs}", flush=True
        )
        agents: dict[int, Child] = {}
        started: dict[str, Child] = {}
        for spec in specs:
            started[spec.name] = child = (procs if spec.watched else viewers).start(spec)
            if spec.name == "live_view" and plan.live is not None:
                print(plan.live.announcement, flush=True)
            agents |= dict.fromkeys(spec.agent_ids, child)
        recorder, sim = started["recorder"], started["field_server"]

        def restart(agent: int, log_name: str) -> Child:
            return procs.start(plan.agent_spec([agent], where, log_name, managed=False))

        faults = RunFaults(list(plan.faults), agents, restart, lost, survive=plan.realtime) if plan.records_faults else None
        final = watch(sim, procs, faults, launched)
        (logs / "progress.json").write_text(json.dumps(final, indent=2) + "\n")  # the simulator's final report
        _stop_after_the_last_step(procs, sim, recorder, agents)
    except OSError as exc:  # a log or report the launcher writes itself (a full disk, say)
        raise RunError(f"cannot write {exc.filename or plan.out}: {exc.strerror}") from None
    finally:
        procs.stop_all()
        viewers.stop_all()
        lock.release()
    return final, lost


def _stop_after_the_last_step(procs: ProcessSet, sim: Child, recorder: Child, agents: dict[int, Child]) -> None:
    """Stop the agents and the recorder (its bag is finalised), then check every one ended cleanly."""
    running = [c for c in {id(c): c for c in agents.values()}.values() if c.process.poll() is None]
    killed = procs.stop(running + [recorder])
    try:
        code = sim.process.wait(timeout=STOP_GRACE_S)
    except subprocess.TimeoutExpired:
        code = None
    if code != 0:
        raise RunError(f"the simulator did not end cleanly after its last step: {last_error(sim.log_path) or code}")
    for c in running + [recorder]:
        if c in killed and c is not recorder:  # the run is complete; an agent slow to exit loses nothing
            print(f"warning: {agent_name(c)} did not exit within {STOP_GRACE_S:.0f} s of SIGINT and was killed", file=sys.stderr)
            continue
        if c.process.returncode not in (0, -signal.SIGINT):
            raise RunError(f"{agent_name(c)} {exit_reason(c.process.returncode)} while stopping; see {c.log_path}")


def main(argv: list[str] | None = None) -> int:
    return launch(argv)[0]


def launch(argv: list[str] | None = None, placement: Placement | None = None) -> tuple[int, Path | None]:
    """The launcher's command line: (exit code, the output directory once claimed)."""
    try:
        plan = plan_from_arguments(argv)
    except PlanRefused as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT, None
    out = plan.out
    try:
        bag = claim_output(out)
    except LaunchRefused as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT, None

    interrupted: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda number, _frame: interrupted.append(number))
    started = time.monotonic()
    try:
        final, lost = run(plan, interrupted, placement)
    except KeyboardInterrupt as stop:  # every process is stopped (the recorder finished the bag): what ran
        progress = stop.progress if isinstance(stop, Interrupted) else {}
        summary = write_interrupted_summary(plan.scenario, out, progress)
        recorded = f"{summary['steps_recorded']} of {summary['steps_planned']} steps in summary.json (interrupted: true)"
        print(f"\ninterrupted: every process stopped; {recorded}; {bag_note(bag)}", file=sys.stderr)
        return 128 + interrupted[0], out
    except LaunchRefused as exc:
        bag_note(bag)
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT, out
    except RunError as exc:
        print(f"\nerror: {exc}{disk_note(out)}. Every process was stopped; {bag_note(bag)}", file=sys.stderr)
        return exit_codes.FAILED, out
    try:
        restarted = [{"id": f.agent, "time_s": f.at_s} for f in plan.faults if f.kind == "restart"]
        fault_record: dict = {"faults": [f.as_dict() for f in plan.faults], "agents_lost": lost, "agents_rejoined": restarted}
        fault_record |= {"receive_delay_s": plan.receive_delay_s} if plan.receive_delay_s else {}
        faults = fault_record if plan.records_faults else None
        summary = write_results(plan.scenario, out, final, figures=plan.figures, faults=faults, realtime=plan.realtime)
    except RunError as exc:
        print(f"\nerror: {exc}; see {out / 'run.mcap'}", file=sys.stderr)
        return exit_codes.FAILED, out
    except OSError as exc:
        print(f"\nerror: writing the results to {out}: {exc.strerror} ({exc.filename or out}); the bag is {bag}", file=sys.stderr)
        return exit_codes.FAILED, out
    print_summary(plan.scenario, out, summary, final, time.monotonic() - started, plan.figures)
    return 0, out


if __name__ == "__main__":
    sys.exit(main())
