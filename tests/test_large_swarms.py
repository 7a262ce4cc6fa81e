"""Large swarms in the schema and the batch simulator: generated formations, graphs and start positions
(validated like written ones), the O(edges) all-agent operations, and recording every K-th step."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose
from scipy.spatial.distance import pdist

from conftest import SCENARIOS
from field_server import batch_cli
from field_server.batch import run_batch
from field_server.trajectories import Trajectories
from swarm_agent.core import graph
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import generators, load_scenario, scenario_from_dict


def test_lattices_and_ring_have_the_spacing_and_start_at_agent_1() -> None:
    for points in (generators.triangular_lattice(61, 6.0), generators.square_lattice(50, 6.0), generators.ring(12, 6.0)):
        assert np.min(pdist(points)) == pytest.approx(6.0)
    hexagon = generators.triangular_lattice(7, 6.0)  # the centre and its first ring: the thesis' Table 4.1 shape
    assert_allclose(hexagon[0], [0.0, 0.0], atol=1e-12)
    assert_allclose(np.hypot(*hexagon[1:].T), 6.0)
    assert_allclose(generators.triangular_lattice(61, 6.0), generators.triangular_lattice(61, 6.0))  # deterministic


def test_generated_graphs_are_undirected_connected_and_as_asked() -> None:
    points = generators.triangular_lattice(100, 6.0)
    knn = graph.adjacency(100, generators.knn_edges(points, 6))
    assert knn.sum(axis=1).min() >= 6 and graph.is_connected(knn) and np.array_equal(knn, knn.T)
    lattice = graph.adjacency(100, generators.radius_edges(points, 6.5))
    assert lattice.sum(axis=1).max() == 6  # an inner agent of the triangular lattice has 6 neighbours
    delaunay = graph.adjacency(100, generators.delaunay_edges(points))
    assert graph.is_connected(delaunay) and graph.assumption_1_violations(delaunay, points) == []
    ring = graph.adjacency(10, generators.ring_edges(10))
    assert ring.sum(axis=1).tolist() == [2] * 10 and graph.is_connected(ring)
    complete = graph.adjacency(7, generators.complete_edges(7))
    assert complete.sum() == 7 * 6 and np.array_equal(complete, 1 - np.eye(7))  # every pair, no self-loop


def test_a_scenario_on_the_complete_graph_links_every_pair() -> None:
    data = yaml.safe_load((SCENARIOS / "beyond" / "infotaxis_swarm.yaml").read_text())
    data["graph"] = {"generator": "complete"}
    edges = scenario_from_dict(data).mission.edges
    assert sorted(edges) == [(i, j) for i in range(1, 8) for j in range(i + 1, 8)]


def swarm_100() -> dict[str, Any]:
    return yaml.safe_load((SCENARIOS / "swarm_100.yaml").read_text())


def test_a_generated_scenario_loads_seeded_and_its_mission_is_checked() -> None:
    a, b = load_scenario(SCENARIOS / "swarm_100.yaml"), load_scenario(SCENARIOS / "swarm_100.yaml")
    assert a.n_agents == 100 and a == b
    start = np.array(a.world.initial_positions)
    assert np.max(np.hypot(*start.T)) <= 40.0 and len(a.mission.edges) >= 300
    data = swarm_100()
    data["seed"] = 2
    assert scenario_from_dict(data).world.initial_positions != a.world.initial_positions


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d["formation"]["offsets"].update(generator="spiral"), r"formation\.offsets\.generator: 'spiral' is not"),
        (lambda d: d["formation"]["offsets"].update(count=2), r"formation\.offsets\.count: 2 agent\(s\)"),
        (lambda d: d["formation"]["offsets"].update(count=5000), r"formation\.offsets\.count: 5000 agents; at most 2000"),
        (lambda d: d["graph"].update(k=200), r"graph\.k: 200 is outside 2\.\.99"),
        (lambda d: d.update(graph={"generator": "ring"}), r"graph: thesis Assumption 1 does not hold: .*collinear"),
        (lambda d: d.update(graph={"generator": "radius", "radius": 3.0}), r"graph: .*not connected"),
        (lambda d: d["graph"].update(preset="thesis_fig_1_4"), r"graph: give exactly one of 'preset'"),
        (lambda d: d["agents"]["initial_positions"].update(spread=-1), r"agents\.initial_positions\.spread: -1 must be positive"),
    ],
    ids=["generator", "too_few", "too_many", "knn_k", "ring_collinear", "radius_cut", "two_graphs", "spread"],
)
def test_bad_generators_name_the_field(change: Any, message: str) -> None:
    data = swarm_100()
    change(data)
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(data)


def test_the_sparse_all_agent_operations_equal_the_dense_ones() -> None:
    rng = np.random.default_rng(3)
    points = generators.triangular_lattice(200, 4.0)
    a = graph.adjacency(200, generators.knn_edges(points, 6))
    g = graph.SwarmGraph.from_adjacency(a)
    x = rng.standard_normal((200, 2))
    assert_allclose(g.laplacian @ x, graph.laplacian(a) @ x, atol=1e-12)
    assert_allclose(g.sum_per_agent(x[g.cols]), a @ x, atol=1e-12)
    assert [g.neighbours(i).tolist() for i in (0, 57, 199)] == [np.flatnonzero(a[i]).tolist() for i in (0, 57, 199)]


def test_recording_every_kth_step_keeps_those_rows_of_the_same_run() -> None:
    sc = load_scenario(SCENARIOS / "default.yaml").replaced(duration_s=5.05)
    every, tenth = run_batch(sc), run_batch(sc, record_every=10)
    assert len(tenth.time) == 12 and tenth.time[-1] == pytest.approx(5.05)  # steps 0, 10, ..., 100 and the last (101)
    assert np.array_equal(tenth.positions[:-1], every.positions[:-1:10]) and np.array_equal(
        tenth.positions[-1], every.positions[-1]
    )
    assert np.array_equal(tenth.gradients, every.gradients[::10]) and np.array_equal(tenth.commands, every.commands[::10])


@pytest.mark.long
def test_simulate_runs_the_1000_agent_scenario_recording_every_kth_step_by_default(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """simulate.sh's command line (in process) on scenarios/swarm_1000.yaml, shortened to 2 s (200 steps): a
    large run keeps every K-th step by default, and says so. At the shipped 200 s that is every 10th step."""
    assert batch_cli.default_record_every(20_000, 1000) == 10 and batch_cli.default_record_every(6000, 7) == 1
    monkeypatch.setattr(batch_cli, "RECORDED_AGENT_STEPS", 20_000)  # 200 steps x 1000 agents: every 10th
    data = yaml.safe_load((SCENARIOS / "swarm_1000.yaml").read_text())
    scenario = tmp_path / "swarm_1000.yaml"
    scenario.write_text(yaml.safe_dump(dict(data, duration_s=2.0)))
    out = tmp_path / "batch"
    assert batch_cli.main([str(scenario), "--out", str(out)]) == 0
    assert "recording every 10-th step" in capsys.readouterr().out
    traj = Trajectories.load(out / "trajectories.npz")
    assert traj.positions.shape == (21, 1000, 2) and traj.time[-1] == pytest.approx(2.0)
    assert json.loads((out / "summary.json").read_text())["steps"] == 200
    assert (out / "trajectories.png").exists()
    assert batch_cli.main([str(scenario), "--out", str(tmp_path / "every"), "--record-every", "1", "--no-figures"]) == 0
    assert Trajectories.load(tmp_path / "every" / "trajectories.npz").positions.shape == (201, 1000, 2)
