"""Infotaxis in its paper's grid world (field_server.experiments.infotaxis_gridworld; docs/beyond.md,
section 10): the model's numbers, the costs of core.infotaxis against a direct transcription of their
equations, and the arrival times against OTTO's evaluation of the same world and the near-optimal policy."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.special import k0
from scipy.stats import poisson

from field_server.experiments.infotaxis_gridworld import OPTIMUM, POLICIES, REFERENCES, GridWorld, Search, evaluate, main
from swarm_agent.core.infotaxis import Outcomes, expected_entropy, space_aware_cost


def test_the_model_is_the_papers_hit_rate_with_otto_sizes() -> None:
    one, two = GridWorld(1, 2.0, 2.0), GridWorld(2, 1.0, 1.0)
    assert float(one.mean_hits(np.array(3.0))) == pytest.approx(2.0 * 4.0 / 3.0 * math.exp(-1.5))
    assert float(two.mean_hits(np.array(3.0))) == pytest.approx(k0(3.0) / math.log(2.0))
    mu1 = 2.0 * 4.0 / 3.0 * math.exp(-0.5)
    assert one.outcomes == math.ceil(mu1 + math.sqrt(mu1)) + 1 == 4
    p = one.hit_probabilities(np.array([2.0]))[:, 0]
    mu = float(one.mean_hits(np.array(2.0)))
    assert p[:3] == pytest.approx(poisson.pmf([0, 1, 2], mu)) and p.sum() == pytest.approx(1.0)
    first = one.first_hits()
    assert first.sum() == pytest.approx(1.0) and first[0] > first[1] > first[2]  # one hit is the likeliest start
    assert one.cells_per_axis() % 2 == 1 and 20 < one.cells_per_axis() < 60


def transcribed_entropy(prior: np.ndarray, likelihood: np.ndarray, found: np.ndarray) -> float:
    """Vergassola et al. 2007, eq. 2 for one action, written out: P_found 0 + sum_o P(o) S(posterior | o)."""
    p_found = prior[found].sum()
    rest = np.where(found, 0.0, prior) / (1.0 - p_found)
    total = 0.0
    for lik in likelihood:
        joint = rest * lik
        p_o = joint.sum()
        post = joint / p_o
        nz = post > 0
        total += p_o * -np.sum(post[nz] * np.log(post[nz]))
    return (1.0 - p_found) * total


def test_the_costs_are_their_equations_written_out() -> None:
    rng = np.random.default_rng(3)
    prior = rng.random(12)
    prior /= prior.sum()
    likelihoods = rng.random((3, 4, 12))
    likelihoods /= likelihoods.sum(axis=1, keepdims=True)  # P(o | cell) sums to 1 over o
    found = np.zeros((3, 12), bool)
    found[0, 2], found[1, 7] = True, True  # action 2 cannot find the source
    outcomes = Outcomes.of(prior, likelihoods, np.log(likelihoods), found)
    expected = [transcribed_entropy(prior, likelihoods[k], found[k]) for k in range(3)]
    assert expected_entropy(outcomes) == pytest.approx(expected, rel=1e-12)
    distances = rng.integers(0, 6, (3, 12)).astype(float)
    by_hand = []
    for k in range(3):
        p_found = prior[found[k]].sum()
        rest = np.where(found[k], 0.0, prior) / (1.0 - p_found)
        j = 0.0
        for lik in likelihoods[k]:
            post = rest * lik / (rest * lik).sum()
            bits = -np.sum(post[post > 0] * np.log2(post[post > 0]))
            j += (rest * lik).sum() * math.log2(np.sum(post * distances[k]) + 2.0 ** (bits - 1.0) - 0.5)
        by_hand.append((1.0 - p_found) * j)
    assert space_aware_cost(outcomes, distances) == pytest.approx(by_hand, rel=1e-12)


def test_a_searcher_certain_of_the_source_beside_it_steps_onto_it() -> None:
    """Once the posterior is certain every move leaves it so: stepping onto the source and stepping away both
    cost 0 in eq. 2, and the tie goes to the move that finds it (without that, 1.1 % of 1-D episodes went back
    and forth beside the source for good)."""
    world = GridWorld(1, 2.0, 2.0)
    n = world.cells_per_axis()
    search = Search(world, n)
    posterior = np.zeros(n)
    posterior[n - 1] = 1.0
    assert search.choose(posterior, (n - 2,), POLICIES["infotaxis"]) == (n - 1,)  # (n - 3 is the first move)


def test_infotaxis_agrees_with_ottos_evaluation_and_space_aware_lands_just_above_the_optimum() -> None:
    """1-D, L = 2, I = 2: infotaxis within 10 % of OTTO's mean arrival (or in its interval), no episode failing
    and never arriving within 10 % as rarely (without the tie rule: 2 of these 300 fail, 1.2e-5); space-aware
    infotaxis, which Loisy & Eloy find near-optimal, just above the optimum (7.15 steps), never below it (that
    would mean our world is not theirs), and sooner than infotaxis."""
    world = GridWorld(1, 2.0, 2.0)
    info = evaluate(world, "infotaxis", 300, seed=5)
    otto = REFERENCES[(1, 2.0, 2.0, "infotaxis")]
    assert otto.agrees(info)["mean_arrival_steps"] and info["failed_episodes"] == 0  # OTTO: none of 16000
    assert info["p_never_arrives"] == pytest.approx(otto.p_never_arrives, rel=0.1)
    optimum = OPTIMUM[(1, 2.0, 2.0)].mean_arrival_steps
    aware = evaluate(world, "space_aware", 300, seed=5)
    lo, hi = aware["mean_arrival_interval"]
    assert lo < optimum * 1.1 and hi > optimum  # the optimum's +10 % band and the interval meet
    assert aware["p_never_arrives"] < 1e-6 and info["mean_arrival_interval"][0] > hi


def test_the_command_writes_the_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--episodes", "3", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "infotaxis_gridworld.json").exists()
    assert "| 1 | 2 | 2 | space_aware |" in capsys.readouterr().out
