"""The real-time swarm across network namespaces ("hosts") joined by a bridge, with and without packet loss
(scripts/multihost.sh; root). Every namespace it made is gone afterwards."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from test_faults import near_source

from conftest import ROOT, check_bag, stray_node_processes

pytestmark = [
    pytest.mark.ros,
    pytest.mark.skipif(os.geteuid() != 0 or not (shutil.which("ip") and shutil.which("nft")), reason="needs root, ip, nft"),
]
MULTIHOST = str(ROOT / "scripts" / "multihost.sh")


def namespaces() -> str:
    return subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout


def test_the_swarm_reaches_the_source_across_hosts_with_packet_loss(tmp_path: Path) -> None:
    """4 hosts, 5 % of the frames on the bridge dropped (the lossless case is the same run with no rule)."""
    hosts, loss = 4, 5.0
    before = namespaces()
    out = tmp_path / "run"
    proc = subprocess.run(
        [MULTIHOST, str(near_source(tmp_path, 8.0, 70.0)), "--hosts", str(hosts), "--loss", str(loss), "--out", str(out)]
        + ["--no-figures"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert f"multihost: {hosts} hosts" in proc.stdout
    summary = json.loads((out / "summary.json").read_text())
    network = summary["network"]
    print(json.dumps(network | {"final_distance_to_source": summary["final_distance_to_source"]}))
    assert network["hosts"] == hosts and network["loss_percent"] == loss and network["latency_p50_ms"] is not None
    assert summary["final_distance_to_source"] < 1.5, summary
    assert network["missed_fraction"] > 0.01  # the bridge does drop frames: steps go unanswered
    check_bag(out / "run.mcap")
    assert namespaces() == before and stray_node_processes() == []


def test_bad_multihost_options_are_refused_before_anything_is_made(tmp_path: Path) -> None:
    before = namespaces()
    for option, message in [(["--hosts", "1"], "at least 2"), (["--loss", "150"], "a percentage in 0..100")]:
        proc = subprocess.run([MULTIHOST, *option, "--out", str(tmp_path / "run")], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert namespaces() == before and not (tmp_path / "run").exists()
