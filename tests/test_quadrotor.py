"""Quadrotor design (thesis Ch. 5): hover model, LQR inner loop, H-infinity formation controller."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from swarm_agent.core import quadrotor
from swarm_agent.quadrotor_design import design_report


def test_hover_model_is_marginally_stable_and_controllable():
    m = quadrotor.hover_model()
    assert_allclose(np.linalg.eigvals(m.a), 0.0)  # Assumption 3
    ctrb = np.hstack([np.linalg.matrix_power(m.a, k) @ m.b for k in range(quadrotor.STATES)])
    assert np.linalg.matrix_rank(ctrb) == quadrotor.STATES
    assert m.c.shape == (3, 12) and m.c[0, 0] == m.c[1, 2] == m.c[2, 4] == 1


def test_lqr_inner_loop_is_hurwitz():
    m = quadrotor.hover_model()
    plant = quadrotor.locally_stabilised(m, quadrotor.lqr_gain(m))
    assert np.max(np.linalg.eigvals(plant.a).real) < 0


@pytest.fixture(scope="module")
def report():
    return design_report()


def test_formation_controller_order_gamma_and_networked_stability(report):
    print(report)
    assert report["controller_order"] == 19  # 12 plant + 3 W_S + 4 W_K states, as in the thesis
    assert report["gamma"] < 1.0
    assert report["a_hat_max_real_part_thesis_graph"] < 0  # eq. (5.11) Hurwitz on Fig. 1.4
    assert report["a_hat_max_real_part_any_undirected_graph"] < 0
