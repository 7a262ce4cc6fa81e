"""Sampled-data stability of the linear part of the closed loop.

The thesis works in continuous time; agents sample. With a zero-order hold
and control period T, the formation dynamics of eqs. (4.3)/(4.29)/(7.3)
decouple along the Laplacian's eigenvectors (Sec. 4.3): for each eigenvalue
lambda of L, the double integrator mode obeys
    rddot = -k_F lambda r - (k_F theta lambda + c) rdot,
c = k_T gamma for source seeking (4.28) and c = gamma for level tracking
(7.2); the single integrator mode rdot = -k_F lambda r (4.2). This module
discretises each mode exactly, takes the spectral radius of the sampled
closed loop, and finds the largest stable T. The centroid's position mode
(lambda = 0, eigenvalue exactly 1) is driven by the gradient, not by the
linear part, and is left out. The Euler-integrated consensus filters and the
unicycle heading loop (e_phi[k+1] = (1 - k_phi T) e_phi[k]) are checked too.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from swarm_agent.core import consensus, graph
from swarm_agent.core.dynamics import double_integrator, zero_order_hold
from swarm_agent.core.errors import SampledDataUnstableError

if TYPE_CHECKING:
    from swarm_agent.core.scenario import Mission


@dataclass(frozen=True)
class LoopCheck:
    """Spectral radius of one sampled loop at a control period."""

    name: str  # which loop, e.g. "formation mode lambda=5.414"
    radius: float  # spectral radius of the sampled closed loop (< 1: stable)


def laplacian_modes(adjacency: np.ndarray) -> list[float]:
    """The Laplacian's eigenvalues lambda, ascending, the zero one exactly 0.0 (the modes of Sec. 4.3)."""
    return [0.0 if abs(lam) < 1e-9 else float(lam) for lam in graph.laplacian_spectrum(adjacency)]


def single_integrator_radius(lam: float, k_f: float, period: float) -> float:
    """|1 - T k_F lambda|, the sampled mode of eq. (4.3) (exact for a single integrator)."""
    return abs(1.0 - period * k_f * lam)


@functools.cache
def sampled_double_integrator(period: float) -> tuple[np.ndarray, np.ndarray]:
    """The ZOH-sampled one-axis double integrator (A_d, B_d) at ``period``: the same for every mode and every
    agent, computed once (a 100-agent mission has 100 modes, checked by each of its agents)."""
    model = double_integrator(1)
    a_d, b_d = zero_order_hold(model.a, model.b, period)
    a_d.flags.writeable = b_d.flags.writeable = False
    return a_d, b_d


def double_integrator_radius(lam: float, k_f: float, theta: float, damping: float, period: float) -> float:
    """Spectral radius of the ZOH-sampled mode of eq. (4.29)/(7.3) for eigenvalue lambda.

    ``damping`` is the velocity feedback besides the graph (k_T gamma or gamma).
    For lambda = 0 the eigenvalue 1 of the centroid position is excluded.
    """
    a_d, b_d = sampled_double_integrator(period)
    gain = np.array([[k_f * lam, k_f * theta * lam + damping]])
    eig = np.linalg.eigvals(a_d - b_d @ gain)
    if lam == 0.0:
        eig = eig[np.argsort(np.abs(eig - 1.0))][1:]
    return float(np.max(np.abs(eig)))


def euler_radius(rate: float, period: float) -> float:
    """|1 - T rate|: forward-Euler sampling of xdot = -rate x (filters, heading loop)."""
    return abs(1.0 - period * rate)


def largest_stable_period(radius_at: Callable[[float], float], upper: float = 10.0) -> float:
    """Largest T in (0, upper] below which ``radius_at(T) < 1`` holds, by scan and bisection [s]."""
    grid = np.geomspace(1e-6, upper, 400)
    stable = np.array([radius_at(t) < 1.0 for t in grid])
    if stable.all():
        return upper
    first_bad = int(np.argmin(stable))
    if first_bad == 0:
        return 0.0
    lo, hi = grid[first_bad - 1], grid[first_bad]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radius_at(mid) < 1.0 else (lo, mid)
    return float(lo)


def loop_radii(m: Mission, period: float) -> list[LoopCheck]:
    """Spectral radii of every sampled linear loop of mission ``m`` at control period ``period``.

    The model's own loops (models.Model.sampled_loops) and the Euler-integrated consensus filters.
    """
    checks = m.model.sampled_loops(m.adjacency(), m.controller, m.mode.phases, period)
    if m.filters.enabled:
        for label, beta in (("concentration", m.filters.beta_concentration), ("position", m.filters.beta_position)):
            f, _ = consensus.filter_matrices(m.filters.kind, m.adjacency(), beta)
            fastest = float(abs(np.linalg.eigvalsh(f)[0]))
            checks.append(LoopCheck(f"{label} consensus filter", euler_radius(fastest, period)))
    return checks


def check_stability(m: Mission) -> None:
    """Refuse a (gains, graph, control period) whose sampled linear loop is unstable, naming the largest stable period."""
    bad = [c for c in loop_radii(m, m.control_period_s) if c.radius >= 1.0]
    if bad:
        worst = max(bad, key=lambda c: c.radius)
        limit = largest_stable_period(lambda t: max(c.radius for c in loop_radii(m, t)))
        raise SampledDataUnstableError(
            f"control_period_s: {m.control_period_s} s makes the sampled closed loop unstable "
            f"(spectral radius {worst.radius:.3f} >= 1 in the {worst.name}). The largest stable control period "
            f"for these gains and this graph is {limit:.4g} s: set control_period_s below it, or lower the gains."
        )
