import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import ArrayLike

from swarm_agent.core import consensus, graph

ADJ = graph.adjacency(7, graph.THESIS_FIG_1_4_EDGES)
NEIGHBOURS = graph.neighbour_lists(ADJ)


def run_filter(kind: str, beta: float, inputs: ArrayLike, x0: ArrayLike, period: float) -> np.ndarray:
    x, out = np.array(x0, float), []
    for u in np.asarray(inputs, float):
        out.append(x)
        x = consensus.filter_step(kind, x, u, graph.SwarmGraph.from_adjacency(ADJ), beta, period)
    return np.array(out)


def test_modified_filter_tracks_each_agents_own_input_at_dc() -> None:
    u = np.arange(7.0) * 1.5 - 2.0
    x = run_filter("modified", 1.4, [u] * 4000, np.zeros(7), 0.005)
    assert_allclose(x[-1], u, atol=1e-9)
    f, g = consensus.filter_matrices("modified", ADJ, 1.4)
    assert_allclose(-np.linalg.solve(f, g), np.eye(7), atol=1e-12)  # DC gain is one


def test_olfati_saber_filter_has_no_unit_dc_gain() -> None:
    f, g = consensus.filter_matrices("olfati_saber", ADJ, 1.0)
    assert np.max(np.abs(-np.linalg.solve(f, g) - np.eye(7))) > 0.1


@pytest.mark.parametrize("kind", ["modified", "olfati_saber"])
def test_the_step_on_the_swarm_equals_the_equation_and_each_agents_star(kind: str) -> None:
    rng = np.random.default_rng(2)
    x, u = rng.normal(size=(7, 2)), rng.normal(size=(7, 2))
    whole = consensus.filter_step(kind, x, u, graph.SwarmGraph.from_adjacency(ADJ), 1.2, 0.01)
    beta = 1.2 if kind == "modified" else 1.0
    sign = 1.0 if kind == "modified" else -1.0
    for i, n in enumerate(NEIGHBOURS):
        # eq. (3.4) / (3.3) written out for agent i
        rate = beta * (sign * (u[i] - u[n]).sum(axis=0) - (x[i] - x[n]).sum(axis=0) + (1 + len(n)) * (u[i] - x[i]))
        assert_allclose(whole[i], x[i] + 0.01 * rate, atol=1e-12)
        star = graph.SwarmGraph.star(len(n))
        rows = [i, *n]
        assert_allclose(consensus.filter_step(kind, x[rows], u[rows], star, 1.2, 0.01)[0], whole[i], atol=1e-12)


def test_euler_limit_matches_the_bandwidth() -> None:
    limit = consensus.euler_stability_limit("modified", ADJ, 1.4)
    assert limit == pytest.approx(2.0 / consensus.modified_filter_bandwidth(ADJ, 1.4))


@pytest.mark.long  # the three signals of Sec. 3.3 for their whole length: 15-25 s here
@pytest.mark.parametrize("signal", ["r_a", "r_b", "r_c"])
def test_modified_filter_beats_olfati_saber_on_the_section_3_3_signals(signal: str) -> None:
    period = 0.001
    t = np.arange(0.0, 20.0, period)
    r = {
        "r_a": 5 + np.sin(t) + np.sin(2 * t + 3) + np.sin(5 * t + 4),
        "r_b": 5 + np.sin(2 * t),
        "r_c": 5 + np.sin(5 * t),
    }[signal]
    variance = np.array([0.5, 0.29, 0.15, 0.3, 0.45, 0.4, 0.6])
    rng = np.random.default_rng(0)
    u = r[:, None] + np.sqrt(variance) * rng.standard_normal((len(t), 7))
    x0 = [0, 2, 4, 6, 8, 10, 12]
    after = t >= 5.0
    errors = {}
    for label, kind, beta in (("os", "olfati_saber", 1.0), ("b1.4", "modified", 1.4), ("b2.5", "modified", 2.5)):
        x = run_filter(kind, beta, u, x0, period)
        errors[label] = float(np.sqrt(np.mean((x[after] - r[after, None]) ** 2)))
    print(signal, {k: round(v, 3) for k, v in errors.items()})
    assert errors["b1.4"] < errors["os"] and errors["b2.5"] < errors["os"]
