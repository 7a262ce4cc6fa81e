"""Running a run's processes: start each from its specification, wait until it is ready, notice one that dies,
and stop them all (SIGINT, then SIGKILL after a grace period) on every exit path.

Children also get SIGTERM if the launcher itself is killed (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import ctypes
import selectors
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

READY_TIMEOUT_S = 60.0
STOP_GRACE_S = 10.0
PR_SET_PDEATHSIG = 1


class RunError(RuntimeError):
    """The run failed; the message says which process and why."""


@dataclass(frozen=True)
class ProcessSpec:
    """One process of a run: its name, command line, log, and what "ready" means."""

    name: str  # "recorder", "field_server", "agent_3", "agents_1-4", ...
    argv: tuple[str, ...]
    log_name: str  # its log under the run's logs/
    ready_line: str | None = None  # started once it prints this line (None: at once)
    stdout_pipe: bool = False  # its stdout is read by the launcher (progress, ready), not logged
    watched: bool = True  # its death ends the run (viewers are not watched)
    agent_ids: tuple[int, ...] = ()  # the agents whose nodes it runs
    ready_timeout_s: float = READY_TIMEOUT_S  # how long its ready line may take
    control_pipe: bool = False  # its stdin is a pipe the launcher writes fault lines to (swarm_agent.agent_group)


def _prepare_child() -> None:
    """In the child, before exec: SIGINT and SIGTERM at their defaults, and SIGTERM when the launcher dies (Linux).

    A launcher started in the background of a script inherits SIGINT ignored, and so would every child it
    starts: a child without handlers of its own would then sit out the stop (measured in CI: each 10 s)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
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

    def control(self, line: str) -> None:
        """A line on its fault-control pipe (ProcessSpec.control_pipe)."""
        if self.process.stdin is None:
            raise RuntimeError(f"{self.name} was started without a control pipe")
        self.process.stdin.write(line + "\n")
        self.process.stdin.flush()

    @property
    def stdout(self) -> IO:
        if self.process.stdout is None:
            raise RuntimeError(f"{self.name} was started without a stdout pipe")
        return self.process.stdout


def exit_reason(code: int) -> str:
    return f"was killed by signal {signal.Signals(-code).name}" if code < 0 else f"exited with code {code}"


def last_error(log: Path) -> str | None:
    """The last line of a log that mentions an error."""
    lines = [line.strip() for line in log.read_text().splitlines() if "error" in line.lower()]
    return lines[-1] if lines else None


@dataclass
class ProcessSet:
    """The processes of one run; ``stop_all`` ends every one of them."""

    env: dict
    logs: Path
    interrupted: list[int]  # the signals the launcher received (a wait gives up on the first)
    children: list[Child] = field(default_factory=list)

    def start(self, spec: ProcessSpec) -> Child:
        """Start ``spec``'s process and, if it has a ready line, wait for it."""
        log_path = self.logs / spec.log_name
        log = open(log_path, "w")  # noqa: SIM115 - closed in stop_all
        process = subprocess.Popen(
            list(spec.argv),
            env=self.env,
            stdout=subprocess.PIPE if spec.stdout_pipe else log,
            stderr=log,
            stdin=subprocess.PIPE if spec.control_pipe else subprocess.DEVNULL,
            text=True,
            preexec_fn=_prepare_child,
        )
        child = Child(spec.name, process, log, log_path)
        self.children.append(child)
        if spec.ready_line is not None:
            self._wait_for_line(child, spec.ready_line, spec.ready_timeout_s)
        return child

    def _wait_for_line(self, child: Child, expected: str, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        sel = selectors.DefaultSelector()
        sel.register(child.stdout, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if self.interrupted:
                raise KeyboardInterrupt
            if sel.select(timeout=0.2):
                line = child.stdout.readline()
                if line.strip() == expected:
                    return
                if line == "":
                    break
        raise RunError(f"{child.name} did not start (no '{expected}' within {timeout_s:.0f} s); see {child.log_path}")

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
            for pipe in (c.process.stdout, c.process.stdin):
                if pipe:
                    pipe.close()
            c.log.close()
