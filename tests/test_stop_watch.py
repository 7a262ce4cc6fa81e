"""A node process asked to stop ends even when its cleanup hangs (swarm_agent.spinning): with the interpreter
free, STOP_GRACE_S after the signal with 128 + N; inside a call that holds the interpreter's lock (as a
middleware call may), LAST_RESORT_S later by faulthandler, with the hung thread's traceback on stderr."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

CHILD = """
import re, sys, time
from swarm_agent import spinning
spinning.STOP_GRACE_S = 0.5
spinning.LAST_RESORT_S = 0.5 if sys.argv[1] == "holding" else 5.0  # free: the grace's own exit comes first
stop = spinning.StopFlag()
print("ready", flush=True)
while not stop.stopped:
    time.sleep(0.01)
if sys.argv[1] == "holding":
    re.match(r"(a+)+$", "a" * 40 + "b")  # backtracks for ages inside C, never letting go of the lock
else:
    time.sleep(600)  # a cleanup that hangs with the interpreter free
"""


@pytest.mark.parametrize(("hang", "code"), [("free", 128 + signal.SIGINT), ("holding", 1)])
def test_a_stop_ends_the_process_even_when_its_cleanup_hangs(hang: str, code: int) -> None:
    child = subprocess.Popen([sys.executable, "-c", CHILD, hang], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout is not None and child.stdout.readline() == "ready\n"
        started = time.monotonic()
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=20)
    finally:
        child.kill()
    assert child.returncode == code, err
    assert time.monotonic() - started < 10.0
    if hang == "holding":
        assert "Timeout" in err and 'File "<string>", line 11' in err, err  # where it hung
    else:
        assert "still running 0.5 s after signal 2: exiting" in err
