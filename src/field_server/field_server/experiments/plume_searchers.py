"""The plume searchers that fly without the swarm's formation, in the batch simulator: the benchmark's settings.

Surge-cast (core.surge_cast) and infotaxis (core.infotaxis): each robot of the scenario runs it from its own
readings and its own anemometer, without communication (one robot is the single-robot baseline, N robots
are N independent searchers, as many as the swarm), or, for the swarm's infotaxis, pooling the hits of its
neighbours on the scenario's graph. Each is a mission section (``surge_cast``, ``infotaxis``) flown through
core.step by the batch simulator, the nodes and the benchmark alike, on the same truth (field, plume, MOX
sensors, noise, the bodies' limits) the swarm's runs use, so every method meets the same plumes.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from pathlib import Path

import numpy as np

from field_server.batch import run_batch
from field_server.trajectories import Trajectories
from swarm_agent.core.scenario import ControllerConfig, FormationScaleConfig, Scenario, checks, generators, load_scenario
from swarm_agent.core.scenario.gas_schema import HitModel, InfotaxisConfig, SurgeCastConfig

# The benchmark's surge-cast: core.surge_cast's defaults. field_server.experiments.plume_tuning's grid (48 combinations, seed
# 1001) found none better beyond chance: 0-2 of 30 single-robot successes each (docs/beyond.md, section 7).
SURGE_CAST = SurgeCastConfig()
# Its classic stepwise form (core.stepwise_surge_cast) with the defaults of the implementation it follows (2 s
# measuring, 1-m steps), not tuned.
SURGE_CAST_STEPWISE = SurgeCastConfig(stepwise=True)


# The benchmark's infotaxis, single and pooled: the best of field_server.experiments.plume_tuning's grid of the model's
# diffusivity, lifetime and rate (27 combinations, seed 1001; docs/beyond.md, section 8).
INFOTAXIS = InfotaxisConfig(diffusivity=0.25, lifetime_s=50.0, hit_rate=10.0)
INFOTAXIS_SWARM = InfotaxisConfig(diffusivity=0.25, lifetime_s=100.0, hit_rate=10.0)

# The swarm's infotaxis with its hit model fitted to each class's measured hits (field_server.experiments.hit_model,
# seeds 3001-3003, which the benchmark does not fly; the lifetime ran to the fit's bound, e^8 s; docs/beyond.md,
# section 11): an oracle that knows its plume's class, to tell how much of infotaxis' failure is its model.
CALIBRATED_SWARM = {
    "filament_laminar": replace(INFOTAXIS_SWARM, diffusivity=0.0605, lifetime_s=2981.0, hit_rate=55.4),
    "filament_meandering": replace(INFOTAXIS_SWARM, diffusivity=0.852, lifetime_s=2981.0, hit_rate=1.67),
    "filament_intermittent": replace(INFOTAXIS_SWARM, diffusivity=2.27, lifetime_s=2981.0, hit_rate=0.109),
    "filament_two_sources": replace(INFOTAXIS_SWARM, diffusivity=0.852, lifetime_s=2981.0, hit_rate=1.67),  # meandering's
}
# The swarm's infotaxis weighing the benchmark's model and the three classes' fits at once, none known to be the
# plume's: the hits and misses choose (Bayesian model averaging, core.infotaxis; docs/beyond.md, section 14).
AVERAGED_SWARM = replace(
    INFOTAXIS_SWARM,
    alternative_models=tuple(
        HitModel(c.diffusivity, c.lifetime_s, c.hit_rate)
        for c in (CALIBRATED_SWARM[k] for k in ("filament_laminar", "filament_meandering", "filament_intermittent"))
    ),
)
# The same choosing its legs by space-aware infotaxis' cost (Loisy & Eloy 2022): on seed 1001 it reached the
# meandering and two-source sources sooner and the intermittent one less often (docs/beyond.md, section 14).
AVERAGED_SPACE_AWARE_SWARM = replace(AVERAGED_SWARM, space_aware=True)

TABLES_SCENARIO = Path(__file__).resolve().parents[4] / "scenarios" / "beyond" / "infotaxis_tables.yaml"


@functools.cache
def tabled_swarm() -> InfotaxisConfig:
    """The averaged swarm with the intermittent plume's measured hit table (field_server.experiments.hit_table,
    seeds 3001-3003) in place of its fitted model, as scenarios/beyond/infotaxis_tables.yaml holds it: on the
    tuning seed 1001 it ended at the intermittent source in 9 of 12 fields, the averaged swarm in 7
    (docs/beyond.md, section 15)."""
    info = load_scenario(TABLES_SCENARIO).mission.infotaxis
    if info is None:
        raise ValueError(f"{TABLES_SCENARIO} has no infotaxis section")
    return replace(info, grid_centre=INFOTAXIS_SWARM.grid_centre)


PROBE_RADIUS_M = 2.0  # the probing swarm's: the settle radius (1 m held 17 of seed 1001's 20 meandering fields, 2 m 19)


def probing_swarm() -> InfotaxisConfig:
    """The tabled swarm whose settled agents keep probing within PROBE_RADIUS_M of the mode instead of holding on
    it (core.infotaxis.choose_legs): on the tuning seed 1001 it held 19 of 20 meandering fields at 150 s, the
    tabled swarm 16 (docs/beyond.md, section 16)."""
    return replace(tabled_swarm(), probe_radius_m=PROBE_RADIUS_M)


def heard_by_all(scenario: Scenario) -> Scenario:
    """``scenario`` on the complete graph (core.scenario.generators.complete_edges): each agent hears every other,
    so the swarm's infotaxis pools every agent's hits (docs/beyond.md, section 17)."""
    return scenario.replaced(edges=tuple(generators.complete_edges(len(scenario.world.initial_positions))))


def kept_apart(controller: ControllerConfig) -> ControllerConfig:
    """``controller`` with the push that keeps own searchers apart in the shipped infotaxis scenarios (k_a = 1,
    eq. (6.3) within 0.5-1.5 m of what each robot's proximity sensor sees; core.step). The benchmark's searchers
    are points (k_a = 0) but for the methods that say otherwise (seek_benchmark.PUSHED_APART)."""
    return replace(controller, k_a=1.0, avoidance_radius=0.5, detection_radius=1.5)


def run_surge_cast(scenario: Scenario, config: SurgeCastConfig = SURGE_CAST, record_every: int = 1) -> Trajectories:
    """Every robot of ``scenario`` (double integrators with anemometers) casting and surging alone: the mission
    with a ``surge_cast`` section, flown by the batch simulator through core.step (as the agents fly it).

    Steps 0, K, 2K, ... (K = ``record_every``) and the final state are kept."""
    return run_batch(searching(scenario, surge_cast=config), record_every=record_every).trajectories()


def searching(scenario: Scenario, **search: InfotaxisConfig | SurgeCastConfig) -> Scenario:
    """``scenario`` whose agents each fly the given search of their own (no formation: its adaptive scale and
    plume search off), validated again (a search needs anemometers and double integrators)."""
    sc = scenario.replaced(formation_scale=FormationScaleConfig(), plume_search=None, infotaxis=None, surge_cast=None)
    sc = sc.replaced(**search)
    checks.check_mission(sc.mission)
    checks.check_world(sc)
    return sc


def run_infotaxis(
    scenario: Scenario, config: InfotaxisConfig = INFOTAXIS, pooled: bool = False, record_every: int = 1
) -> Trajectories:
    """Every robot of ``scenario`` searching by infotaxis: alone, or ``pooled`` with its graph neighbours' hits;
    the mission with an ``infotaxis`` section, flown by the batch simulator through core.step.

    The grid is centred on the robots' start centroid. Steps 0, K, 2K, ... (K = ``record_every``) and the final
    state are kept."""
    centre = np.asarray(scenario.world.initial_positions, float)[:, :2].mean(axis=0)
    config = replace(config, grid_centre=(float(centre[0]), float(centre[1])), pool_neighbours=pooled)
    return run_batch(searching(scenario, infotaxis=config), record_every=record_every).trajectories()
