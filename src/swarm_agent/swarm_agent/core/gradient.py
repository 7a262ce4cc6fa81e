"""Distributed gradient estimators (thesis Ch. 2, and Ch. 3 with filtered inputs).

Agent i estimates the field gradient at its position from its own and its
neighbours' positions and field values only. The equations, for one agent,
take ``r_i`` (p,), ``r_nb`` (k, p), ``psi_i`` scalar and ``psi_nb`` (k,);
``estimate_with_fallback`` solves them for the owned agents of a stack (one
agent's star, or the whole swarm) from its links and returns one estimate
per owned agent. With consensus-filtered inputs (nu_i, phi_i) the
same functions are eqs. (3.25) and (3.27).

A neighbourhood that does not determine a gradient (collinear or coincident
agents, fewer than p neighbours) raises RankDeficientNeighbourhoodError in
the equations and is flagged in ``estimate_with_fallback``, which applies
the caller's explicit fallback.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from swarm_agent.core.errors import RankDeficientNeighbourhoodError
from swarm_agent.core.graph import SwarmGraph

METHODS = ("unweighted", "weighted", "average")
FALLBACKS = ("average", "zero", "none")

# R_i^T W R_i is treated as singular when its condition number exceeds this.
MAX_CONDITION = 1e8
_XYY, _XXY = np.array([0, 1, 1]), np.array([0, 0, 1])  # columns: (zx, zy, zy) * (zx, zx, zy) = the entries a, c, d of M per link


class GradientStatus(IntEnum):
    """How an agent's gradient was obtained this step."""

    OK = 0  # the configured method
    FALLBACK_AVERAGE = 1  # the method failed; eq. (2.10) was used
    FALLBACK_ZERO = 2  # no estimate possible; the gradient term is zero


def _relative(r_i: ArrayLike, r_nb: ArrayLike, psi_i: float, psi_nb: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    z = np.asarray(r_i, dtype=float) - np.asarray(r_nb, dtype=float)
    dpsi = float(psi_i) - np.asarray(psi_nb, dtype=float)
    return z, dpsi


def _weighted_least_squares(z: np.ndarray, dpsi: np.ndarray, w: np.ndarray) -> np.ndarray:
    p = z.shape[1]
    if len(z) < p:
        raise RankDeficientNeighbourhoodError(f"{len(z)} neighbour(s) cannot determine a {p}-D gradient")
    zw = z * w[:, None]
    m = zw.T @ z
    ev = np.linalg.eigvalsh(m)
    if ev[-1] <= 0.0 or ev[0] <= ev[-1] / MAX_CONDITION:
        raise RankDeficientNeighbourhoodError("the agent and its neighbours are collinear or coincident")
    return np.linalg.solve(m, zw.T @ dpsi)


def _squared_distances(z: np.ndarray) -> np.ndarray:
    d2 = np.einsum("kp,kp->k", z, z)
    if np.any(d2 == 0.0):
        raise RankDeficientNeighbourhoodError("a neighbour is at the agent's own position")
    return d2


def gradient_unweighted(r_i: ArrayLike, r_nb: ArrayLike, psi_i: float, psi_nb: ArrayLike) -> np.ndarray:
    """Unweighted least-squares gradient, thesis eq. (2.3) (and (3.25)).

    g_i = (sum_j z_ij z_ij^T)^-1 sum_j z_ij (psi_i - psi_j), z_ij = r_i - r_j.
    Positions in metres; returns (p,) in field units per metre.
    """
    z, dpsi = _relative(r_i, r_nb, psi_i, psi_nb)
    return _weighted_least_squares(z, dpsi, np.ones(len(z)))


def centralised_gradient(positions: ArrayLike, psi: ArrayLike) -> np.ndarray:
    """One least-squares gradient from ALL agents' data at the formation's centre (all-to-all).

    The baseline the thesis argues against (Sec. 1.2: it needs every agent's
    data in one place): eq. (2.3) with the centroid r_c as the reference,
    g = (sum_j z_j z_j^T)^-1 sum_j z_j (psi_j - mean psi), z_j = r_j - r_c.
    ``positions`` (N, p), ``psi`` (N,); returns (p,).
    """
    positions, psi = np.asarray(positions, float), np.asarray(psi, float)
    z = positions - positions.mean(axis=0)
    return _weighted_least_squares(z, psi - psi.mean(), np.ones(len(z)))


def gradient_weighted(r_i: ArrayLike, r_nb: ArrayLike, psi_i: float, psi_nb: ArrayLike) -> np.ndarray:
    """Distance-weighted least-squares gradient, thesis eq. (2.7) (and (3.27)).

    Rows are weighted by w_ij = 1/||r_i - r_j||, i.e. W_i^2 = diag(1/||z_ij||^2).
    """
    z, dpsi = _relative(r_i, r_nb, psi_i, psi_nb)
    return _weighted_least_squares(z, dpsi, 1.0 / _squared_distances(z))


def gradient_average(r_i: ArrayLike, r_nb: ArrayLike, psi_i: float, psi_nb: ArrayLike) -> np.ndarray:
    """Average of the directional slopes, thesis eq. (2.10).

    g_i = 1/|N_i| sum_j (psi_i - psi_j)/||z_ij||^2 z_ij. Needs no rank
    condition, only at least one neighbour at a distinct position; for a
    symmetric neighbourhood it returns about half the true gradient in 2-D.
    """
    z, dpsi = _relative(r_i, r_nb, psi_i, psi_nb)
    if len(z) == 0:
        raise RankDeficientNeighbourhoodError("an agent without neighbours has no gradient estimate")
    return (z * (dpsi / _squared_distances(z))[:, None]).mean(axis=0)


_ESTIMATORS = {
    "unweighted": gradient_unweighted,
    "weighted": gradient_weighted,
    "average": gradient_average,
}


def _fallback_row(
    method: str, fallback: str, r_i: np.ndarray, r_nb: np.ndarray, psi_i: float, psi_nb: np.ndarray
) -> tuple[np.ndarray, GradientStatus]:
    """One agent whose neighbourhood does not determine ``method``'s gradient: the explicit ``fallback``."""
    try:
        return _ESTIMATORS[method](r_i, r_nb, psi_i, psi_nb), GradientStatus.OK
    except RankDeficientNeighbourhoodError:
        if fallback == "none":
            raise
    if fallback == "average" and method != "average":
        try:
            return gradient_average(r_i, r_nb, psi_i, psi_nb), GradientStatus.FALLBACK_AVERAGE
        except RankDeficientNeighbourhoodError:
            pass
    return np.zeros(len(r_i)), GradientStatus.FALLBACK_ZERO


def estimate_with_fallback(
    method: str, fallback: str, positions: np.ndarray, values: np.ndarray, graph: SwarmGraph
) -> tuple[np.ndarray, np.ndarray]:
    """The owned agents' gradients by ``method`` in the plane, applying the explicit ``fallback``; O(links).

    ``positions`` (n, 2) and ``values`` (n,) are the stack's (core.graph.SwarmGraph: one agent's star or the
    whole swarm). Row i uses only agent i's and its neighbours' data; the 2 x 2 normal equations of
    eqs. (2.3)/(2.7) and their condition are solved in closed form, eq. (2.10) summed per link.
    ``fallback`` is "average" (eq. (2.10), then zero if that fails too), "zero" (no gradient term this
    step) or "none" (re-raise RankDeficientNeighbourhoodError). Returns the (owned, 2) estimates and
    the (owned,) GradientStatus codes.
    """
    n, p = positions.shape
    if p != 2:
        raise ValueError(f"estimate_with_fallback works in the plane (positions (n, 2)), got (n, {p})")
    # Few numpy calls whatever the stack's size (an agent's star has 2-7 rows, where each call's overhead is the
    # cost): per-link columns side by side, one product with the incidence matrix sums them per agent.
    own, degree, per_agent = graph.owned, graph.degrees, graph.sum_per_agent
    z = positions[graph.rows] - positions[graph.cols]  # z_ij = r_i - r_j per link (E, 2)
    dpsi = values[graph.rows] - values[graph.cols]
    d2 = (z * z).sum(axis=1)
    inv_d2 = 1.0 / np.where(d2 > 0.0, d2, np.inf)  # 0 for a neighbour at the agent's own position
    if method == "average":  # eq. (2.10)
        valid = (degree > 0) & (per_agent(d2 == 0.0) == 0.0)  # a neighbour, none at the agent's own position
        g = per_agent(z * (inv_d2 * dpsi)[:, None]) / np.where(valid, degree, np.inf)[:, None]
    else:  # eqs. (2.3) / (2.7): M g = b, M = sum_j w z z^T = [[a, c], [c, d]], b = sum_j w z dpsi
        wz = z if method == "unweighted" else z * inv_d2[:, None]
        a, c, d = per_agent(wz[:, _XYY] * z[:, _XXY]).T  # sum w zx zx, sum w zy zx, sum w zy zy
        b0, b1 = per_agent(wz * dpsi[:, None]).T
        det = a * d - c * c
        ev_max = 0.5 * (a + d) + np.sqrt((0.5 * (a - d)) ** 2 + c * c)
        # condition: ev_min = det / ev_max > ev_max / MAX_CONDITION, without dividing by a zero ev_max
        valid = (degree >= 2) & (ev_max > 0.0) & (det > ev_max * ev_max / MAX_CONDITION)
        if method == "weighted":
            valid &= per_agent(d2 == 0.0) == 0.0
        g = np.array([d * b0 - c * b1, a * b1 - c * b0]).T / np.where(valid, det, np.inf)[:, None]
    status = np.zeros(own, dtype=int)
    if not valid.all():
        for k in np.flatnonzero(~valid):
            nbrs = graph.neighbours(int(k))
            g[k], status[k] = _fallback_row(method, fallback, positions[k], positions[nbrs], values[k], values[nbrs])
    return g, status
