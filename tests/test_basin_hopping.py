"""Basin hopping (swarm_agent.core.basin_hopping, docs/beyond.md section 18): the hops agreed by max-consensus, the
return to the highest maximum, a bad neighbour's count, the search's time limit, the scenario section, and the
shipped scenario flown in batch against the thesis' formation without it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from conftest import SCENARIOS
from field_server.batch import run_batch
from swarm_agent.core import basin_hopping
from swarm_agent.core.basin_hopping import CLIMB, LEG, RETURN, HopState
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.graph import SwarmGraph, adjacency
from swarm_agent.core.scenario import BasinHoppingConfig, CommandKind, SwarmCommand, load_scenario, scenario_from_dict
from swarm_agent.core.step import OwnReadings, OwnState, StackInputs, StepInputs, advance
from swarm_agent.core.swarm_command import CommandBook

PATH = SwarmGraph.from_adjacency(adjacency(3, ((1, 2), (2, 3))))  # 0 - 1 - 2
CONFIG = BasinHoppingConfig(leg_angles_deg=(0.0, 90.0), warm_up_s=1.0)
PERIOD = 0.1
UPHILL = np.tile([0.0, 1.0], (3, 1))  # what the thesis' law steers by, every agent


def step(
    state: HopState,
    positions: np.ndarray,
    velocities: np.ndarray,
    values: np.ndarray,
    time: float = 0.0,
    config: BasinHoppingConfig = CONFIG,
    shared: np.ndarray | None = None,
) -> tuple[np.ndarray, HopState]:
    hops = state.hops if shared is None else shared
    return basin_hopping.hop_step(config, state, hops, PATH, positions, velocities, values, UPHILL, time, PERIOD)


def climbed(state: HopState, moving: np.ndarray) -> HopState:
    """``state`` after its warm-up, the agents ``moving`` at 1 m/s in their averaged velocity, the others still."""
    return dataclasses.replace(state, climbed_s=np.full(3, 2.0), mean_velocity=np.where(moving[:, None], [1.0, 0.0], 0.0))


def test_a_stall_anywhere_moves_every_agent_on_one_link_per_step() -> None:
    positions = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    state = climbed(HopState.initial(3), np.array([False, True, True]))  # agent 0 has stopped (H.1)
    still = np.zeros((3, 2))
    moving = np.tile([1.0, 0.0], (3, 1))
    velocities = np.where(np.array([True, False, False])[:, None], still, moving)
    seen = []
    for _ in range(3):
        direction, state = step(state, positions, velocities, np.array([2.0, 2.0, 2.0]))
        seen.append(state.hops.tolist())
    assert seen == [[1, 0, 0], [1, 1, 0], [1, 1, 1]]  # (H.2): max-consensus, a link a step
    assert (state.phase == LEG).all()
    # the first leg goes straight on from where each started (H.4): here the start is the first maximum itself,
    # so the heading falls back to +x; every agent flies it, not the gradient
    np.testing.assert_allclose(direction, np.tile([1.0, 0.0], (3, 1)))


def test_after_its_legs_the_formation_returns_to_the_highest_maximum_it_found() -> None:
    config = dataclasses.replace(CONFIG, leg_angles_deg=(0.0,), leg_m=5.0)
    state = climbed(HopState.initial(3), np.zeros(3, bool))
    first = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    _, state = step(state, first, np.zeros((3, 2)), np.full(3, 3.0), config=config, shared=np.ones(3, int))
    np.testing.assert_array_equal(state.best_position, first)  # (H.3): 3.0 is the best so far
    away = first + [20.0, 5.0]  # the leg's end, then a climb to a lower maximum
    state = climbed(dataclasses.replace(state, phase=np.full(3, CLIMB, np.int8)), np.zeros(3, bool))
    direction, state = step(state, away, np.zeros((3, 2)), np.full(3, 2.0), config=config)
    assert state.hops.tolist() == [2, 2, 2] and (state.phase == RETURN).all()  # (H.5): the legs are done
    np.testing.assert_array_equal(state.best_position, first)  # 2.0 did not replace 3.0
    np.testing.assert_allclose(direction, np.tile(-np.array([20.0, 5.0]) / np.hypot(20.0, 5.0), (3, 1)))
    direction, state = step(state, first + 0.5, np.zeros((3, 2)), np.full(3, 3.0), config=config)
    assert (state.phase == CLIMB).all()  # back within arrive_m: it climbs (and stays) there
    np.testing.assert_allclose(direction, UPHILL)


def test_a_neighbour_claiming_billions_of_hops_moves_no_one_but_to_its_own_best() -> None:
    state = climbed(HopState.initial(3), np.ones(3, bool))
    huge = np.array([0, 4_000_000_000, 0])
    direction, state = step(state, np.zeros((3, 2)), np.ones((3, 2)), np.full(3, 1.0), shared=huge)
    assert state.hops.max() == len(CONFIG.leg_angles_deg) + 1  # (H.2) is capped at H + 1
    # no leg, and a return to the best the agent itself found: here the point it stands on, so it climbs on
    np.testing.assert_allclose(direction, UPHILL)


def test_the_search_ends_at_search_s_and_each_agent_flies_back_to_its_best() -> None:
    config = dataclasses.replace(CONFIG, search_s=30.0)
    state = climbed(HopState.initial(3), np.zeros(3, bool))
    first = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    _, state = step(state, first, np.zeros((3, 2)), np.full(3, 3.0), config=config, shared=np.ones(3, int))
    assert (state.phase == LEG).all()
    direction, state = step(state, first + [0.0, 8.0], np.ones((3, 2)), np.full(3, 2.0), time=29.9, config=config)
    assert (state.phase == LEG).all()  # before search_s the leg goes on
    direction, state = step(state, first + [0.0, 8.0], np.ones((3, 2)), np.full(3, 2.0), time=30.0, config=config)
    assert (state.phase == RETURN).all()
    np.testing.assert_allclose(direction, np.tile([0.0, -1.0], (3, 1)))


def hopping_dict(**section: object) -> dict:
    data = yaml.safe_load((SCENARIOS / "beyond" / "basin_hopping.yaml").read_text())
    data["basin_hopping"] = section
    return data


@pytest.mark.parametrize(
    "change, message",
    [
        ({"leg_angles_deg": [0.0, "left"]}, r"basin_hopping\.leg_angles_deg\[1\]: 'left' is not a finite number"),
        ({"leg_angles_deg": [0.0] * 13}, r"basin_hopping\.leg_angles_deg: 13 legs; give at most 12"),
        ({"leg_m": 0.0}, r"basin_hopping\.leg_m: 0\.0 must be positive"),
        ({"legs": 3}, r"basin_hopping\.legs: unknown key"),
    ],
)
def test_a_bad_basin_hopping_section_names_the_field(change: dict, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(hopping_dict(**change))


def test_basin_hopping_with_the_adaptive_scale_is_refused_with_what_to_remove() -> None:
    data = hopping_dict() | {"formation_scale": {"max_scale": 4}}
    with pytest.raises(ScenarioError, match=r"basin_hopping: .*formation_scale\); use mode\.kind source_seeking without"):
        scenario_from_dict(data)


def test_the_shipped_scenario_leaves_the_decoy_the_thesis_formation_stays_on() -> None:
    scenario = load_scenario(SCENARIOS / "beyond" / "basin_hopping.yaml")
    source = np.array(scenario.world.field.components[0].center)  # the global maximum is the broad source's
    ends = {}
    for name, sc in (("hopping", scenario), ("thesis", scenario.replaced(basin_hopping=None))):
        run = run_batch(sc, record_every=20)
        ends[name] = float(np.linalg.norm(run.positions[-1, :, :2].mean(axis=0) - source))
    assert ends["thesis"] > 20.0  # on the decoy at (9.4, -0.1)
    assert ends["hopping"] < 1.0


def test_on_a_command_to_track_a_level_curve_the_hops_wait_as_they_were() -> None:
    mission = load_scenario(SCENARIOS / "beyond" / "basin_hopping.yaml").mission
    n, positions = mission.n_agents, np.array(mission.offsets, float) + [5.0, 0.0]
    graph = SwarmGraph.from_adjacency(mission.adjacency())
    values = 2.0 - 0.01 * positions[:, 0]  # a slope: the gradient points to -x, the leg below to +y
    still = np.zeros((n, 2))  # stalled: seeking, this concludes a maximum (H.1)
    stack = StackInputs(positions, positions, values, values, still, np.ones(n), positions - [5.0, 0.0], hops=np.ones(n, int))
    readings = OwnReadings(np.zeros(n), np.zeros((n, 0)), [])
    centred = stack.offsets - stack.offsets.mean(axis=0)
    book = CommandBook(mission)
    book.add(SwarmCommand(sequence=1, kind=CommandKind.TRACK, switch_s=0.0, psi_ref=1.0))
    climbing = dataclasses.replace(HopState.initial(n), hops=np.ones(n, int), climbed_s=np.full(n, 20.0))
    state = dataclasses.replace(OwnState.initial(mission, n), hopping=climbing)
    tracking = advance(mission, state, StepInputs(graph, stack, readings, 1.0, 20, centred, book.flying(1.0))).state.hopping
    seeking = advance(mission, state, StepInputs(graph, stack, readings, 1.0, 20, centred, None)).state.hopping
    assert tracking is climbing  # the level-curve law flies; the count, the phase and the memory wait
    assert seeking is not None and seeking.hops.tolist() == [2] * n and (seeking.phase == LEG).all()
