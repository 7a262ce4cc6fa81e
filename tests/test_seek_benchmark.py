"""scripts/seek_benchmark.sh: a small run writes what docs/beyond.md is made from, and its numbers are
the runs' (re-run one and compare)."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from field_server import seek_benchmark
from field_server.fields import ScalarField


@pytest.mark.ros
def test_a_small_benchmark_writes_rates_intervals_runs_and_figures(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    proc = subprocess.run(
        [str(ROOT / "scripts" / "seek_benchmark.sh"), "--count", "2", "--duration", "10", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads((out / "beyond.json").read_text())
    assert report["config"] == {"count": 2, "seed": 1, "duration_s": 10.0, "base": seek_benchmark.BASE}
    assert set(report["classes"]) == set(seek_benchmark.CLASSES)
    rows = list(csv.DictReader((out / "runs.csv").read_text().splitlines()))
    assert len(rows) == 2 * len(seek_benchmark.CLASSES) * len(seek_benchmark.METHODS)
    for kind, methods in report["classes"].items():
        assert set(methods) == set(seek_benchmark.METHODS)
        for method, m in methods.items():
            mine = [r for r in rows if r["class"] == kind and r["method"] == method]
            assert m["count"] == 2 and m["successes"] == sum(r["success"] == "True" for r in mine)
            assert m["success_rate"] == m["successes"] / 2
            assert 0.0 <= m["interval"][0] <= m["success_rate"] <= m["interval"][1] <= 1.0
        assert (out / f"beyond_{kind}.png").stat().st_size > 10_000
    assert "| spatial_noise | adaptive |" in (out / "table.md").read_text()
    # one row again, by hand: the same field, the same run, the same numbers
    row = next(r for r in rows if r["class"] == "spatial_noise" and r["method"] == "adaptive" and r["field"] == "1")
    again = seek_benchmark.run_one(("spatial_noise", 1, "adaptive", 1, 10.0, str(ROOT / seek_benchmark.BASE)))
    assert float(row["final_distance_m"]) == again["final_distance_m"]
    assert float(row["start_distance_m"]) > 15.0  # the fields put the source 20-35 m from the start


def test_every_class_draws_a_field_with_a_global_maximum_away_from_the_start() -> None:
    for kind in seek_benchmark.CLASSES:
        for index in range(3):
            field = ScalarField(seek_benchmark.draw_field(kind, 1, index))
            top = field.source_position()
            assert 5.0 < np.linalg.norm(top) < 40.0, (kind, index, top)  # a decoy may be the highest
            assert field.value(top) >= field.value(np.zeros(2))


@pytest.mark.ros
def test_bad_options_are_refused_with_exit_2(tmp_path: Path) -> None:
    for args in (["--count", "0"], ["--duration", "20.01"], ["--base", str(ROOT / "scenarios" / "level_curve.yaml")]):
        proc = subprocess.run(
            [str(ROOT / "scripts" / "seek_benchmark.sh"), *args, "--out", str(tmp_path / "x")],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert proc.returncode == 2 and "error:" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
        assert not (tmp_path / "x" / "beyond.json").exists()
