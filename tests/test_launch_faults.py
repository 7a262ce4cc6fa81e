"""The launcher under faults: contested or unusable output directories and planted lock files.
Each case is refused before anything starts (one line, exit 2) or leaves one valid bag."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from conftest import RUN_SWARM, check_bag, shortened, stray_node_processes

pytestmark = pytest.mark.ros


def refused_in_one_line(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    return lines[0]


def test_two_launches_with_one_out_give_one_run_and_one_refusal(tmp_path: Path) -> None:
    scenario = shortened("default", tmp_path, 3.0)
    out = tmp_path / "shared_out"
    launches = [
        subprocess.Popen([RUN_SWARM, str(scenario), "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    results = [(p, *p.communicate(timeout=240)) for p in launches]
    codes = sorted(p.returncode for p, _, _ in results)
    assert codes == [0, 2], [err for _, _, err in results]
    (refused,) = [err for p, _, err in results if p.returncode == 2]
    assert "exists already" in refused and "Traceback" not in refused
    assert stray_node_processes() == []
    check_bag(out / "run.mcap")
    assert json.loads((out / "summary.json").read_text())["steps"] == 60


@pytest.mark.parametrize("where", ["a_file", "under_a_file"])
def test_an_unusable_out_is_refused_before_anything_starts(tmp_path: Path, where: str) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory\n")
    out = blocker if where == "a_file" else blocker / "run"
    proc = subprocess.run(
        [RUN_SWARM, str(shortened("default", tmp_path, 3.0)), "--out", str(out)], capture_output=True, text=True, timeout=60
    )
    assert str(out) in refused_in_one_line(proc)
    assert blocker.read_text() == "not a directory\n"
    assert stray_node_processes() == []


def launch_with_runtime_dir(tmp_path: Path, runtime: Path, duration_s: float, domain: int) -> subprocess.CompletedProcess:
    """A default run of ``duration_s`` on ``domain`` with XDG_RUNTIME_DIR=``runtime`` (where the domain locks go)."""
    return subprocess.run(
        [RUN_SWARM, str(shortened("default", tmp_path, duration_s)), "--out", str(tmp_path / "run"), "--domain-id", str(domain)],
        capture_output=True,
        text=True,
        env=dict(os.environ, XDG_RUNTIME_DIR=str(runtime)),
        timeout=120,
    )


def test_a_link_planted_where_the_domain_lock_goes_is_not_followed(tmp_path: Path) -> None:
    runtime = tmp_path / "runtime"
    (runtime / "swarm-seek").mkdir(parents=True, mode=0o700)
    target = tmp_path / "precious"
    target.write_text("keep me\n")
    (runtime / "swarm-seek" / "domain-42.lock").symlink_to(target)
    proc = launch_with_runtime_dir(tmp_path, runtime, 3.0, 42)
    assert "domain-42.lock" in refused_in_one_line(proc)
    assert target.read_text() == "keep me\n"
    assert not (tmp_path / "run" / "run.mcap").exists()  # the claimed, empty bag is withdrawn
    assert stray_node_processes() == []


def test_domain_locks_live_in_a_directory_only_the_user_can_write(tmp_path: Path) -> None:
    runtime = tmp_path / "runtime"
    (runtime / "swarm-seek").mkdir(parents=True)
    os.chmod(runtime / "swarm-seek", 0o777)
    proc = launch_with_runtime_dir(tmp_path, runtime, 1.0, 43)
    assert proc.returncode == 0, proc.stderr
    assert (runtime / "swarm-seek" / "domain-43.lock").is_file()
    assert (runtime / "swarm-seek").stat().st_mode & 0o777 == 0o700
