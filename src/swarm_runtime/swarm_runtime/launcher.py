"""Launching a swarm run: ``scripts/run_swarm.sh [SCENARIO] [--out DIR] [--realtime] ...``.

Validates the scenario first (a bad one: one error line, exit 2, nothing
started). Then, on a ROS domain of its own and localhost-only discovery, it
starts the recorder (and waits for its ``ready``), the agents (one node each;
in lockstep by default split over one process per CPU core, in real time one
process each, ``--agents-per-process K``) and the simulator, with
``--agent-view`` the agents' view for viewers (swarm_agent.viz_node), with ``--live``
also a live view (swarm_runtime.live_view: the run served to Foxglove; its
port is checked before anything starts, and it is not watched, so it cannot
end the run); shows a progress line; when the simulator finishes it stops
the agents and the recorder (SIGINT: the bag is finalised) and writes
DIR/run.mcap, DIR/metadata.yaml, DIR/summary.json, DIR/trajectories.png and
DIR/states.png from the bag, and prints the summary.

Every process it started is stopped, by PID, on every exit path: normal end,
Ctrl-C / SIGTERM (exit 130 / 143), an agent or the recorder that dies
(reported by name, exit 1), a simulator error (its message, exit 1). Children
also get SIGTERM if the launcher itself is killed (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import argparse
import ctypes
import fcntl
import json
import math
import os
import selectors
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from swarm_agent import exit_codes
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import Scenario, load_mission, load_scenario
from swarm_agent.core.scenario.checks import check_run_mode, mission_differences
from swarm_runtime import live_address
from swarm_runtime.faults import Action, Fault, FaultError, parse_fault, schedule
from swarm_runtime.live_address import LiveAddress

DOMAIN_IDS = range(10, 101)  # ROS_DOMAIN_IDs the launcher picks from (0..101 are safe with default ports)
READY_TIMEOUT_S = 60.0
STOP_GRACE_S = 10.0
PR_SET_PDEATHSIG = 1


class RunError(RuntimeError):
    """The run failed; the message says which process and why."""


class LaunchRefused(RuntimeError):
    """Nothing was started: bad input or a resource another run holds (exit 2)."""


def _die_with_parent() -> None:
    """In the child, before exec: get SIGTERM when the launcher dies (Linux)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


@dataclass
class Child:
    name: str
    process: subprocess.Popen
    log: IO
    log_path: Path

    @property
    def stdout(self) -> IO:
        if self.process.stdout is None:
            raise RuntimeError(f"{self.name} was started without a stdout pipe")
        return self.process.stdout


@dataclass
class ProcessSet:
    """The processes of one run; ``stop_all`` ends every one of them."""

    children: list[Child] = field(default_factory=list)

    def start(self, name: str, argv: list[str], env: dict, log_path: Path, stdout_pipe: bool = False) -> Child:
        log = open(log_path, "w")  # noqa: SIM115 - closed in stop_all
        process = subprocess.Popen(
            argv,
            env=env,
            stdout=subprocess.PIPE if stdout_pipe else log,
            stderr=log,
            stdin=subprocess.DEVNULL,
            text=True,
            preexec_fn=_die_with_parent,
        )
        child = Child(name, process, log, log_path)
        self.children.append(child)
        return child

    def first_dead(self, known: list[Child] | None = None) -> Child | None:
        """A child that has exited and is not among the ``known`` dead."""
        return next((c for c in self.children if c.process.poll() is not None and c not in (known or [])), None)

    def stop(self, children: list[Child]) -> list[Child]:
        """SIGCONT (in case it was stopped) and SIGINT; SIGKILL whoever is left after the grace period.

        Returns the children that had to be killed.
        """
        for c in children:
            if c.process.poll() is None:
                c.process.send_signal(signal.SIGCONT)
                c.process.send_signal(signal.SIGINT)
        deadline = time.monotonic() + STOP_GRACE_S
        killed = []
        for c in children:
            try:
                c.process.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                c.process.kill()
                c.process.wait()
                killed.append(c)
        return killed

    def stop_all(self) -> None:
        self.stop(self.children)
        for c in self.children:
            if c.process.stdout:
                c.process.stdout.close()
            c.log.close()


def lock_directory() -> Path:
    """Where the domain locks live: a directory only this user can write.

    ``$XDG_RUNTIME_DIR/swarm-seek``, else ``$XDG_CACHE_HOME`` (or ``~/.cache``) ``/swarm-seek/locks``;
    never the shared /tmp, where another user could hold or plant the lock files."""
    runtime = os.environ.get("XDG_RUNTIME_DIR")
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    directory = Path(runtime) / "swarm-seek" if runtime else cache / "swarm-seek" / "locks"
    try:
        directory.mkdir(parents=True, exist_ok=True, mode=0o700)
        info = os.lstat(directory)
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.getuid():
            raise LaunchRefused(f"{directory}: the domain-lock directory is not a directory of yours; remove it")
        if info.st_mode & 0o077:
            os.chmod(directory, 0o700)
    except OSError as exc:
        raise LaunchRefused(f"{directory}: cannot use it for the domain locks: {exc.strerror}") from exc
    return directory


class DomainLock:
    """Holds a ROS_DOMAIN_ID for this run so that concurrent runs never share one."""

    def __init__(self, requested: int | None):
        self.fd: int | None = None
        directory = lock_directory()
        candidates = [requested] if requested is not None else list(DOMAIN_IDS)
        start = os.getpid() % len(candidates)
        for domain in candidates[start:] + candidates[:start]:
            path = directory / f"domain-{domain}.lock"
            try:  # no O_TRUNC, and never through a link
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600)
            except OSError as exc:
                raise LaunchRefused(f"{path}: cannot open the domain lock: {exc.strerror}") from exc
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                continue
            self.fd, self.domain = fd, domain
            return
        raise LaunchRefused(
            f"ROS_DOMAIN_ID {requested} is in use by another swarm-seek run (choose another --domain-id)"
            if requested is not None
            else f"every ROS_DOMAIN_ID in {DOMAIN_IDS.start}..{DOMAIN_IDS.stop - 1} is in use by other swarm-seek runs"
        )

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def claim_output(out: Path) -> Path:
    """Create DIR and DIR/run.mcap exclusively, before anything starts; returns the bag path.

    A second launch with the same --out (or a DIR holding a bag already) is refused here, so two
    runs never write one bag. The recorder then writes into the claimed file."""
    bag = out / "run.mcap"
    try:
        out.mkdir(parents=True, exist_ok=True)
        os.close(os.open(bag, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644))
        (out / "logs").mkdir(exist_ok=True)
    except FileExistsError as exc:
        if Path(exc.filename or "") == bag:
            raise LaunchRefused(f"{bag} exists already (an earlier run, or one running now): choose another --out") from exc
        raise LaunchRefused(f"--out {out}: {exc.filename} is a file, not a directory") from exc
    except OSError as exc:
        raise LaunchRefused(f"--out {out}: cannot write there ({exc.filename}: {exc.strerror})") from exc
    return bag


def disk_note(out: Path) -> str:
    """A remark when the disk holding ``out`` is full (children's own error lines may not have reached their logs)."""
    try:
        info = os.statvfs(out)
    except OSError:
        return ""
    return f"; the disk holding {out} is full (no space left on device)" if info.f_bavail * info.f_frsize < 2**16 else ""


def bag_note(bag: Path) -> str:
    """What the user can look at after a failed or interrupted run."""
    from swarm_runtime.bag_reader import UNFINISHED, BagError, bag_status

    if bag.is_file() and bag.stat().st_size > 0:
        try:
            unfinished = bag_status(bag) == UNFINISHED
        except BagError:
            return f"{bag} is not a readable bag"
        if unfinished:
            return f"the bag so far is {bag}, unfinished (scripts/repair_bag.sh {bag} finishes it)"
        return f"the bag so far is {bag}"
    bag.unlink(missing_ok=True)  # the empty claim: nothing was recorded
    return "no bag was written"


def _agent_name(child: Child) -> str:
    return child.name.replace("_", " ")


def _exit_reason(code: int) -> str:
    return f"was killed by signal {signal.Signals(-code).name}" if code < 0 else f"exited with code {code}"


class Progress:
    """The live progress line: sim time, distance to source, real-time factor."""

    def __init__(self, stream: IO):
        self.stream, self.tty = stream, stream.isatty()
        self._last_print = 0.0

    def show(self, p: dict) -> None:
        rtf = p.get("realtime_factor") or 0.0
        distance = f"distance to source {p['distance']:7.2f} m" if p.get("distance") is not None else "no source"
        text = (
            f"t = {p['t']:7.1f} / {p['duration']:.0f} s   {distance}   "
            f"{rtf:5.2f}x real time   {p.get('steps_per_s') or 0:6.1f} steps/s"
        )
        if self.tty:
            self.stream.write("\r" + text)
            self.stream.flush()
        elif time.monotonic() - self._last_print > 5.0 or p.get("final"):
            self._last_print = time.monotonic()
            print(text, file=self.stream, flush=True)

    def done(self) -> None:
        if self.tty:
            self.stream.write("\n")


def run(
    scenario: Scenario,
    scenario_path: Path,
    out: Path,
    realtime: bool,
    domain: int | None,
    step_timeout: float,
    sim_time: bool,
    interrupted: list[int],
    mission_path: Path | None = None,
    faults: list[Fault] | None = None,
    placement: Callable[[str], list[str]] | None = None,
    receive_delay_s: float = 0.0,
    agents_per_process: int = 1,
    live: LiveAddress | None = None,
    agent_view: bool = False,
) -> tuple[dict, list[dict]]:
    """Start, watch and stop one run in the claimed ``out``; returns the simulator's final progress record.

    The agents read ``mission_path`` if given (a mission file, as on robots), else the scenario file.
    Also returns the agents lost in real time: [{"id", "time_s", "why"}] (a lost agent ends a lockstep run).
    ``placement`` gives each process's command prefix by name (multihost: ``ip netns exec HOST``).
    With ``live`` a live view serves the run to Foxglove, with ``agent_view`` the agents' view runs beside them;
    neither is watched: if one fails the run goes on."""
    launched = time.monotonic()
    logs = out / "logs"
    lock = DomainLock(domain)
    env = dict(os.environ, ROS_DOMAIN_ID=str(lock.domain), PYTHONUNBUFFERED="1")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    # Each node is one numerical thread on small matrices; BLAS thread pools in ten processes on a
    # few cores only contend (a quadrotor run's start-up, with its H-infinity synthesis, took 3x longer).
    for pool in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(pool, "1")
    if not (env.get("FASTRTPS_DEFAULT_PROFILES_FILE") or env.get("FASTDDS_DEFAULT_PROFILES_FILE")):
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(discovery_profile())
    py = sys.executable
    procs = ProcessSet()
    viewers = ProcessSet()  # the agents' view and the live view: stopped with the rest; their death does not end the run
    where = placement or (lambda name: [])
    mode = ["--realtime"] if realtime else []
    # ROS convention: under a simulator's /clock the nodes run with use_sim_time (lockstep; the agents only read stamps).
    agent_options = mode + (["--receive-delay", repr(receive_delay_s)] if receive_delay_s else [])
    agent_options += ["--ros-args", "-p", "use_sim_time:=true"] if sim_time and not realtime else []
    final: dict = {}
    lost: list[dict] = []
    faults = faults or []
    try:
        print(f"run {scenario.name}: ROS_DOMAIN_ID={lock.domain}, {scenario.n_agents} agents, logs in {logs}", flush=True)
        recorder = procs.start(
            "recorder",
            where("recorder")
            + [py, "-m", "swarm_runtime.recorder_node", str(scenario_path), str(out / "run.mcap")]
            + mode
            + [f"--fault={f.label()}" for f in faults],
            env,
            logs / "recorder.log",
            stdout_pipe=True,
        )
        _wait_for_line(recorder, "ready", interrupted)
        if agent_view:  # the agents' own view (swarm_agent.viz_node), as beside robots; unwatched, like the live view
            viz_options = ["--ros-args", "-p", "use_sim_time:=true"] if sim_time and not realtime else []
            viewers.start(
                "swarm_viz",
                where("swarm_viz") + [py, "-m", "swarm_agent.viz_node", str(mission_path or scenario_path), *viz_options],
                env,
                logs / "swarm_viz.log",
            )
        if live is not None:
            view = viewers.start(
                "live_view",
                live.view_command(str(scenario_path), realtime),
                env,
                logs / "live_view.log",
                stdout_pipe=True,
            )
            _wait_for_line(view, "ready", interrupted)
            print(live.announcement, flush=True)

        def start_agents(ids: list[int], log_name: str | None = None) -> Child:
            """One process for the agents ``ids`` (one node each): 'agent_3' alone, 'agents_1-4' as a group;
            its log is the name's unless given."""
            name = f"agent_{ids[0]}" if len(ids) == 1 else f"agents_{ids[0]}-{ids[-1]}"
            argv = [py, "-m", "swarm_agent.agent_node", str(mission_path or scenario_path), *map(str, ids), *agent_options]
            return procs.start(name, where(name) + argv, env, logs / (log_name or f"{name}.log"))

        def start_agent(i: int, log_name: str) -> Child:
            return start_agents([i], log_name)

        ids = list(range(1, scenario.n_agents + 1))
        agents: dict[int, Child] = {}
        for k in range(0, len(ids), agents_per_process):
            group = ids[k : k + agents_per_process]
            agents |= dict.fromkeys(group, start_agents(group))
        sim = procs.start(
            "field_server",
            where("field_server")
            + [py, "-m", "field_server.simulator_node", str(scenario_path), "--step-timeout", str(step_timeout), *mode],
            env,
            logs / "field_server.log",
            stdout_pipe=True,
        )
        watched = RunFaults(faults, agents, start_agent, lost, survive=realtime) if realtime or faults else None
        final = _watch(sim, procs, interrupted, watched, launched)
        (logs / "progress.json").write_text(json.dumps(final, indent=2) + "\n")  # the simulator's final report
        running = [c for c in {id(c): c for c in agents.values()}.values() if c.process.poll() is None]
        killed = procs.stop(running + [recorder])
        try:
            code = sim.process.wait(timeout=STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            code = None
        if code != 0:
            raise RunError(f"the simulator did not end cleanly after its last step: {_last_error(sim.log_path) or code}")
        for c in running + [recorder]:
            if c in killed and c is not recorder:  # the run is complete; an agent slow to exit loses nothing
                print(
                    f"warning: {_agent_name(c)} did not exit within {STOP_GRACE_S:.0f} s of SIGINT and was killed",
                    file=sys.stderr,
                )
                continue
            if c.process.returncode not in (0, -signal.SIGINT):
                raise RunError(f"{_agent_name(c)} {_exit_reason(c.process.returncode)} while stopping; see {c.log_path}")
    except OSError as exc:  # a log or report the launcher writes itself (a full disk, say)
        raise RunError(f"cannot write {exc.filename or out}: {exc.strerror}") from None
    finally:
        procs.stop_all()
        viewers.stop_all()
        lock.release()
    return final, lost


@dataclass
class RunFaults:
    """What the watch loop does about agents in a real-time run (or one with --fault): inject the faults
    when their run time comes, and note an agent that dies (injected or not) instead of ending the run."""

    faults: list[Fault]
    agents: dict[int, Child]  # the current process of each agent (a restart replaces it)
    start_agent: Callable[[int, str], Child]
    lost: list[dict]  # the agents lost so far: {"id", "time_s", "why"}
    actions: list[Action] = field(init=False)
    dead: list[Child] = field(default_factory=list)  # exited agent processes already noted
    restarts: int = 0
    survive: bool = True  # real time: the swarm goes on; lockstep: a dead agent ends the run

    def __post_init__(self) -> None:
        self.actions = schedule(self.faults)

    def inject(self, t: float) -> None:
        """Carry out the actions due at run time ``t``."""
        while self.actions and self.actions[0].at_s <= t:
            action = self.actions.pop(0)
            child = self.agents[action.agent]
            alive = child.process.poll() is None
            if action.what == "kill" and alive:
                child.process.kill()
            elif action.what == "stop" and alive:
                child.process.send_signal(signal.SIGSTOP)
            elif action.what == "continue" and alive:
                child.process.send_signal(signal.SIGCONT)
            elif action.what == "restart":
                if alive:
                    child.process.kill()
                    child.process.wait()
                    self.note(child, t, "killed to restart")
                self.restarts += 1
                self.agents[action.agent] = self.start_agent(action.agent, f"agent_{action.agent}.restart{self.restarts}.log")
                print(f"\nfault: agent_{action.agent} restarted at t = {t:.1f} s", flush=True)
                continue
            print(f"\nfault: {action.what} agent_{action.agent} at t = {t:.1f} s ({action.fault.label()})", flush=True)

    def note(self, child: Child, t: float, why: str) -> None:
        """An agent process exited: note its agents as lost (real time) once."""
        self.dead.append(child)
        for agent in [i for i, c in self.agents.items() if c is child]:
            self.lost.append({"id": agent, "time_s": round(t, 3), "why": why})
            print(f"\nagent_{agent} lost at t = {t:.1f} s ({why}); the swarm goes on without it", flush=True)


def default_agents_per_process(n_agents: int, one_each: bool) -> int:
    """Lockstep: the agents split evenly over the CPU cores, one process per core (measured on 2 cores, 7 agents:
    60-75 steps/s one per process, 116-131 four per process, 95 all seven in one; 20 agents: 23, 39 with four,
    53 with ten, 33 with twenty; docs/design.md). ``one_each`` (real time, as each robot runs its own, or a
    run with faults, which act on one agent's process): one per process."""
    return 1 if one_each else math.ceil(n_agents / (os.cpu_count() or 1))


def config_file(name: str) -> Path:
    """A file of the package's config/ (Fast DDS profiles): beside the sources (editable install) or in the
    package's share directory (colcon)."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "config", here.parents[3] / "share" / "swarm_runtime" / "config"):
        if (candidate / name).is_file():
            return candidate / name
    raise FileNotFoundError(f"{name} is missing from the swarm_runtime package")


def discovery_profile() -> Path:
    """The Fast DDS profile with quicker discovery announcements (config/fastdds_discovery.xml)."""
    return config_file("fastdds_discovery.xml")


def _wait_for_line(child: Child, expected: str, interrupted: list[int]) -> None:
    deadline = time.monotonic() + READY_TIMEOUT_S
    sel = selectors.DefaultSelector()
    sel.register(child.stdout, selectors.EVENT_READ)
    while time.monotonic() < deadline:
        if interrupted:
            raise KeyboardInterrupt
        if sel.select(timeout=0.2):
            line = child.stdout.readline()
            if line.strip() == expected:
                return
            if line == "":
                break
    raise RunError(f"{child.name} did not start (no '{expected}' within {READY_TIMEOUT_S:.0f} s); see {child.log_path}")


def _watch(
    sim: Child, procs: ProcessSet, interrupted: list[int], faults: RunFaults | None = None, launched: float | None = None
) -> dict:
    """Show progress until the simulator reports its final step; fail fast if any process dies.

    The final record gains ``startup_s``: from ``launched`` (monotonic) to step 0, from the first progress
    line's arrival less the run time it reports.

    With ``faults`` (real time, or --fault) the faults are injected on time and,
    in real time, an agent that dies is noted as lost and the run goes on.
    The simulator lingers briefly after its final report (its last samples go with its node), so
    the others are stopped meanwhile and its own exit is checked after."""
    progress = Progress(sys.stdout)
    sel = selectors.DefaultSelector()
    sel.register(sim.stdout, selectors.EVENT_READ)
    last: dict = {}
    seen_at = time.monotonic()  # when the last progress line came: run time is extrapolated from it
    startup: dict = {}
    try:
        while True:
            if interrupted:
                raise KeyboardInterrupt
            for _ in sel.select(timeout=0.05 if faults else 0.2):
                line = sim.stdout.readline()
                if line.startswith("{"):
                    last, seen_at = json.loads(line), time.monotonic()
                    if not startup and launched is not None:
                        startup["startup_s"] = round(seen_at - launched - float(last.get("wall_time_s") or 0.0), 2)
                    progress.show(last)
                    if last.get("final"):
                        return last | startup
            run_time = last.get("t", 0.0) + (time.monotonic() - seen_at if last else 0.0)
            if faults is not None and last:
                faults.inject(run_time)
            dead = procs.first_dead(faults.dead if faults else None)
            if dead is None:
                continue
            if faults is not None and faults.survive and dead.name.startswith("agent") and dead is not sim:
                faults.note(dead, run_time, _exit_reason(dead.process.returncode))
                continue
            if dead is sim:
                for line in sim.stdout:  # the final progress lines, if any
                    if line.startswith("{"):
                        last = json.loads(line)
                if sim.process.returncode == 0 and last.get("final"):
                    return last | startup
                reason = _last_error(sim.log_path) or _exit_reason(sim.process.returncode)
                raise RunError(f"the simulator failed: {reason}")
            error = _last_error(dead.log_path)
            raise RunError(
                f"{_agent_name(dead)} (pid {dead.process.pid}) {_exit_reason(dead.process.returncode)}"
                + (f": {error}" if error else "")
                + f"; see {dead.log_path}"
            )
    finally:
        progress.done()


def _last_error(log: Path) -> str | None:
    lines = [line.strip() for line in log.read_text().splitlines() if "error" in line.lower()]
    return lines[-1] if lines else None


def write_results(
    scenario: Scenario,
    out: Path,
    final: dict,
    figures: bool = True,
    faults: dict | None = None,
) -> dict:
    """summary.json, trajectories.npz (the true states per step) and the figures, from the bag alone.

    ``faults`` (real-time runs and runs with --fault): {"faults": [...], "agents_lost": [...]}, added to
    the summary with the survivors' figures (field_server.metrics.survivor_summary)."""
    from field_server.metrics import summarise, survivor_summary
    from swarm_runtime.bag_reader import ground_truth

    traj = ground_truth(out / "run.mcap", scenario.mission)
    if len(traj.time) != scenario.steps + 1:
        raise RunError(f"the bag holds {len(traj.time)} ground-truth steps, expected {scenario.steps + 1}")
    summary = summarise(scenario, traj.time, traj.positions, traj.velocities, float(final.get("wall_time_s") or 0.0))
    if faults is not None:
        lost_at_end = {a["id"] for a in faults["agents_lost"]} - {a["id"] for a in faults["agents_rejoined"]}
        survivors = [i for i in range(1, scenario.n_agents + 1) if i not in lost_at_end]
        summary |= faults | survivor_summary(scenario, traj.time, traj.positions, survivors)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    traj.save(out / "trajectories.npz")
    if figures:
        from field_server.plotting import plot_figures

        plot_figures(scenario, traj, out / "trajectories.png", out / "states.png")
    return summary


def main(argv: list[str] | None = None) -> int:
    return launch(argv)[0]


def launch(argv: list[str] | None = None, placement: Callable[[str], list[str]] | None = None) -> tuple[int, Path | None]:
    """The launcher's command line: (exit code, the output directory once claimed)."""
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
    live_address.add_arguments(parser, "the run")
    opts = parser.parse_args(argv)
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
        faults = [parse_fault(text, scenario.n_agents, scenario.world.duration_s) for text in opts.fault]
        per_process = opts.agents_per_process or default_agents_per_process(scenario.n_agents, opts.realtime or bool(faults))
        if not 1 <= per_process <= scenario.n_agents:
            raise ScenarioError(f"--agents-per-process {per_process}: between 1 and the {scenario.n_agents} agents")
        if per_process > 1 and faults:
            raise ScenarioError(f"--fault acts on one agent's process: use --agents-per-process 1 (not {per_process})")
        if opts.delay and not (opts.realtime and 0.0 < opts.delay <= 10.0):
            raise ScenarioError(f"--delay {opts.delay:g}: a delay of 0..10 s, in real time only (--realtime)")
        live = live_address.from_arguments(opts)
        if live is not None and (problem := live.problem()):
            raise ScenarioError(problem)
    except (ScenarioError, FaultError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT, None
    out = Path(opts.out) if opts.out else Path("runs") / path.stem / time.strftime("%Y%m%d-%H%M%S")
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
        final, lost = run(
            scenario,
            path,
            out,
            opts.realtime,
            opts.domain_id,
            opts.step_timeout,
            not opts.no_sim_time,
            interrupted,
            mission_path,
            faults,
            placement,
            opts.delay,
            per_process,
            live,
            opts.agent_view,
        )
    except KeyboardInterrupt:
        print(f"\ninterrupted: every process stopped; {bag_note(bag)}", file=sys.stderr)
        return 128 + interrupted[0], out
    except LaunchRefused as exc:
        bag_note(bag)
        print(f"error: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT, out
    except RunError as exc:
        print(f"\nerror: {exc}{disk_note(out)}. Every process was stopped; {bag_note(bag)}", file=sys.stderr)
        return exit_codes.FAILED, out
    from field_server.metrics import summary_table

    try:
        restarted = [{"id": f.agent, "time_s": f.at_s} for f in faults if f.kind == "restart"]
        fault_record = {"faults": [f.as_dict() for f in faults], "agents_lost": lost, "agents_rejoined": restarted}
        fault_record |= {"receive_delay_s": opts.delay} if opts.delay else {}
        summary = write_results(
            scenario, out, final, figures=not opts.no_figures, faults=fault_record if opts.realtime or faults else None
        )
    except RunError as exc:
        print(f"\nerror: {exc}; see {out / 'run.mcap'}", file=sys.stderr)
        return exit_codes.FAILED, out
    except OSError as exc:
        print(f"\nerror: writing the results to {out}: {exc.strerror} ({exc.filename or out}); the bag is {bag}", file=sys.stderr)
        return exit_codes.FAILED, out
    print(f"\n{scenario.name}: {scenario.steps} steps in {time.monotonic() - started:.1f} s (start-up included)")
    print(summary_table(summary))
    if "latency_p50_ms" in final:
        print(
            f"  measurement-to-command latency: p50 {final['latency_p50_ms']:.2f} ms, p99 {final['latency_p99_ms']:.2f} ms "
            f"({final['latency_samples']} commands)"
        )
    figures = "" if opts.no_figures else ", trajectories.png, states.png"
    print(f"wrote {out}/run.mcap, metadata.yaml, summary.json, trajectories.npz{figures}")
    return 0, out


if __name__ == "__main__":
    sys.exit(main())
