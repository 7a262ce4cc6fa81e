"""Reproducible quadrotor controller design: ``scripts/design_quadrotor.sh``.

Prints the LQR loop's slowest pole, the H-infinity formation controller's
order and achieved gamma (thesis: 19 and 0.992), and the largest real part of
the networked closed loop A_hat (eq. (5.11)) for the thesis graph, plus the
worst mode over the Perron disc |lambda - 1| <= 1 of normalised-Laplacian
eigenvalues (Pilz et al. 2009: any graph whose eigenvalues lie there) and over the real interval [0, 2] (every undirected graph),
the formation's speed per unit of tracking input (the ramp gain), and the
largest control period for which the sampled loop is stable on the thesis graph.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable

import numpy as np

from swarm_agent.core import graph, quadrotor_synthesis, sampled_data


def design_report() -> dict:
    design = quadrotor_synthesis.thesis_design()
    plant, k = design.locally_stabilised, design.controller
    lap = graph.normalised_laplacian(graph.adjacency(7, graph.THESIS_FIG_1_4_EDGES))
    lams = np.linalg.eigvals(lap).real

    def worst_mode(eigenvalues: Iterable[complex]) -> float:
        """Largest real part of A_hat over single modes (eq. (5.7)) with these normalised-Laplacian eigenvalues."""
        return max(
            float(np.max(np.linalg.eigvals(quadrotor_synthesis.networked_closed_loop(plant, k, np.array([[lam]]))).real))
            for lam in eigenvalues
        )

    disc = [
        1.0 + rho * np.exp(1j * phi) for rho in np.linspace(0, 1, 11) for phi in np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ]
    return {
        "lqr_slowest_pole": float(np.max(np.linalg.eigvals(plant.a).real)),
        "controller_order": k.order,
        "gamma": k.gamma,
        "a_hat_max_real_part_thesis_graph": float(
            np.max(np.linalg.eigvals(quadrotor_synthesis.networked_closed_loop(plant, k, lap)).real)
        ),
        # Undirected graphs: normalised-Laplacian eigenvalues are real, in [0, 2].
        "a_hat_max_real_part_any_undirected_graph": worst_mode(np.linspace(0.0, 2.0, 201)),
        # Directed graphs too: the Perron disc |lambda - 1| <= 1 (Pilz et al. 2009).
        "a_hat_max_real_part_perron_disc": worst_mode(disc),
        "ramp_gain_m_per_s_per_unit": quadrotor_synthesis.ramp_gain(design),
        "largest_stable_period_s_thesis_graph": sampled_data.largest_stable_period(
            lambda t: max(quadrotor_synthesis.sampled_mode_radius(design, t, lam) for lam in lams), upper=1.0
        ),
    }


def main() -> int:
    report = design_report()
    for key, value in report.items():
        print(f"  {key:<42} {value:.6g}" if isinstance(value, float) else f"  {key:<42} {value}")
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
