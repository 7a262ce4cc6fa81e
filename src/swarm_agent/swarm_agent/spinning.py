"""Running a node until it is done or asked to stop (shared by every node's main).

rclpy's own signal handling is replaced (``init_without_signal_handlers``):
SIGINT and SIGTERM only set a flag, the spin loop returns, and the caller
destroys its node and shuts down cleanly, with no KeyboardInterrupt landing
in the middle of cleanup. A process still there STOP_GRACE_S after its first
stop signal says so and exits with 128 + N: a watcher thread, woken by the
interpreter's wakeup file descriptor, which the C-level handler writes whatever
the main thread is doing. (Seen once in a suite run: an agent stopped by SIGINT
beside six others spun for 1.5 h in destroy_node -> rmw_destroy_node ->
destroy_participant -> Fast DDS 2.14's DomainParticipant::set_listener, which
waits for the participant's listener to be free.) If the hang holds the
interpreter's lock, that thread cannot run either: then faulthandler's watchdog
ends the process LAST_RESORT_S later, exit 1, its threads' tracebacks on stderr.
"""

from __future__ import annotations

import faulthandler
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import rclpy
import rclpy.experimental
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class NodeExecutor(Protocol):
    """What of an executor (rclpy's EventsExecutor) a spin loop and its ``between`` use."""

    def add_node(self, node: Node) -> Any: ...
    def remove_node(self, node: Node) -> None: ...
    def spin_once(self, timeout_sec: float | None = None) -> None: ...


# Beyond the launcher's 10-s grace before SIGKILL and the recorder's drain (DRAIN_LIMIT_S).
STOP_GRACE_S = 20.0
LAST_RESORT_S = 3.0  # after STOP_GRACE_S, faulthandler's exit if the grace's own exit could not run


class StopFlag:
    """Set by SIGINT/SIGTERM; ``signal_number`` tells which."""

    def __init__(self) -> None:
        self.signal_number: int | None = None
        for sig in STOP_SIGNALS:
            signal.signal(sig, self._handle)
        woken, wake = os.pipe()
        os.set_blocking(wake, False)
        signal.set_wakeup_fd(wake)
        threading.Thread(target=_exit_if_stuck, args=(woken,), name="stop_watch", daemon=True).start()

    def _handle(self, number: int, _frame: Any) -> None:
        if self.signal_number is None:  # armed before the flag lets the cleanup start (see _exit_if_stuck)
            faulthandler.dump_traceback_later(STOP_GRACE_S + LAST_RESORT_S, exit=True)
        self.signal_number = number

    @property
    def stopped(self) -> bool:
        return self.signal_number is not None


def _exit_if_stuck(woken: int) -> None:
    """Wait for a stop signal's byte on the wakeup pipe; STOP_GRACE_S later, if still running, exit 128 + N.

    That exit needs the interpreter's lock, which a call into the middleware may hold while it hangs (a
    suite run saw an agent outlive 30 s after SIGINT). So the stop also arms faulthandler's watchdog, a
    thread of C that needs no lock: LAST_RESORT_S later still, it writes every thread's traceback to stderr
    (where it hung) and exits 1. The signal's handler arms it, in the main thread before it sets the flag:
    this thread, woken, may not get the lock before the cleanup takes it."""
    while (number := os.read(woken, 1)[0]) not in STOP_SIGNALS:
        pass
    time.sleep(STOP_GRACE_S)
    os.write(2, f"{sys.argv[0]}: still running {STOP_GRACE_S:g} s after signal {number}: exiting\n".encode())
    os._exit(128 + number)


def init_without_signal_handlers(argv: list[str] | None = None) -> StopFlag:
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    return StopFlag()


SPIN_STEP_S = 0.05  # spin_for's wait for one event [s]


def spin_for(spin_once: Callable[..., object], done: Callable[[], bool], limit_s: float) -> bool:
    """Call ``spin_once(timeout_sec=SPIN_STEP_S)`` (an executor's, or a node's: ``partial(rclpy.spin_once, node)``)
    until ``done()`` or ``limit_s`` [s] has passed; whether it is done (the one wait-until loop of the project)."""
    end = time.monotonic() + limit_s
    while not done() and time.monotonic() < end:
        spin_once(timeout_sec=SPIN_STEP_S)
    return bool(done())


# A stop drains for at most this long: inside the launcher's 10-s grace before SIGKILL, so a busy
# peer that never lets a topic go quiet cannot get the recorder killed before it finalises.
DRAIN_LIMIT_S = 6.0


def spin_until(
    node: Node | Sequence[Node],
    stop: StopFlag,
    done: Callable[[], bool] = lambda: False,
    activity: Callable[[], int] | None = None,
    drain_quiet_s: float = 0.5,
    drained: Callable[[], bool] = lambda: False,
    between: Callable[[NodeExecutor], None] | None = None,
) -> None:
    """Spin ``node`` (or several nodes of one process) on an EventsExecutor until ``done()`` or a stop
    signal, then clean up.

    EventsExecutor gives ~2.7x the message throughput of the default
    executor; its spin() never fires timers in rclpy 7.1.6, so spin_once in
    a loop. With ``activity`` (a counter of handled messages), a stop first
    drains what is still queued: spinning goes on until ``drained()`` (the
    recorder: the run's last step is in), or the counter stays unchanged for
    ``drain_quiet_s`` (an interrupted run), at most DRAIN_LIMIT_S; so a
    recorder stopped right after the run ends still writes its last messages,
    even behind a peer flooding one of its topics. ``between`` runs between two spins with the executor (an agent
    group's fault control: swarm_agent.agent_group); ``node``, a list, may lose nodes meanwhile (a node killed).
    """
    nodes = [node] if isinstance(node, Node) else node
    executor = rclpy.experimental.EventsExecutor()
    for each in nodes:
        executor.add_node(each)
    try:
        while not stop.stopped and not done() and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
            if between is not None:
                between(executor)
        if activity is not None:
            limit = time.monotonic() + DRAIN_LIMIT_S
            last, quiet_since = activity(), time.monotonic()
            while not drained() and time.monotonic() - quiet_since < drain_quiet_s and time.monotonic() < limit and rclpy.ok():
                executor.spin_once(timeout_sec=0.05)
                if activity() != last:
                    last, quiet_since = activity(), time.monotonic()
    finally:
        # The clean-up can hang in Fast DDS holding the GIL (destroy_participant, above), where neither a Python
        # signal handler nor the stop watch can run: the kernel's SIGALRM (default action: terminate) ends it then.
        # Seen on a fresh clone's suite: an agent stopped by SIGINT still there 30 s later, no line from the watch.
        signal.alarm(int(STOP_GRACE_S))
        executor.shutdown()
        for each in nodes:
            each.destroy_node()
        rclpy.try_shutdown()
        signal.alarm(0)
