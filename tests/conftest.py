"""Shared fixtures: the repository layout, a loader for shipped scenarios, the workplace's bag checker,
and the stray-process check (which sees only the processes this test session started)."""

from __future__ import annotations

import ctypes
import os
import re
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from swarm_agent.core.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
RUN_SWARM = str(ROOT / "scripts" / "run_swarm.sh")
MULTIHOST = str(ROOT / "scripts" / "multihost.sh")
ONE_CORE = ("taskset", "-c", "0")
FAULTS = ["stop:3@1+2", "kill:3@5", "kill:5@5", "restart:3@12"]
DEFAULT_SOURCE = np.array([40.0, 80.0])  # the source of the default scenario's field (eq. 1.8)
FORMATION_OFFSETS = yaml.safe_load((SCENARIOS / "default.yaml").read_text())["formation"]["offsets"]  # (Table 4.1)
CAN_MAKE_HOSTS = os.geteuid() == 0 and bool(shutil.which("ip") and shutil.which("nft"))
NODE_PROCESSES = re.compile(
    r"swarm_agent\.(agent_node|viz_node)|field_server\.simulator_node|swarm_runtime\.(recorder_node|live_view)"
)
PR_SET_CHILD_SUBREAPER = 36

# Orphans of the processes the tests start (a launcher's children whose launcher died) are
# re-parented to this process instead of init, so they stay visible as our descendants.
ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_CHILD_SUBREAPER, 1)


def _process_table() -> dict[int, tuple[int, str, str]]:
    """pid -> (parent pid, state, command line), from /proc."""
    table = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            args = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
        except OSError:  # it ended while we looked
            continue
        state, ppid = stat[stat.rindex(")") + 2 :].split()[:2]
        table[int(entry.name)] = (int(ppid), state, args)
    return table


def stray_node_processes() -> list[str]:
    """Swarm nodes still running among this test session's descendants (another run's are not ours)."""
    table = _process_table()
    ours: set[int] = set()
    frontier = {os.getpid()}
    while frontier:
        frontier = {pid for pid, (ppid, _, _) in table.items() if ppid in frontier} - ours
        ours |= frontier
    return [f"{pid} {args}" for pid in sorted(ours) if table[pid][1] != "Z" and NODE_PROCESSES.search(args := table[pid][2])]


def check_mcap_path() -> Path | None:
    """The bag checker: $SWARM_SEEK_CHECK_MCAP, or ../shared/tools/check_mcap.py beside the checkout."""
    given = os.environ.get("SWARM_SEEK_CHECK_MCAP")
    candidate = Path(given) if given else ROOT.parent / "shared" / "tools" / "check_mcap.py"
    return candidate if candidate.is_file() else None


def check_bag(bag: Path) -> str:
    """Run check_mcap.py on a bag (the test fails on any FAIL line); skips when the checker is absent."""
    checker = check_mcap_path()
    if checker is None:
        pytest.skip("check_mcap.py not found: set SWARM_SEEK_CHECK_MCAP to the workplace's shared/tools/check_mcap.py")
    proc = subprocess.run([sys.executable, str(checker), str(bag)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def shortened(name: str, tmp_path: Path, duration_s: float, **changes: Any) -> Path:
    """A copy of a shipped scenario with a shorter duration (and other top-level changes)."""
    data = yaml.safe_load((SCENARIOS / f"{name}.yaml").read_text())
    data.update(duration_s=duration_s, **changes)
    path = tmp_path / f"{Path(name).name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def near_source(tmp_path: Path, start_m: float, duration_s: float, noise_scale: float = 1.0) -> Path:
    """The default scenario with the formation started ``start_m`` from the source (a short real-time run), its
    sensor noise variances scaled by ``noise_scale``."""
    data = yaml.safe_load((SCENARIOS / "default.yaml").read_text())
    data["noise"] = {name: [variance * noise_scale for variance in variances] for name, variances in data["noise"].items()}
    start = np.array(data["agents"]["initial_positions"], dtype=float)
    centroid = start.mean(axis=0)
    shift = (DEFAULT_SOURCE - centroid) * (1.0 - start_m / np.linalg.norm(DEFAULT_SOURCE - centroid))
    data["agents"]["initial_positions"] = (start + shift).tolist()
    data["duration_s"] = duration_s
    path = tmp_path / "near.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def run_swarm(
    scenario: Path, out: Path, *args: str, timeout: float = 240, prefix: tuple[str, ...] = ()
) -> subprocess.CompletedProcess:
    """scripts/run_swarm.sh, under ``prefix`` if given (ONE_CORE: every process of the run on one core)."""
    argv = [*prefix, RUN_SWARM, str(scenario), "--out", str(out), *args]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
    assert stray_node_processes() == [], "processes left behind"
    return proc


def start_run(scenario: Path, out: Path, *args: str) -> tuple[subprocess.Popen, int]:
    """Start run_swarm.sh and wait for its first progress line; returns the process and its domain."""
    proc = subprocess.Popen(
        [RUN_SWARM, str(scenario), "--out", str(out), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    domain = None
    assert proc.stdout is not None and proc.stderr is not None
    for line in proc.stdout:
        if m := re.search(r"ROS_DOMAIN_ID=(\d+)", line):
            domain = int(m.group(1))
        if line.startswith("t =") and domain is not None:
            return proc, domain
    raise AssertionError(f"the run never started: {proc.stderr.read()}")


def expected_seconds(item: pytest.Item) -> float:
    """How long a test takes here, as its ``duration(seconds)`` marker says (0 if it has none)."""
    marker = item.get_closest_marker("duration")
    return float(marker.args[0]) if marker is not None else 0.0


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """A test that reads the session's default run depends on a whole swarm's processes (scripts/test.sh's phases),
    and they go to one pytest worker together (with ``--dist loadgroup``), which makes that run once; the longest
    tests (marker ``duration``) go first, so that the two workers of a phase end together."""
    for item in items:
        if "default_run" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.swarm_processes)
            item.add_marker(pytest.mark.xdist_group("default_run"))
    items.sort(key=lambda item: -expected_seconds(item))


@pytest.fixture(scope="session")
def default_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """One short lockstep run of the default scenario (5 s) through run_swarm.sh with the agents' view, its agents
    grouped three to a process and every process on one core (``taskset -c 0``: a slow machine is a supported
    machine; tests/test_scale.py checks it equals the batch run), shared by the tests that read a run's bag and do
    not change it (bag tools, replay, plots, viewers): (its scenario file, its run directory)."""
    where = tmp_path_factory.mktemp("default_run")
    scenario = shortened("default", where, 5.0)
    options = ("--no-figures", "--agent-view", "--agents-per-process", "3")
    proc = run_swarm(scenario, where / "run", *options, prefix=ONE_CORE)
    assert proc.returncode == 0, proc.stderr
    return scenario, where / "run"


@pytest.fixture
def scenario_named() -> Callable[[str], Scenario]:
    def load(name: str) -> Scenario:
        return load_scenario(SCENARIOS / f"{name}.yaml")

    return load


# -- the real-time process runs ----------------------------------------------------------------------------
# A real-time run of the default swarm as processes takes about 1.5 of this machine's 2 cores (measured: each agent
# 16 % at 20 Hz, the simulator 27 %, the recorder 23 %), so these (markers swarm_processes and wall_clock) run one at
# a time, in scripts/test.sh's last phase: two of them side by side could not keep real time.
def namespaces() -> str:
    return subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout


def realtime_run(where: Path, script: str, start_m: float, duration_s: float, options: list[str]) -> tuple[int, str, str]:
    """A real-time run of the default scenario, its formation ``start_m`` from the source and a tenth of its sensor
    noise (these runs check the faults and the network, not the filters, which the lockstep runs check with the full
    noise; batch runs of seeds 1-3 from 4 m: the formation within 0.7 m of the source from 20 s with a tenth, 1-2.2 m
    at 20-30 s with all of it), through ``script`` into ``where``/run: (exit code, stdout, stderr). Nothing of it is
    left behind (processes, namespaces)."""
    scenario, out = near_source(where, start_m, duration_s, noise_scale=0.1), where / "run"
    before = namespaces() if CAN_MAKE_HOSTS else ""
    proc = subprocess.Popen(
        [script, str(scenario), *options, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        stdout, stderr = proc.communicate(timeout=duration_s + 200.0)
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.communicate(timeout=60)
    if CAN_MAKE_HOSTS:
        assert namespaces() == before  # every namespace a run made is gone
    assert stray_node_processes() == []
    return proc.returncode, stdout, stderr
