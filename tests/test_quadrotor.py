"""Quadrotor design (thesis Ch. 5): hover model, LQR inner loop, H-infinity formation controller."""

import dataclasses
import hashlib
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from field_server.batch import run_batch
from swarm_agent.core import graph, quadrotor_synthesis
from swarm_agent.core.scenario import Scenario
from swarm_agent.quadrotor_report import design_report


def test_hover_model_is_marginally_stable_and_controllable() -> None:
    m = quadrotor_synthesis.hover_model()
    assert_allclose(np.linalg.eigvals(m.a), 0.0)  # Assumption 3
    ctrb = np.hstack([np.linalg.matrix_power(m.a, k) @ m.b for k in range(quadrotor_synthesis.STATES)])
    assert np.linalg.matrix_rank(ctrb) == quadrotor_synthesis.STATES
    assert m.c.shape == (3, 12) and m.c[0, 0] == m.c[1, 2] == m.c[2, 4] == 1


def test_lqr_inner_loop_is_hurwitz() -> None:
    m = quadrotor_synthesis.hover_model()
    plant = quadrotor_synthesis.locally_stabilised(m, quadrotor_synthesis.lqr_gain(m))
    assert np.max(np.linalg.eigvals(plant.a).real) < 0


@pytest.fixture(scope="module")
def report() -> dict:
    return design_report()


def test_formation_controller_order_gamma_and_networked_stability(report: dict) -> None:
    print(report)
    assert report["controller_order"] == 19  # 12 plant + 3 W_S + 4 W_K states, as in the thesis
    assert report["gamma"] < 1.0
    assert report["a_hat_max_real_part_thesis_graph"] < 0  # eq. (5.11) Hurwitz on Fig. 1.4
    assert report["a_hat_max_real_part_any_undirected_graph"] < 0
    assert 0.01 <= report["largest_stable_period_s_thesis_graph"] < 0.02  # the scenarios run at 100 Hz


def digest(d: quadrotor_synthesis.QuadrotorDesign) -> str:
    k = d.controller
    return hashlib.sha256(b"".join(m.tobytes() for m in (d.k_l, k.a, k.b, k.c, k.d, np.array(k.gamma)))).hexdigest()


@pytest.mark.ros
@pytest.mark.duration(13)
def test_synthesis_is_bit_for_bit_reproducible_across_processes_and_through_the_cache(tmp_path: Path) -> None:
    """Processes synthesise or load K_FT themselves: they must agree exactly (the ROS == batch equality needs it)."""
    code = "from test_quadrotor import digest; from swarm_agent.core import quadrotor_synthesis as q; "
    code += "print(digest(q.synthesise_thesis_design()))"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")]))
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout.strip()
    here = digest(quadrotor_synthesis.synthesise_thesis_design())
    assert other == here
    env[quadrotor_synthesis.CACHE_ENV] = str(tmp_path)
    cached = code.replace("synthesise_thesis_design", "thesis_design")
    first = subprocess.run([sys.executable, "-c", cached], capture_output=True, text=True, check=True, env=env).stdout.strip()
    assert len(list(tmp_path.glob("quadrotor-design-*.npz"))) == 1  # the first process stored it
    second = subprocess.run([sys.executable, "-c", cached], capture_output=True, text=True, check=True, env=env).stdout.strip()
    assert first == second == here


def test_sampled_loop_is_stable_at_100_hz_and_not_at_50_hz() -> None:
    d = quadrotor_synthesis.thesis_design()
    lams = np.linalg.eigvals(graph.normalised_laplacian(graph.adjacency(7, graph.THESIS_FIG_1_4_EDGES))).real
    assert max(quadrotor_synthesis.sampled_mode_radius(d, 0.01, lam) for lam in lams) < 1
    assert max(quadrotor_synthesis.sampled_mode_radius(d, 0.02, lam) for lam in lams) > 1


def test_lti_command_for_one_agent_equals_the_stacked_form() -> None:
    d = quadrotor_synthesis.thesis_design()
    ctl = quadrotor_synthesis.sampled_controller(d, 0.01)
    rng = np.random.default_rng(0)
    x, v, e = rng.normal(size=(5, 12)), rng.normal(size=(5, ctl.order)), rng.normal(size=(5, 3))
    hold = quadrotor_synthesis.state_vector([3.0, -2.0, 1.0], np.zeros(3), np.zeros(6))
    u_all, v_all = quadrotor_synthesis.lti_command(x, v, e, ctl, hold)
    for i in range(5):
        u_i, v_i = quadrotor_synthesis.lti_command(x[i], v[i], e[i], ctl, hold)
        assert_allclose(u_i, u_all[i], rtol=1e-12, atol=1e-12)
        assert_allclose(v_i, v_all[i], rtol=1e-12, atol=1e-12)


@pytest.mark.long
def test_batch_quadrotor_swarm_finds_the_source_at_the_speed_set_by_k_t(scenario_named: Callable[[str], Scenario]) -> None:
    """Ch. 5 without noise, started 25 m from the source: travel at k_T x ramp gain, then stop at the source."""
    s = scenario_named("thesis/ch5_quadrotor")
    shift = np.array([40.0 - 1.3 - 15.0, 80.0 - 0.4 - 20.0, 0.0])
    s = s.replaced(
        initial_positions=tuple(map(tuple, np.array(s.world.initial_positions) + shift)),
        controller=dataclasses.replace(s.mission.controller, hold_position=tuple(shift)),
        noise=dataclasses.replace(s.world.noise, position_variance=(0.0,) * 7, concentration_variance=(0.0,) * 7),
        filters=dataclasses.replace(s.mission.filters, enabled=False),
        duration_s=80.0,
    )
    r = run_batch(s)
    centroid = r.positions.mean(axis=1)
    assert np.linalg.norm(centroid[-1, :2] - [40.0, 80.0]) < 0.5
    assert np.abs(centroid[:, 2]).max() < 0.05  # altitude held
    speed = np.linalg.norm(np.diff(centroid[:, :2], axis=0), axis=1) / s.mission.control_period_s
    travelling = speed[(r.time[1:] > 10) & (r.time[1:] < 25)]
    expected = s.mission.controller.k_t * quadrotor_synthesis.ramp_gain(quadrotor_synthesis.thesis_design())
    assert abs(np.median(travelling) / expected - 1) < 0.1, (np.median(travelling), expected)
    offsets = np.array(s.mission.offsets)
    shape = (r.positions - centroid[:, None]) - (offsets - offsets.mean(axis=0))
    during = np.sqrt(np.mean(np.sum(shape[(r.time > 10) & (r.time < 25)] ** 2, axis=-1)))
    assert during < 0.5
