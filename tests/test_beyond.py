"""Beyond the thesis (docs/beyond.md): the new field types and the adaptive formation scale, as core
functions and through the batch simulator (the per-agent controllers equal it: test_agent_controller.py;
the lockstep ROS run too: test_runtime.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from conftest import SCENARIOS
from field_server.batch import run_batch
from field_server.fields import ScalarField
from field_server.metrics import formation_errors, summarise, summary_table
from swarm_agent.core import flocking, formation_scale
from swarm_agent.core.formation_scale import ARMED, CHECKED, EXPANDING, ScaleState
from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario import FieldConfig, FormationScaleConfig, GaussianComponent, UniformSignal, load_scenario
from swarm_agent.core.scenario.schema import Plume, SpatialNoise

ADAPTIVE = SCENARIOS / "beyond" / "spatial_noise_adaptive.yaml"


def numerical_gradient(field: ScalarField, points: np.ndarray, h: float = 1e-5) -> np.ndarray:
    return np.stack(
        [(field.value(points + d) - field.value(points - d)) / (2 * h) for d in (np.array([h, 0.0]), np.array([0.0, h]))],
        axis=-1,
    )


def noise(seed: int = 1, amplitude: float = 0.3) -> SpatialNoise:
    return SpatialNoise(amplitude, 3.0, ((-60.0, -60.0), (60.0, 60.0)), seed)


def test_spatial_noise_has_its_standard_deviation_and_correlation_and_is_fixed_by_its_seed() -> None:
    field = ScalarField(FieldConfig((), spatial_noise=noise()))
    points = np.random.default_rng(0).uniform(-40, 40, (4000, 2))
    values = field.value(points)
    assert 0.25 < values.std() < 0.35  # amplitude 0.3, sampled at 4000 points
    correlation = np.corrcoef(values, field.value(points + [3.0, 0.0]))[0, 1]
    assert 0.45 < correlation < 0.7  # exp(-1/2) = 0.61 at one correlation length (the grid's jitter blurs it)
    assert np.array_equal(ScalarField(FieldConfig((), spatial_noise=noise())).value(points), values)
    assert not np.allclose(ScalarField(FieldConfig((), spatial_noise=noise(seed=2))).value(points), values)


def test_a_noise_of_amplitude_zero_on_a_uniform_signal_has_no_source() -> None:
    field = ScalarField(FieldConfig((), uniform_signal=UniformSignal(5.0, ()), spatial_noise=noise(amplitude=0.0)))
    assert not field.has_source and np.all(np.isnan(field.source_position()))
    assert np.allclose(field.value(np.zeros((3, 2))), 5.0)


def test_gradient_and_hessian_of_a_noisy_field_and_a_plume_are_its_derivatives() -> None:
    plume = Plume((10.0, 0.0), (-1.0, 0.3), 0.5, 2.0, 40.0, 2.0)
    components = (GaussianComponent(3.0, (20.0, 10.0), (15.0, 15.0)),)
    field = ScalarField(FieldConfig(components, spatial_noise=noise(), plume=plume))
    points = np.random.default_rng(1).uniform(-30, 30, (50, 2))
    assert np.max(np.abs(field.gradient(points) - numerical_gradient(field, points))) < 1e-6
    h = 1e-5
    columns = [(field.gradient(points + d) - field.gradient(points - d)) / (2 * h) for d in np.eye(2) * h]
    assert np.max(np.abs(field.hessian(points) - np.stack(columns, axis=-1))) < 1e-5


def test_a_plume_peaks_at_its_peak_near_its_source_and_stretches_downwind() -> None:
    plume = Plume((30.0, 10.0), (-1.0, 0.0), 0.5, 2.0, 60.0, 3.0)
    field = ScalarField(FieldConfig((), plume=plume))
    top = field.source_position()
    assert field.value(top) == pytest.approx(3.0, abs=1e-9)
    assert np.linalg.norm(top - plume.source) < 1.5 * plume.source_width  # the puffs' overlap peaks a little downwind
    downwind, upwind, across = field.value(np.array([[20.0, 10.0], [40.0, 10.0], [30.0, 20.0]]))
    assert downwind > 0.3 and upwind < 1e-3 * downwind and across < 1e-2 * downwind


@pytest.mark.long
def test_the_global_maximum_of_several_sources_is_the_highest_and_moves_with_the_field() -> None:
    components = tuple(
        GaussianComponent(a, c, (6.0, 6.0)) for a, c in ((1.0, (0.0, 0.0)), (2.5, (40.0, 10.0)), (2.0, (-30.0, 30.0)))
    )
    field = ScalarField(FieldConfig(components))
    assert np.linalg.norm(field.source_position() - [40.0, 10.0]) < 1e-3
    moving = ScalarField(FieldConfig(components + (GaussianComponent(0.1, (5.0, 5.0), (1.0, 1.0)),), source_velocity=(0.5, -0.2)))
    assert np.linalg.norm(moving.source_position(10.0) - ([40.0, 10.0] + np.array([5.0, -2.0]))) < 1e-3
    noisy = ScalarField(FieldConfig(components, spatial_noise=noise(amplitude=0.05)))  # 1600 terms: the grid search
    top = noisy.source_position()
    assert np.linalg.norm(top - [40.0, 10.0]) < 3.0
    grid = np.stack(np.meshgrid(np.linspace(30, 50, 201), np.linspace(0, 20, 201)), axis=-1).reshape(-1, 2)
    assert noisy.value(top) >= noisy.value(grid).max() - 1e-9  # nothing on a 0.1 m grid around it is higher


def scale_config(hold_time_s: float = 10.0) -> FormationScaleConfig:
    return FormationScaleConfig(enabled=True, velocity_window_s=1.0, expand_time_s=2.0, hold_time_s=hold_time_s)


def test_a_stalled_agent_widens_an_escaping_one_keeps_its_scale_a_checked_one_narrows() -> None:
    cfg, period = scale_config(hold_time_s=1.0), 0.1
    offsets = np.zeros((3, 2))
    state = ScaleState.initial(3, 2)
    moving = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])  # agents 1 and 2 travel, agent 3 stands
    for k in range(40):  # 4 s: past the warm-up (2 s)
        state = formation_scale.scale_step(state, np.zeros(3), moving, np.zeros((3, 2)), offsets, k, cfg, period)
    assert list(state.phase) == [ARMED, ARMED, EXPANDING]
    assert state.scale[0] == 1.0 and state.scale[2] > 1.0
    stopped = np.zeros((3, 2))
    for k in range(40, 120):
        state = formation_scale.scale_step(state, np.zeros(3), stopped, np.zeros((3, 2)), offsets, k, cfg, period)
    assert list(state.phase) == [CHECKED] * 3  # each widened to S, held, and concluded
    assert np.max(state.scale) < cfg.max_scale
    escaped = formation_scale.scale_step(state, np.zeros(3), stopped, np.full((3, 2), 20.0), offsets, 120, cfg, period)
    assert list(escaped.phase) == [ARMED] * 3  # moved on more than the re-arm distance


def test_a_formation_started_wide_travels_wide_and_its_first_stall_checks_at_the_widest_then_narrows() -> None:
    """s_0 = S (the benchmark's coarse_to_fine): armed at the widest, it keeps S while it travels; its first stall
    starts the check where S is on the ramp (tau = P), so it concludes T_h later, not P + T_h, and narrows."""
    cfg, period = scale_config(hold_time_s=1.0), 0.1
    offsets, positions = np.zeros((2, 2)), np.zeros((2, 2))
    state = ScaleState.initial(2, 2, cfg.max_scale)
    for k in range(40):  # 4 s travelling
        state = formation_scale.scale_step(state, np.zeros(2), np.ones((2, 2)), positions, offsets, k, cfg, period)
    assert list(state.phase) == [ARMED, ARMED] and list(state.scale) == [cfg.max_scale] * 2
    phases = []
    for k in range(40, 100):  # then standing
        state = formation_scale.scale_step(state, np.zeros(2), np.zeros((2, 2)), positions, offsets, k, cfg, period)
        phases.append(int(state.phase[0]))
    expanding, checked = phases.index(EXPANDING), phases.index(CHECKED)
    assert (checked - expanding) * period == pytest.approx(cfg.hold_time_s, abs=period + 1e-9)
    assert list(state.phase) == [CHECKED] * 2 and np.all(state.scale < cfg.max_scale)


def test_the_vectorised_scale_step_equals_it_agent_by_agent() -> None:
    cfg, period, rng = scale_config(), 0.05, np.random.default_rng(3)
    graph = SwarmGraph.from_adjacency(np.array([[0, 1, 1, 0], [1, 0, 1, 1], [1, 1, 0, 1], [0, 1, 1, 0]], dtype=float))
    offsets = rng.normal(size=(4, 2))
    whole = ScaleState.initial(4, 2)
    rows = [ScaleState.initial(1, 2) for _ in range(4)]
    for k in range(300):
        velocities, positions = rng.normal(scale=0.2, size=(4, 2)), rng.normal(size=(4, 2)) * k * 0.01
        scales = np.array([r.scale[0] for r in rows])
        new_rows = []
        for i, r in enumerate(rows):
            agreement = np.array([sum(scales[j] - scales[i] for j in graph.neighbours(i))])
            new_rows.append(
                formation_scale.scale_step(
                    r, agreement, velocities[i : i + 1], positions[i : i + 1], offsets[i : i + 1], k, cfg, period
                )
            )
        rows = new_rows
        whole = formation_scale.scale_step(
            whole, -(graph.laplacian @ whole.scale), velocities, positions, offsets, k, cfg, period
        )
    assert np.max(whole.scale) > 1.5  # the run widened
    assert np.max(np.abs(whole.scale - [r.scale[0] for r in rows])) < 1e-12
    assert list(whole.phase) == [int(r.phase[0]) for r in rows]


def test_on_a_field_with_one_maximum_the_scale_returns_to_one_and_neighbours_agree() -> None:
    noisy = load_scenario(ADAPTIVE)
    smooth = noisy.replaced(field=dataclasses.replace(noisy.world.field, spatial_noise=None))
    r = run_batch(smooth, record_every=10)
    source = ScalarField(smooth.world.field).source_position()
    assert np.linalg.norm(r.positions[-1, :, :2].mean(axis=0) - source) < 0.5
    assert r.formation_scales.max() > 3.5  # it looked wide once, at the source
    assert np.max(np.abs(r.formation_scales[-1] - 1.0)) < 0.02  # and came back
    edges = np.array(noisy.mission.edges) - 1
    assert np.max(np.abs(r.formation_scales[:, edges[:, 0]] - r.formation_scales[:, edges[:, 1]])) < 0.2


@pytest.mark.long
def test_on_the_noisy_field_the_adaptive_swarm_finds_the_source_and_the_fixed_one_stalls() -> None:
    adaptive = load_scenario(ADAPTIVE)
    fixed = adaptive.replaced(formation_scale=FormationScaleConfig())
    source = ScalarField(adaptive.world.field).source_position()
    ends = {}
    for name, sc in (("adaptive", adaptive), ("fixed", fixed)):
        r = run_batch(sc, record_every=50)
        ends[name] = float(np.linalg.norm(r.positions[-1, :, :2].mean(axis=0) - source))
    assert ends["adaptive"] < 2.0 < 10.0 < ends["fixed"], ends


def test_springs_hold_neighbours_at_their_rest_length_and_the_free_formation_finds_the_source() -> None:
    r_nb = np.array([[3.0, 0.0], [0.0, 1.0], [0.0, 2.0]])  # farther than, nearer than, at the rest length 2
    star = SwarmGraph.star(3)
    assert np.allclose(flocking.spring_term(np.vstack([np.zeros(2), r_nb]), star, 2.0)[0], [1.0, -1.0])
    assert np.array_equal(flocking.spring_term(np.zeros((2, 2)), SwarmGraph.star(1), 2.0), np.zeros((1, 2)))  # no direction
    sc = load_scenario(SCENARIOS / "beyond" / "free_formation.yaml")
    r = run_batch(sc, record_every=10)
    source = ScalarField(sc.world.field).source_position()
    assert np.linalg.norm(r.positions[-1, :, :2].mean(axis=0) - source) < 1.0
    edges = np.array(sc.mission.edges) - 1
    lengths = np.linalg.norm(r.positions[:, edges[:, 0]] - r.positions[:, edges[:, 1]], axis=-1)
    assert np.max(np.abs(lengths[len(lengths) // 10 :] - sc.mission.free_spacing)) < 0.4  # after the first 15 s


def test_the_formation_error_of_a_scaled_formation_is_taken_at_its_scale_and_a_free_one_has_none() -> None:
    offsets = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
    widened = 3.0 * offsets + [5.0, 5.0]
    assert np.max(formation_errors(widened, offsets, max_scale=4.0)) < 1e-12
    assert np.max(formation_errors(widened, offsets)) > 1.0  # against the unscaled shape it is off
    assert np.max(formation_errors(5.0 * offsets, offsets, max_scale=4.0)) > 1.0  # wider than S: off by the rest
    sc = load_scenario(SCENARIOS / "beyond" / "free_formation.yaml").replaced(duration_s=5.0)
    r = run_batch(sc)
    summary = summarise(sc, r.time, r.positions, r.velocities, r.wall_time_s)
    assert summary["formation_rms_error"] is None and "formation_rms_error" in summary_table(summary)
