"""Infotaxis (core.infotaxis; docs/beyond.md, section 8): the posterior's Bayes update, the choice of the leg
that is expected to teach most, the stopping rule, and pooled searchers in a filament plume."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
import yaml
from test_plume_methods import LIMITS, SOURCE, plume_scenario

from conftest import SCENARIOS
from field_server.batch import run_batch
from field_server.experiments.plume_searchers import AVERAGED_SWARM, INFOTAXIS_SWARM, kept_apart, run_infotaxis
from field_server.metrics import min_interagent_distance
from swarm_agent.core import infotaxis
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario import load_scenario, scenario_from_dict
from swarm_agent.core.scenario.gas_schema import HitModel, InfotaxisConfig

CONFIG = InfotaxisConfig(grid_radius_m=10.0, decision_s=1.0)
CELLS = infotaxis.grid(CONFIG)
WIND = np.array([[1.0, 0.0]])  # blowing towards +x


def test_the_hit_probability_is_the_papers_encounter_rate_and_largest_downwind() -> None:
    c = dataclasses.replace(CONFIG, diffusivity=1.0, lifetime_s=20.0, hit_rate=2.0)
    source = np.array([[0.0, 0.0]])
    at = np.array([[4.0, 0.0], [-4.0, 0.0], [0.0, 4.0]])  # downwind, upwind, crosswind of it
    p = -np.expm1(-infotaxis.hit_rates(c, at, np.repeat(WIND, 3, axis=0), source)[:, 0])
    length = np.sqrt(20.0 / (1.0 + 20.0 / 4.0))  # lambda
    from scipy.special import k0

    mu = 2.0 * np.exp(np.array([4.0, -4.0, 0.0]) / 2.0) * k0(4.0 / length)
    assert p == pytest.approx(1.0 - np.exp(-mu), rel=1e-9)
    assert p[0] > p[2] > p[1]


def test_a_miss_lowers_the_cells_upwind_and_a_hit_raises_them() -> None:
    n = 1
    state = infotaxis.InfotaxisState.initial(n, n, len(CELLS))
    alone = SwarmGraph.star(0)  # one robot, nobody to pool
    here, reading = np.array([[0.0, 0.0]]), np.array([0.0])
    upwind = np.flatnonzero(np.all(np.isclose(CELLS, [-3.0, 0.0]), axis=1))[0]
    downwind = np.flatnonzero(np.all(np.isclose(CELLS, [3.0, 0.0]), axis=1))[0]
    c = dataclasses.replace(CONFIG, upwind_prior=False)
    for reading_value, sign in ((0.0, -1), (1.0, 1)):
        s = state
        for _ in range(20):  # one period of 1 s at 20 Hz
            _, s = infotaxis.step(c, s, 0.05, alone, np.arange(n), here, reading + reading_value, WIND)
        p = infotaxis.normalised(s.log_posterior[0])
        assert sign * (p[upwind] - p[downwind]) > 0.0
        assert s.steps == 0 and not s.samples.any() and not s.hit.any()  # the period was closed
    with_prior = infotaxis.step(CONFIG, state, 0.05, alone, np.arange(n), here, reading, WIND)[1]
    assert np.all(with_prior.log_posterior[0, CELLS[:, 0] > 0.0] < -1e8)  # the prior: only upwind cells


def entropy(weights: np.ndarray) -> np.ndarray:
    q = weights / weights.sum(axis=-1, keepdims=True)
    return -np.sum(q * np.log(q), axis=-1)


def expected_entropy_written_out(prior: np.ndarray, cells: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Eq. 2 without its found term, for a searcher's five leg ends under WIND: sum over hit and miss of
    P(outcome) S(posterior | outcome), ``prior`` (A,) over ``cells`` (A, 2)."""
    p = -np.expm1(-infotaxis.hit_rates(CONFIG, ends, np.repeat(WIND, 5, axis=0), cells))
    rho = p @ prior
    return rho * entropy(prior * p) + (1 - rho) * entropy(prior * (1 - p))


def test_the_chosen_leg_is_the_least_expected_entropy_and_a_sure_posterior_is_homed_on() -> None:
    posterior = np.full((1, len(CELLS)), 1.0 / len(CELLS))
    wanted, settled = infotaxis.choose_legs(CONFIG, posterior, np.zeros((1, 2)), WIND)
    directions = infotaxis.legs(WIND)[0]
    expected = expected_entropy_written_out(posterior[0], CELLS, CONFIG.speed * CONFIG.decision_s * directions)
    assert np.allclose(wanted[0], directions[np.argmin(expected)]) and not settled[0]
    sure = np.zeros((1, len(CELLS)))
    sure[0, np.flatnonzero(np.all(np.isclose(CELLS, [-5.0, 2.0]), axis=1))[0]] = 1.0
    wanted, settled = infotaxis.choose_legs(CONFIG, sure, np.zeros((1, 2)), WIND)
    assert settled[0] and np.allclose(wanted[0], np.array([-5.0, 2.0]) / np.hypot(5.0, 2.0))


def test_a_settled_searcher_that_probes_flies_the_cheapest_leg_that_ends_near_the_mode() -> None:
    """probe_radius_m: settled on a mode at itself (0.6 of the posterior; 0.4 two cells upwind), a searcher holds
    without it, and with it flies the least expected entropy among the legs that end near the mode (all five
    within 2 m, only "stay" within 0.5 m); one far from its mode still flies to it."""
    posterior = np.zeros((1, len(CELLS)))
    for cell, weight in (([0.0, 0.0], 0.6), ([-2.0, 0.0], 0.4)):
        posterior[0, np.flatnonzero(np.all(np.isclose(CELLS, cell), axis=1))[0]] = weight
    here = np.zeros((1, 2))
    wanted, settled = infotaxis.choose_legs(CONFIG, posterior, here, WIND)
    assert settled[0] and np.allclose(wanted[0], 0.0)  # at the mode: it holds
    directions = infotaxis.legs(WIND)[0]
    support = np.flatnonzero(posterior[0])
    expected = expected_entropy_written_out(posterior[0, support], CELLS[support], directions)  # legs of 1 m
    probing = dataclasses.replace(CONFIG, probe_radius_m=2.0)
    wanted, settled = infotaxis.choose_legs(probing, posterior, here, WIND)
    assert settled[0] and np.allclose(wanted[0], directions[np.argmin(expected)])
    assert np.allclose(wanted[0], [-1.0, 0.0])  # upwind, between the two hypotheses: the leg that tells them apart
    wanted, _ = infotaxis.choose_legs(dataclasses.replace(CONFIG, probe_radius_m=0.5), posterior, here, WIND)
    assert np.allclose(wanted[0], 0.0)  # only "stay" ends within 0.5 m
    far = np.array([[6.0, 0.0]])  # 6 m downwind: no leg ends within 2 m of the mode
    wanted, settled = infotaxis.choose_legs(probing, posterior, far, WIND)
    assert settled[0] and np.allclose(wanted[0], [-1.0, 0.0])  # homing at full speed


def test_space_aware_legs_minimise_loisy_and_eloys_cost_written_out() -> None:
    """J = log2(D + 2^(H - 1) - 1/2) expected over hit and miss, H in bits, D the mean distance in legs."""
    config = dataclasses.replace(CONFIG, space_aware=True)
    weights = np.exp(-np.linalg.norm(CELLS - [-6.0, 3.0], axis=1) / 3.0)  # a posterior upwind and to the left
    posterior = (weights / weights.sum())[None, :]
    wanted, _ = infotaxis.choose_legs(config, posterior, np.zeros((1, 2)), WIND)
    directions = infotaxis.legs(WIND)[0]
    ends = config.speed * config.decision_s * directions
    p = -np.expm1(-infotaxis.hit_rates(config, ends, np.repeat(WIND, 5, axis=0), CELLS))
    cost = np.zeros(5)
    for k in range(5):
        for likelihood in (p[k], 1.0 - p[k]):
            joint = posterior[0] * likelihood
            post = joint / joint.sum()
            bits = -np.sum(post * np.log2(post))
            mean_legs = np.sum(post * np.linalg.norm(CELLS - ends[k], axis=1)) / (config.speed * config.decision_s)
            cost[k] += joint.sum() * np.log2(mean_legs + 2.0 ** (bits - 1.0) - 0.5)
    assert np.allclose(wanted[0], directions[np.argmin(cost)])
    assert np.argmin(cost) in (1, 2)  # upwind or to the left, where the posterior lies


def test_the_posterior_weighs_its_hit_models_by_how_well_they_predicted_the_hits() -> None:
    """Two models, the config's (R = 3) and a sparse one (R = 0.1): hits drawn from either model's own
    encounter rate for a source at (-4, 1), read by one robot sweeping 8 m downwind of it for 300 s, leave most
    of the posterior on the model that drew them (Bayesian model averaging; measured 1.00 and 0.92)."""
    sparse = HitModel(CONFIG.diffusivity, CONFIG.lifetime_s, 0.1)
    c = dataclasses.replace(CONFIG, upwind_prior=False, alternative_models=(sparse,))
    cells, models = infotaxis.support(c)
    assert cells.shape == (2 * len(CELLS), 2) and models is not None and np.array_equal(np.bincount(models), [len(CELLS)] * 2)
    source, alone = np.array([[-4.0, 1.0]]), SwarmGraph.star(0)
    for truth in (0, 1):  # the config's model, the sparse one
        rng, s = np.random.default_rng(7), infotaxis.InfotaxisState.initial(1, 1, len(cells))
        for k in range(300):
            here = np.array([[4.0, 6.0 * np.sin(k / 10.0)]])
            mu = infotaxis.hit_rates(c, here, WIND, source, np.array([truth]))[0, 0]
            hit = rng.random() < -np.expm1(-mu)
            s = infotaxis.step(c, s, 1.0, alone, np.arange(1), here, np.array([float(hit)]), WIND)[1]
        p = infotaxis.normalised(s.log_posterior)
        assert p[0, models == truth].sum() > 0.9, p[0, models == truth].sum()
        over_cells = infotaxis.marginal(c, p)[0]
        if truth == 0:  # the dense model's hits also place the source (measured: 1.5 m; the sparse one's 5.2 m)
            assert over_cells @ np.linalg.norm(CELLS - source, axis=1) < 2.5


def test_a_model_weighed_twice_changes_nothing() -> None:
    """The config's model as its own alternative: the posterior over the cells and every leg are the one
    model's (the joint entropy is the cells' plus log 2)."""
    twice = dataclasses.replace(CONFIG, alternative_models=(HitModel(CONFIG.diffusivity, CONFIG.lifetime_s, CONFIG.hit_rate),))
    alone = SwarmGraph.star(0)
    states = {c: infotaxis.InfotaxisState.initial(1, 1, len(infotaxis.support(c)[0])) for c in (CONFIG, twice)}
    for k in range(40):
        here, hit = np.array([[3.0 - 0.2 * k, 0.5 * k % 3.0]]), np.array([float(k % 4 == 0)])
        legs = {}
        for c in (CONFIG, twice):
            legs[c], states[c] = infotaxis.step(c, states[c], 1.0, alone, np.arange(1), here, hit, WIND)
        assert np.array_equal(legs[CONFIG], legs[twice])
    one, two = (infotaxis.marginal(c, infotaxis.normalised(states[c].log_posterior)) for c in (CONFIG, twice))
    assert np.max(np.abs(one - two)) < 1e-12


def test_pooled_infotaxis_finds_a_meandering_plumes_source_and_stays_there_within_the_limits() -> None:
    """Seven robots 30 m downwind of scenarios/beyond/filament_meandering.yaml's plume, each pooling its graph
    neighbours' hits (the benchmark's INFOTAXIS_SWARM): the centroid ends within 1 m, in the last 5 s (measured:
    1.5 m after 70 s, 3.9 m at 110 s, 0.3 m at 130 s, 0.03 m at 150 s)."""
    run = run_infotaxis(plume_scenario(150.0, body=LIMITS), INFOTAXIS_SWARM, pooled=True, record_every=20)
    centroid = np.linalg.norm(run.positions[:, :, :2].mean(axis=1) - SOURCE, axis=-1)
    assert centroid[0] > 25.0 and centroid[-5:].max() < 1.0, centroid[::10]  # in, and still there at the end
    assert np.linalg.norm(run.velocities, axis=-1).max() <= 1.0 + 1e-9


def test_infotaxis_needs_anemometers() -> None:
    scenario = plume_scenario(5.0)
    bare = scenario.replaced(sensors=dataclasses.replace(scenario.world.sensors, anemometer_noise_std=None))
    with pytest.raises(ScenarioError, match=r"infotaxis: the agents steer by the wind; give them anemometers"):
        run_infotaxis(bare)


def test_the_shipped_swarm_infotaxis_is_the_benchmarks() -> None:
    """scenarios/beyond/infotaxis_swarm.yaml's infotaxis section holds the benchmark's INFOTAXIS_SWARM (pooled),
    and the benchmark's searcher flies that mission as run_batch does (both through the one step)."""
    sc = load_scenario(SCENARIOS / "beyond/infotaxis_swarm.yaml").replaced(duration_s=20.0)
    info = sc.mission.infotaxis
    assert info is not None and dataclasses.replace(info, grid_centre=(0.0, 0.0)) == dataclasses.replace(
        INFOTAXIS_SWARM, grid_centre=(0.0, 0.0)
    )
    searched = run_infotaxis(sc, INFOTAXIS_SWARM, pooled=True)
    assert np.array_equal(run_batch(sc).positions, searched.positions)


def test_the_shipped_averaged_infotaxis_is_the_benchmarks() -> None:
    """scenarios/beyond/infotaxis_averaged.yaml holds the benchmark's AVERAGED_SWARM: four hit models; its robots
    are kept apart as the benchmark's infotaxis_swarm_averaged_apart keeps them (plume_searchers.kept_apart)."""
    mission = load_scenario(SCENARIOS / "beyond/infotaxis_averaged.yaml").mission
    info = mission.infotaxis
    assert mission.controller == kept_apart(mission.controller) and mission.controller.k_a > 0
    assert info is not None and len(info.alternative_models) == 3
    assert dataclasses.replace(info, grid_centre=(0.0, 0.0)) == dataclasses.replace(AVERAGED_SWARM, grid_centre=(0.0, 0.0))


def test_bad_infotaxis_sections_name_the_key() -> None:
    data = yaml.safe_load((SCENARIOS / "beyond/infotaxis_swarm.yaml").read_text())
    model = {"diffusivity": 1.0, "lifetime_s": 9.0, "hit_rate": 0.5}
    good = dict(data, infotaxis=dict(data["infotaxis"], alternative_models=[model]))
    read = scenario_from_dict(good).mission.infotaxis
    assert read is not None and read.alternative_models == (HitModel(1.0, 9.0, 0.5),)
    for change, message in (
        ({"cell_m": 0.1}, "infotaxis.cell_m: a grid of half-width 40.0 m at 0.1 m has 641601 cells"),
        ({"grid_centre": [1.0]}, "infotaxis.grid_centre: expected a list of 2 numbers"),
        ({"settle_mass": 2.0}, "infotaxis.settle_mass: 2.0 is a share of the posterior"),
        ({"probe_radius_m": -1.0}, "infotaxis.probe_radius_m: -1.0 must be at least 0.0"),
        ({"pool": True}, "infotaxis.pool: unknown key"),
        ({"alternative_models": {"hit_rate": 1.0}}, "infotaxis.alternative_models: expected a list"),
        ({"alternative_models": [{"diffusivity": 1.0, "lifetime_s": 9.0}]}, "alternative_models[0].hit_rate: missing"),
        ({"alternative_models": [model, dict(model, hit_rate=-1)]}, "alternative_models[1].hit_rate: -1 must be positive"),
        ({"alternative_models": [dict(model, rate=2)]}, "infotaxis.alternative_models[0].rate: unknown key"),
        ({"alternative_models": [model] * 6}, "6561 cells, 45927 with 6 alternative_models; at most 40000"),
    ):
        bad = dict(data, infotaxis=dict(data["infotaxis"], **change))
        with pytest.raises(ScenarioError, match=re.escape(message)):
            scenario_from_dict(bad)
    with pytest.raises(ScenarioError, match="infotaxis: each agent flies its own search"):
        scenario_from_dict(dict(data, plume_search={}))
    no_wind = dict(data, sensors={k: v for k, v in data["sensors"].items() if k != "anemometer"})
    with pytest.raises(ScenarioError, match=re.escape("infotaxis: the agents steer by the wind")):
        scenario_from_dict(no_wind)


def test_the_shipped_swarm_infotaxis_keeps_its_robots_apart_by_their_proximity_sensors() -> None:
    """The swarm's infotaxis flies no formation, so its agents meet at the posterior's mode. The shipped scenario's
    controller.k_a adds eq. (6.3)'s push from the agents each one's proximity sensor sees (within 1.5 m) to its
    leg. Started 10 m downwind of the source, 40 s: measured, the closest pair stays 0.99 m apart and the centroid
    ends 2.0 m from the source; without the push, 0.007 m and 3.1 m."""
    sc = load_scenario(SCENARIOS / "beyond/infotaxis_swarm.yaml")
    assert sc.mission.senses_nearby_agents and sc.mission.controller.avoidance_radius == 0.5
    start = np.array(sc.world.initial_positions) + [-16.0, 12.0]
    sc = sc.replaced(duration_s=40.0, initial_positions=tuple(tuple(p) for p in start.tolist()))
    apart = run_batch(sc)
    together = run_batch(sc.replaced(controller=dataclasses.replace(sc.mission.controller, k_a=0.0)))
    after_start = apart.time > 3.0
    assert min_interagent_distance(apart.positions[after_start]) > 0.45
    assert min_interagent_distance(together.positions[after_start]) < 0.1  # what the push prevents
    plume = sc.world.field.filaments
    assert plume is not None
    assert np.linalg.norm(apart.positions[-1, :, :2].mean(axis=0) - np.array(plume.sources[0])) < 3.0


def test_only_an_own_search_keeps_double_integrators_apart() -> None:
    """controller.k_a on double integrators: an own search reads the proximity sensor for it; the formation's laws
    have no avoidance for them, so a formation mission with k_a is refused, naming the key."""
    data = yaml.safe_load((SCENARIOS / "beyond/infotaxis_swarm.yaml").read_text())
    assert scenario_from_dict(data).mission.senses_nearby_agents
    no_push = dict(data, controller=dict(data["controller"], k_a=0.0))
    assert not scenario_from_dict(no_push).mission.senses_nearby_agents
    crowded = dict(data, agents=dict(data["agents"], initial_positions=[[0.3 * i, 0.0] for i in range(7)]))
    with pytest.raises(ScenarioError, match=r"agents \d and \d start 0.3 m apart, inside the avoidance radius"):
        scenario_from_dict(crowded)
    formation = {k: v for k, v in data.items() if k != "infotaxis"}
    with pytest.raises(ScenarioError, match=re.escape("controller.k_a / controller.k_o: avoidance is implemented for")):
        scenario_from_dict(formation)
