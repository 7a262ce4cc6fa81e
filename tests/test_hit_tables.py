"""Measured hit tables as infotaxis' hit models (core.infotaxis.table_hit_rates; docs/beyond.md, section 15):
the table read in the searcher's wind frame, beyond its offsets, over longer periods, in the posterior, and
what a scenario may say of one."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import SCENARIOS
from field_server.experiments import hit_table
from field_server.experiments.plume_searchers import AVERAGED_SWARM, tabled_swarm
from swarm_agent.core import infotaxis
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import load_scenario, scenario_from_dict
from swarm_agent.core.scenario.gas_schema import HitModel, HitTable, InfotaxisConfig

CONFIG = InfotaxisConfig(grid_radius_m=10.0, decision_s=1.0, diffusivity=0.5, lifetime_s=50.0, hit_rate=2.0)
ALONG = tuple(float(x) for x in np.arange(-4.0, 20.01, 0.25))
ACROSS = tuple(float(y) for y in np.arange(0.0, 8.01, 0.25))


def sampled(config: InfotaxisConfig) -> HitTable:
    """The config's encounter-rate model sampled as a table, with the wind along +x at 1 m/s."""
    xs, ys = np.meshgrid(ALONG, ACROSS, indexing="ij")
    at = np.stack([xs.ravel(), ys.ravel()], axis=1)
    mu = infotaxis.hit_rates(config, at, np.tile([1.0, 0.0], (len(at), 1)), np.zeros((1, 2)))[:, 0]
    p = -np.expm1(-mu).reshape(xs.shape)
    return HitTable(ALONG, ACROSS, tuple(tuple(float(v) for v in row) for row in p))


def test_a_table_of_a_model_predicts_the_model_in_any_wind_direction() -> None:
    table = sampled(CONFIG)
    wind = np.array([np.cos(2.0), np.sin(2.0)])  # the table's +x turned into this wind
    turn = np.array([[wind[0], -wind[1]], [wind[1], wind[0]]])
    rng = np.random.default_rng(3)
    offsets = np.column_stack([rng.uniform(-3.0, 19.0, 200), rng.uniform(-7.5, 7.5, 200)])
    offsets = offsets[np.linalg.norm(offsets, axis=1) > 1.0]  # (near the source K0 is too steep for 0.25-m steps)
    source = np.array([[5.0, -2.0]])
    at = source + offsets @ turn.T
    winds = np.tile(wind, (len(at), 1))
    mu_model = infotaxis.hit_rates(CONFIG, at, winds, source)[:, 0]
    mu_table = infotaxis.table_hit_rates(CONFIG, table, at, winds, source)[:, 0]
    assert -np.expm1(-mu_table) == pytest.approx(np.clip(-np.expm1(-mu_model), 1e-3, 1 - 1e-3), abs=0.01)


def test_beyond_its_offsets_a_table_gives_its_floor_or_its_last_row() -> None:
    table = HitTable((0.0, 10.0), (0.0, 2.0), ((0.5, 0.25), (0.2, 0.1)))
    at = np.array([[-1.0, 0.0], [30.0, 0.0], [5.0, 3.0], [5.0, -1.0], [30.0, 1.0]])
    p = -np.expm1(-infotaxis.table_hit_rates(CONFIG, table, at, np.tile([1.0, 0.0], (5, 1)), np.zeros((1, 2)))[:, 0])
    floor = infotaxis.TABLE_FLOOR
    assert p == pytest.approx([floor, 0.2, floor, 0.5 * (0.35 + 0.175), 0.15], rel=1e-9)


def test_a_longer_period_sees_a_hit_unless_every_second_of_it_misses() -> None:
    table = HitTable((0.0, 10.0), (0.0, 2.0), ((0.5, 0.25), (0.2, 0.1)), period_s=1.0)
    longer = dataclasses.replace(CONFIG, decision_s=3.0)
    mu = infotaxis.table_hit_rates(longer, table, np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 2)))
    assert -np.expm1(-mu[0, 0]) == pytest.approx(1.0 - 0.5**3, rel=1e-12)


def test_the_posterior_tells_a_table_from_the_model_that_gave_the_hits() -> None:
    """Hits drawn from a table that differs from the config's model (hits only close behind the source) put
    the posterior on the table; drawn from the model, on the model."""
    narrow = HitTable((0.0, 3.0, 3.5), (0.0, 1.0, 1.5), ((0.9, 0.9, 0.0), (0.9, 0.9, 0.0), (0.0, 0.0, 0.0)))
    config = dataclasses.replace(CONFIG, alternative_models=(narrow,))
    cells, models = infotaxis.support(config)
    source = np.array([[2.0, 0.0]])
    rng = np.random.default_rng(5)
    for truth, model in ((1, narrow), (0, HitModel(CONFIG.diffusivity, CONFIG.lifetime_s, CONFIG.hit_rate))):
        log_posterior = np.zeros(len(cells))
        for _ in range(150):
            at = source + rng.uniform([-2.0, -3.0], [6.0, 3.0], size=(1, 2))
            p = -np.expm1(-infotaxis.model_hit_rates(config, model, at, np.array([[1.0, 0.0]]), source)[0, 0])
            mu = infotaxis.hit_rates(config, at, np.array([[1.0, 0.0]]), cells, models)[0]
            log_posterior += np.log(-np.expm1(-mu)) if rng.random() < p else -mu
        weights = infotaxis.normalised(log_posterior[None])[0].reshape(2, -1).sum(axis=1)
        assert weights[truth] > 0.95


def test_the_shipped_tables_are_the_benchmarks_and_peak_at_the_source() -> None:
    """scenarios/beyond/infotaxis_tables.yaml holds the benchmark's infotaxis_swarm_tabled (plume_searchers):
    the averaged swarm's models with the intermittent plume's measured table in place of its fit."""
    info = load_scenario(SCENARIOS / "beyond/infotaxis_tables.yaml").mission.infotaxis
    assert info is not None and info == dataclasses.replace(tabled_swarm(), grid_centre=info.grid_centre)
    kinds = [type(m) for m in info.alternative_models]
    assert kinds == [HitModel, HitModel, HitTable] and info.alternative_models[:2] == AVERAGED_SWARM.alternative_models[:2]
    table = info.alternative_models[2]
    assert isinstance(table, HitTable)
    axis = dict(zip(table.along_m, (row[0] for row in table.probability), strict=True))
    assert axis[0.0] > 0.4 and axis[0.0] > axis[2.0] > axis[10.0] > axis[40.0] and axis[-2.0] < 0.05


def test_bad_hit_tables_name_the_key() -> None:
    data = yaml.safe_load((SCENARIOS / "beyond/infotaxis_swarm.yaml").read_text())
    table = {"along_m": [0.0, 5.0], "across_m": [0.0, 2.0], "probability": [[0.5, 0.2], [0.3, 0.1]]}
    good = dict(data, infotaxis=dict(data["infotaxis"], alternative_models=[table]))
    read = scenario_from_dict(good).mission.infotaxis
    assert read is not None and read.alternative_models == (HitTable((0.0, 5.0), (0.0, 2.0), ((0.5, 0.2), (0.3, 0.1))),)
    where = "infotaxis.alternative_models[0]"
    for change, message in (
        ({"along_m": [5.0, 0.0]}, f"{where}.along_m: [5.0, 0.0]: at least two offsets, strictly ascending"),
        ({"across_m": [-1.0, 2.0]}, f"{where}.across_m: starts at -1.0; the offsets across the wind count from 0"),
        ({"probability": [[0.5, 0.2]]}, f"{where}.probability: 1 rows; one per along_m offset (2)"),
        ({"probability": [[0.5, 0.2], [0.3]]}, f"{where}.probability[1]: expected 2 probabilities"),
        ({"probability": [[0.5, 1.5], [0.3, 0.1]]}, f"{where}.probability[0]: 1.5 is a probability: at most 1"),
        ({"probability": [[0.5, -0.1], [0.3, 0.1]]}, f"{where}.probability[0][1]: -0.1"),
        ({"period_s": 0}, f"{where}.period_s: 0 must be positive"),
        ({"hit_rate": 2.0}, f"{where}.hit_rate: unknown key"),
    ):
        bad = dict(data, infotaxis=dict(data["infotaxis"], alternative_models=[dict(table, **change)]))
        with pytest.raises(ScenarioError, match=re.escape(message)):
            scenario_from_dict(bad)


def test_a_measured_table_reads_back_into_a_scenario_as_it_was_measured(tmp_path: Path) -> None:
    """field_server.experiments.hit_table on a laminar plume (30 s per calibration seed): hits on the axis
    downwind, none upwind or far across; its YAML is what a scenario's alternative_models reads."""
    table = hit_table.measured_table("filament_laminar", duration_s=30.0)
    p = np.array(table.probability)
    assert p.shape == (len(table.along_m), len(table.across_m)) and table.across_m[0] == 0.0
    along = {x: k for k, x in enumerate(table.along_m)}
    assert p[along[5.0], 0] > 0.8 and p[along[-2.0]].max() == 0.0 and p[along[5.0], -1] == 0.0
    models = yaml.safe_load(hit_table.as_yaml({"filament_laminar": table}))
    data = yaml.safe_load((SCENARIOS / "beyond/infotaxis_swarm.yaml").read_text())
    data["infotaxis"]["alternative_models"] = models
    read = scenario_from_dict(data).mission.infotaxis
    assert read is not None and read.alternative_models == (table,)
    hit_table.plot_tables({"filament_laminar": table}, tmp_path / "tables.png")
    assert (tmp_path / "tables.png").stat().st_size > 10_000
