"""Watching a run while it goes: the progress line, the faults injected on time, a process that dies (in real time
an agent that dies is noted as lost and the swarm goes on; otherwise the run fails, the process named)."""

from __future__ import annotations

import json
import selectors
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import IO

from swarm_runtime.faults import Action, Fault, schedule
from swarm_runtime.supervisor import Child, ProcessSet, RunError, exit_reason, last_error


def agent_name(child: Child) -> str:
    return child.name.replace("_", " ")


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
        if p.get("behind"):  # a real-time run below 0.9 of the wall clock over the last 5 s (field_server.realtime_pace)
            text += f"   BEHIND: {p['realtime_factor_5s']:.2f}x over 5 s"
        if self.tty:
            self.stream.write("\r" + text)
            self.stream.flush()
        elif time.monotonic() - self._last_print > 5.0 or p.get("final"):
            self._last_print = time.monotonic()
            print(text, file=self.stream, flush=True)

    def done(self) -> None:
        if self.tty:
            self.stream.write("\n")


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
    gone: list[int] = field(default_factory=list)  # agents killed inside a composed process that lives on
    survive: bool = True  # real time: the swarm goes on; lockstep: a dead agent ends the run

    def __post_init__(self) -> None:
        self.actions = schedule(self.faults)

    def composed(self, child: Child) -> bool:
        """Whether ``child`` runs several live agents (a fault then acts on one of them through its control pipe)."""
        return sum(c is child for i, c in self.agents.items() if i not in self.gone) > 1

    def inject(self, t: float) -> None:
        """Carry out the actions due at run time ``t``."""
        while self.actions and self.actions[0].at_s <= t:
            action = self.actions.pop(0)
            child = self.agents[action.agent]
            alive = child.process.poll() is None and action.agent not in self.gone
            if alive and self.composed(child):
                self._inject_into_group(action, child, t)
                continue
            if action.what == "kill" and alive:
                child.process.kill()
            elif action.what == "stop" and alive:
                child.process.send_signal(signal.SIGSTOP)
            elif action.what == "continue" and alive:
                child.process.send_signal(signal.SIGCONT)
            elif action.what == "restart":
                self.gone = [i for i in self.gone if i != action.agent]
                if alive:
                    child.process.kill()
                    child.process.wait()
                    self.note(child, t, "killed to restart")
                self.restarts += 1
                self.agents[action.agent] = self.start_agent(action.agent, f"agent_{action.agent}.restart{self.restarts}.log")
                print(f"\nfault: agent_{action.agent} restarted at t = {t:.1f} s", flush=True)
                continue
            print(f"\nfault: {action.what} agent_{action.agent} at t = {t:.1f} s ({action.fault.label()})", flush=True)

    def _inject_into_group(self, action: Action, child: Child, t: float) -> None:
        """A fault on one agent of a composed process: a line on its control pipe (swarm_agent.agent_group); a
        killed agent is lost at once, and a restart starts it in a process of its own."""
        agent = action.agent
        if action.what in ("kill", "restart"):
            child.control(f"kill {agent}")
            self.gone.append(agent)
            why = "killed (fault)" if action.what == "kill" else "killed to restart"
            self.lost.append({"id": agent, "time_s": round(t, 3), "why": why})
            print(f"\nagent_{agent} lost at t = {t:.1f} s ({why}); the swarm goes on without it", flush=True)
        else:
            child.control(f"{action.what} {agent}")
        if action.what == "restart":
            self.gone.remove(agent)
            self.restarts += 1
            self.agents[agent] = self.start_agent(agent, f"agent_{agent}.restart{self.restarts}.log")
            print(f"\nfault: agent_{agent} restarted at t = {t:.1f} s (in a process of its own)", flush=True)
            return
        print(f"\nfault: {action.what} agent_{agent} at t = {t:.1f} s, in {child.name} ({action.fault.label()})", flush=True)

    def note(self, child: Child, t: float, why: str) -> None:
        """An agent process exited: note its agents as lost (real time) once."""
        self.dead.append(child)
        for agent in [i for i, c in self.agents.items() if c is child and i not in self.gone]:
            self.lost.append({"id": agent, "time_s": round(t, 3), "why": why})
            print(f"\nagent_{agent} lost at t = {t:.1f} s ({why}); the swarm goes on without it", flush=True)


class Interrupted(KeyboardInterrupt):
    """The launcher got SIGINT or SIGTERM while the run went on; ``progress``: the simulator's last progress record."""

    def __init__(self, progress: dict):
        super().__init__()
        self.progress = progress


def watch(sim: Child, procs: ProcessSet, faults: RunFaults | None = None, launched: float | None = None) -> dict:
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
            if procs.interrupted:
                raise Interrupted(last)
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
                faults.note(dead, run_time, exit_reason(dead.process.returncode))
                continue
            if dead is sim:
                for line in sim.stdout:  # the final progress lines, if any
                    if line.startswith("{"):
                        last = json.loads(line)
                if sim.process.returncode == 0 and last.get("final"):
                    return last | startup
                reason = last_error(sim.log_path) or exit_reason(sim.process.returncode)
                raise RunError(f"the simulator failed: {reason}")
            error = last_error(dead.log_path)
            raise RunError(
                f"{agent_name(dead)} (pid {dead.process.pid}) {exit_reason(dead.process.returncode)}"
                + (f": {error}" if error else "")
                + f"; see {dead.log_path}"
            )
    finally:
        progress.done()
