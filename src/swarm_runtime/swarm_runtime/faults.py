"""Fault injection for a run: ``run_swarm.sh --fault kill:3@60 --fault stop:5@30+2 --fault restart:3@80``.

``kill:AGENT@T`` sends SIGKILL to the agent's process at run time T [s];
``stop:AGENT@T+D`` sends SIGSTOP at T and SIGCONT at T + D (a frozen
robot computer, a stalled process); ``restart:AGENT@T`` starts the agent
again at T (after a kill; a running agent is killed first). Times are the
run's simulated time, which in real time is the wall clock since the first
step. The faults go into summary.json and the bag's metadata. In lockstep a
dead or silent agent stops the run, by design; in real time the swarm goes
on without it (docs/robots.md).
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass

KINDS = ("kill", "stop", "restart")
_SYNTAX = re.compile(r"^(?P<kind>[a-z]+):(?P<agent>\d+)@(?P<at>[0-9.]+)(?:\+(?P<duration>[0-9.]+))?$")


class FaultError(ValueError):
    """A --fault that cannot be injected; the message names it and the fix."""


@dataclass(frozen=True)
class Fault:
    kind: str  # KINDS
    agent: int  # 1-based
    at_s: float  # run time of the fault [s]
    duration_s: float | None = None  # stop: how long the agent stays stopped [s]

    def label(self) -> str:
        return f"{self.kind}:{self.agent}@{self.at_s:g}" + (f"+{self.duration_s:g}" if self.duration_s is not None else "")

    def as_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v is not None}


def parse_fault(text: str, n_agents: int, duration_s: float) -> Fault:
    """A Fault from its command-line form; FaultError naming the problem."""
    m = _SYNTAX.match(text.strip())
    if m is None:
        raise FaultError(f"--fault {text!r}: write kill:AGENT@T, stop:AGENT@T+D or restart:AGENT@T (T, D in seconds)")
    kind, agent = m["kind"], int(m["agent"])
    try:
        at = float(m["at"])
        duration = float(m["duration"]) if m["duration"] is not None else None
    except ValueError:
        raise FaultError(f"--fault {text!r}: {m['at']!r} or {m['duration']!r} is not a number of seconds") from None
    if kind not in KINDS:
        raise FaultError(f"--fault {text!r}: {kind!r} is not a fault; choose one of {', '.join(KINDS)}")
    if not 1 <= agent <= n_agents:
        raise FaultError(f"--fault {text!r}: agent {agent} does not exist (agents are 1..{n_agents})")
    if not 0.0 <= at < duration_s:
        raise FaultError(f"--fault {text!r}: {at:g} s is not within the run (0 to duration_s = {duration_s:g} s)")
    if (kind == "stop") != (duration is not None):
        raise FaultError(f"--fault {text!r}: a stop takes +D (stop:AGENT@T+D); kill and restart take none")
    if duration is not None and duration <= 0.0:
        raise FaultError(f"--fault {text!r}: the stop's duration must be positive")
    return Fault(kind, agent, at, duration)


@dataclass(frozen=True)
class Action:
    """One signal or start the launcher carries out at run time ``at_s``."""

    at_s: float
    what: str  # "kill", "stop", "continue", "restart"
    agent: int
    fault: Fault


def schedule(faults: list[Fault]) -> list[Action]:
    """The actions of ``faults`` in time order (a stop is two: stop and continue)."""
    actions = [Action(f.at_s, f.kind, f.agent, f) for f in faults]
    actions += [Action(f.at_s + f.duration_s, "continue", f.agent, f) for f in faults if f.duration_s is not None]
    return sorted(actions, key=lambda a: a.at_s)
