"""scripts/seek_benchmark.sh: a small run writes what docs/beyond.md is made from, its numbers are the runs'
(re-run one and compare), and a Dask scheduler and worker started as processes give the same results (on two
of its classes)."""

from __future__ import annotations

import csv
import json
import socket
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from field_server.experiments import benchmark_fields, benchmark_scores, seek_benchmark
from field_server.fields import ScalarField
from swarm_agent.core.scenario import load_scenario
from swarm_agent.core.scenario.gas_schema import HitModel

SMALL = ["--count", "1", "--duration", "5"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.ros
@pytest.mark.duration(45)
def test_a_small_benchmark_writes_rates_intervals_runs_and_figures_and_a_dask_cluster_gives_the_same(tmp_path: Path) -> None:
    out = tmp_path / "local"
    proc = subprocess.run(
        [str(ROOT / "scripts" / "seek_benchmark.sh"), *SMALL, "--out", str(out)], capture_output=True, text=True, timeout=900
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads((out / "beyond.json").read_text())
    classes = list(benchmark_fields.CLASSES)
    config = {"count": 1, "seed": 1, "duration_s": 5.0, "base": seek_benchmark.BASE, "classes": classes, "starts": "one"}
    assert report["config"] == config | {"methods": list(seek_benchmark.DEFAULT_METHODS)}
    assert set(report["classes"]) == set(classes) and set(report["intermittency"]) == set(benchmark_fields.PLUME_CLASSES)
    assert report["intermittency"]["filament_laminar"] >= 0.8 > report["intermittency"]["filament_intermittent"]
    rows = list(csv.DictReader((out / "runs.csv").read_text().splitlines()))
    assert len(rows) == sum(len(set(seek_benchmark.methods_of(k)) - set(seek_benchmark.OPT_IN)) for k in classes)
    for kind, methods in report["classes"].items():
        assert set(methods) == set(seek_benchmark.methods_of(kind)) - set(seek_benchmark.OPT_IN)
        for method, m in methods.items():
            mine = [r for r in rows if r["class"] == kind and r["method"] == method]
            assert m["count"] == 1 and m["successes"] == sum(r["success"] == "True" for r in mine)
            assert m["success_rate"] == m["successes"]
            assert 0.0 <= m["interval"][0] <= m["success_rate"] <= m["interval"][1] <= 1.0
            assert (m["arrival_ratio_median"] is None) == (m["successes"] < 1)  # failures count as not arriving
            assert m["reached_rate"] == sum(r["reached"] == "True" for r in mine) >= m["success_rate"]
            curve = m["arrivals"]
            assert curve["times_s"][0] == 0.0 and curve["times_s"][-1] == 5.0 and np.all(np.diff(curve["reached"]) >= 0)
            assert curve["reached"][-1] == m["reached_rate"] and m["there_at_cut_rate"] is None  # 5 s: no 150-s cut
        assert (out / f"beyond_{kind}.png").stat().st_size > 10_000
        assert (out / f"arrivals_{kind}.png").stat().st_size > 10_000
    table = (out / "table.md").read_text()
    assert "| spatial_noise | adaptive |" in table and "| filament_meandering (" in table
    assert "| surge_cast_n |" in table and "| infotaxis_swarm |" in table
    # one row again, by hand: the same field, the same run, the same numbers
    row = next(r for r in rows if r["class"] == "spatial_noise" and r["method"] == "adaptive")
    again, _ = seek_benchmark.run_one(("spatial_noise", 0, "adaptive", 1, 5.0, str(ROOT / seek_benchmark.BASE), 0))
    assert float(row["final_distance_m"]) == again[0]["final_distance_m"]
    assert float(row["start_distance_m"]) > 15.0  # the fields put the source 20-35 m from the start
    surge = [r for r in rows if r["class"] == "filament_two_sources" and r["field"] == "0" and r["method"].startswith("surge")]
    assert float(surge[1]["final_distance_m"]) <= float(surge[0]["final_distance_m"])  # N robots: the best of them

    # The same benchmark on a scheduler and a worker of their own, on loopback
    port = free_port()
    dask = str(ROOT / ".venv" / "bin" / "dask")
    address = f"tcp://127.0.0.1:{port}"
    scheduler, worker = (
        subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)
        for argv in (
            [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            [dask, "worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--nworkers", "2", "--no-dashboard"],
        )
    )
    try:
        time.sleep(1.0)
        cluster = tmp_path / "cluster"
        some = ["spatial_noise", "filament_meandering"]  # a smooth class and a plume: every kind of run
        args = [str(ROOT / "scripts" / "seek_benchmark.sh"), *SMALL, "--out", str(cluster), "--scheduler", address]
        proc = subprocess.run([*args, "--classes", ",".join(some)], capture_output=True, text=True, timeout=900)
        assert proc.returncode == 0, proc.stderr
        there = json.loads((cluster / "beyond.json").read_text())
        assert there["classes"] == {k: report["classes"][k] for k in some}
        assert there["intermittency"] == {"filament_meandering": report["intermittency"]["filament_meandering"]}
        assert list(csv.DictReader((cluster / "runs.csv").read_text().splitlines())) == [r for r in rows if r["class"] in some]
    finally:
        for p in (worker, scheduler):
            p.terminate()
            p.wait(timeout=30)


def test_every_class_draws_a_field_with_a_source_away_from_the_start() -> None:
    for kind in benchmark_fields.CLASSES:
        for index in range(3):
            config = benchmark_fields.draw_field(kind, 1, index)
            tops = benchmark_fields.sources(config)
            assert np.all((np.linalg.norm(tops, axis=1) > 5.0) & (np.linalg.norm(tops, axis=1) < 50.0)), (kind, index, tops)
            if config.filaments is None:  # a decoy may be the highest
                assert ScalarField(config).value(tops[0]) >= ScalarField(config).value(np.zeros(2))
            else:  # the plume blows from the source towards the start
                wind = config.filaments.wind
                towards = np.deg2rad(wind.direction_deg)
                assert np.dot([np.cos(towards), np.sin(towards)], -tops[0] / np.linalg.norm(tops[0])) > np.cos(np.deg2rad(11))
                assert len(tops) == (2 if kind == "filament_two_sources" else 1)


def test_the_smooth_classes_draw_the_fields_of_the_first_benchmark() -> None:
    """Adding the plume classes left the earlier classes' fields as docs/beyond.md's table measured them."""
    noise = benchmark_fields.draw_field("spatial_noise", 1, 0).spatial_noise
    decoys = benchmark_fields.draw_field("multi_source", 1, 0).components
    assert noise is not None and len(decoys) == 3
    rng = np.random.default_rng([1, 1, 0])  # the first version's draws: angle, distance, then the noise's seed
    rng.uniform(0.0, 2.0 * np.pi), rng.uniform(*benchmark_fields.DISTANCE_M)
    assert noise.seed == int(rng.integers(0, 2**31))
    rng = np.random.default_rng([1, 2, 0])  # angle, distance, then each decoy's angle and distance
    rng.uniform(0.0, 2.0 * np.pi), rng.uniform(*benchmark_fields.DISTANCE_M)
    a, d = rng.uniform(0.0, 2.0 * np.pi), rng.uniform(*benchmark_fields.DECOY_DISTANCE_M)
    assert decoys[1].center == pytest.approx((d * np.cos(a), d * np.sin(a)))


@pytest.mark.ros
def test_bad_options_are_refused_with_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    proc = subprocess.run(  # the script passes its exit code on
        [str(ROOT / "scripts" / "seek_benchmark.sh"), "--count", "0", "--out", str(tmp_path / "x")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2 and "error:" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    for args, named in (
        (["--duration", "20.01"], "a whole number of control periods"),
        (["--classes", "filament_laminar,smoke"], "(smoke?)"),
        (["--methods", "infotaxis,moth"], "(moth?)"),
        (["--classes", "one_source", "--methods", "infotaxis"], "none of the methods flies in one_source"),
        (["--base", str(ROOT / "scenarios" / "level_curve.yaml")], "seeks sources"),
    ):
        assert seek_benchmark.main([*args, "--out", str(tmp_path / "x")]) == 2, args
        assert named in capsys.readouterr().err, args
    assert not (tmp_path / "x" / "beyond.json").exists()


def test_a_run_that_reaches_the_source_and_leaves_it_is_reached_there_at_the_cut_and_not_a_success() -> None:
    """score: reached = came within 2 m at some time (its first time), there at 150 s, success = there at the end."""
    field = benchmark_fields.draw_field("one_source", 1, 0)
    top = benchmark_fields.sources(field)[0]
    times = np.arange(0.0, 200.01, 0.5)
    away = top + np.array([10.0, 0.0])
    path = np.where(((times >= 40) & (times < 100) | (times >= 140) & (times < 160))[:, None], top, away)
    path[0] = top + np.array([30.0, 0.0])
    positions = np.repeat(path[:, None, :], 3, axis=1)  # three agents on the same spot: the centroid is there
    rows, _ = benchmark_scores.score("one_source", 0, "fixed", field, positions, times, None)
    (row,) = rows
    assert row["reached"] and row["time_to_reach_s"] == 40.0 and row["there_at_cut"] and not row["success"]
    summary = benchmark_scores.summarise(rows, 200.0, {"one_source": ("fixed",)})["one_source"]["fixed"]
    assert summary["reached_rate"] == 1.0 and summary["success_rate"] == 0.0 and summary["there_at_cut_rate"] == 1.0
    curve = summary["arrivals"]
    assert curve["reached"][curve["times_s"].index(35.0)] == 0.0 and curve["reached"][curve["times_s"].index(40.0)] == 1.0


@pytest.mark.parametrize(
    "method",
    [
        *("infotaxis_swarm_calibrated", "infotaxis_swarm_averaged", "infotaxis_swarm_averaged_space_aware"),
        *("infotaxis_swarm_averaged_apart", "infotaxis_swarm_tabled", "infotaxis_swarm_probing"),
        "infotaxis_swarm_probing_complete",
    ],
)
def test_the_opt_in_swarm_infotaxis_methods_fly_when_asked(method: str) -> None:
    (row,), _ = seek_benchmark.run_one(("filament_intermittent", 0, method, 1, 5.0, str(ROOT / seek_benchmark.BASE), 0))
    assert row["method"] == method and row["start_distance_m"] > 15.0
    assert method not in seek_benchmark.DEFAULT_METHODS  # opt-in: an oracle of the class, or 2.4-2.8 times the cost
    calibrated = seek_benchmark.CALIBRATED_SWARM["filament_intermittent"]
    assert calibrated.hit_rate < seek_benchmark.INFOTAXIS_SWARM.hit_rate / 10  # the intermittent plume's rare hits
    rates = {m.hit_rate for m in seek_benchmark.AVERAGED_SWARM.alternative_models if isinstance(m, HitModel)}  # the fits
    assert calibrated.hit_rate in rates and len(rates) == 3


def test_every_method_has_its_colour_in_the_figures() -> None:
    from field_server.plotting import METHOD_COLOURS

    assert set(seek_benchmark.METHODS) <= set(METHOD_COLOURS)
    assert len(set(METHOD_COLOURS.values())) == len(METHOD_COLOURS)  # and no two methods share one


def test_the_grid_of_nine_starts_moves_the_swarm_and_keeps_the_field() -> None:
    grid = [seek_benchmark.STARTS_OF.index(s) for s in seek_benchmark.STARTS["grid9"]]
    assert len(set(grid)) == 9 and seek_benchmark.STARTS_OF[0] == (0.0, 0.0)
    field = benchmark_fields.draw_field("one_source", 1, 0)
    top = benchmark_fields.sources(field)[0]
    base = str(ROOT / seek_benchmark.BASE)
    for start in (0, grid[0], grid[-1]):
        (row,), _ = seek_benchmark.run_one(("one_source", 0, "fixed", 1, 0.5, base, start))
        centroid = np.asarray(load_scenario(base).world.initial_positions)[:, :2].mean(axis=0)
        moved = centroid + seek_benchmark.STARTS_OF[start]
        assert row["start"] == start and row["start_distance_m"] == pytest.approx(np.linalg.norm(moved - top), abs=0.5)
