"""A run whose output disk fills up: the cause and the path are named, what was written stays
readable, nothing is left running. Needs root (a small tmpfs is mounted as the output)."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from swarm_runtime.bag_reader import UNFINISHED, bag_status, read_raw

from conftest import RUN_SWARM, shortened, stray_node_processes

pytestmark = pytest.mark.ros
DISK_BYTES = 1_500_000  # logs fit, a few seconds of bag do not


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    mount = tmp_path / "small"
    mount.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={DISK_BYTES}", "tmpfs", str(mount)], capture_output=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {proc.stderr.decode().strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


def test_a_full_disk_is_named_and_the_bag_so_far_stays_readable(tmp_path: Path, small_disk: Path) -> None:
    out = small_disk / "run"
    proc = subprocess.run(
        [RUN_SWARM, str(shortened("default", tmp_path, 300.0)), "--out", str(out)], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert "no space left on device" in proc.stderr.lower() and str(out) in proc.stderr, proc.stderr
    assert "unfinished" in proc.stderr and "repair_bag.sh" in proc.stderr
    assert stray_node_processes() == []
    bag = out / "run.mcap"
    assert bag_status(bag) == UNFINISHED
    assert sum(1 for _ in read_raw(bag)) > 1000
