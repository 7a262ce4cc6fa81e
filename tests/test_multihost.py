"""scripts/multihost.sh's options (root). (The real-time swarm across network namespaces ("hosts") joined by
a bridge with packet loss: tests/test_realtime_runs.py.)"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import ROOT

pytestmark = [
    pytest.mark.ros,
    pytest.mark.skipif(os.geteuid() != 0 or not (shutil.which("ip") and shutil.which("nft")), reason="needs root, ip, nft"),
]
MULTIHOST = str(ROOT / "scripts" / "multihost.sh")


def namespaces() -> str:
    return subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout


def test_bad_multihost_options_are_refused_before_anything_is_made(tmp_path: Path) -> None:
    before = namespaces()
    for option, message in [(["--hosts", "1"], "at least 2"), (["--loss", "150"], "a percentage in 0..100")]:
        proc = subprocess.run([MULTIHOST, *option, "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert namespaces() == before and not (tmp_path / "run").exists()
