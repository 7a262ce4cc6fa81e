import numpy as np
import pytest
from numpy.testing import assert_allclose

from swarm_agent.core import graph
from swarm_agent.core.consensus import modified_filter_bandwidth

THESIS = graph.adjacency(7, graph.THESIS_FIG_1_4_EDGES)
HEXAGON = np.array([[0, 0], [-3, 6], [-6, 0], [-3, -6], [3, -6], [6, 0], [3, 6]], float)


def test_thesis_graph_spectrum_matches_the_quoted_lambda_2() -> None:
    assert graph.algebraic_connectivity(THESIS) == pytest.approx(1.382, abs=5e-4)
    assert_allclose(graph.laplacian_spectrum(THESIS), [0, 1.382, 1.382, 2.586, 3.618, 3.618, 5.414], atol=5e-4)


def test_laplacian_properties() -> None:
    lap = graph.laplacian(THESIS)
    assert_allclose(lap.sum(axis=1), 0.0)
    assert_allclose(lap, lap.T)
    nl = graph.normalised_laplacian(THESIS)
    assert_allclose(nl.sum(axis=1), 0.0, atol=1e-12)
    assert_allclose(np.diag(nl), 1.0)


def test_bandwidths_of_reading_notes() -> None:
    assert modified_filter_bandwidth(THESIS, 1.4) == pytest.approx(12.97, abs=0.01)
    assert modified_filter_bandwidth(THESIS, 2.5) == pytest.approx(23.16, abs=0.01)


def test_assumption_1_holds_for_the_thesis_formation() -> None:
    assert graph.assumption_1_violations(THESIS, HEXAGON) == []


def test_assumption_1_reports_disconnection_one_neighbour_and_collinearity() -> None:
    a = graph.adjacency(4, [(1, 2), (3, 4)])
    problems = graph.assumption_1_violations(a, np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float))
    assert any("not connected" in p for p in problems)
    assert any("agent 1 has 1 neighbour" in p for p in problems)
    line = np.array([[0, 0], [1, 0], [2, 0]], float)
    problems = graph.assumption_1_violations(graph.adjacency(3, [(1, 2), (2, 3), (1, 3)]), line)
    assert any("collinear" in p for p in problems)


def test_components_and_neighbours() -> None:
    a = graph.adjacency(5, [(1, 2), (2, 3), (4, 5)])
    assert graph.connected_components(a) == [[1, 2, 3], [4, 5]]
    assert not graph.is_connected(a)
    assert graph.neighbour_lists(THESIS)[0] == [1, 3, 5]
