"""Distributed gradient estimators (thesis Ch. 2, and Ch. 3 with filtered inputs).

Agent i estimates the field gradient at its position from its own and its
neighbours' positions and field values only. Per-agent functions take
``r_i`` (p,), ``r_nb`` (k, p), ``psi_i`` scalar and ``psi_nb`` (k,); the
batched twins take every agent's data and the adjacency matrix and return
one estimate per agent. With consensus-filtered inputs (nu_i, phi_i) the
same functions are eqs. (3.25) and (3.27).

A neighbourhood that does not determine a gradient (collinear or coincident
agents, fewer than p neighbours) raises RankDeficientNeighbourhoodError in
the per-agent functions and is flagged in the batched ones; the fallback is
the caller's explicit choice (``estimate_with_fallback``).
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from swarm_agent.core.errors import RankDeficientNeighbourhoodError

METHODS = ("unweighted", "weighted", "average")
FALLBACKS = ("average", "zero", "none")

# R_i^T W R_i is treated as singular when its condition number exceeds this.
MAX_CONDITION = 1e8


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


def estimate_with_fallback(
    method: str, fallback: str, r_i: ArrayLike, r_nb: ArrayLike, psi_i: float, psi_nb: ArrayLike
) -> tuple[np.ndarray, GradientStatus]:
    """One agent's gradient by ``method``, applying the explicit ``fallback``.

    ``fallback`` is "average" (eq. (2.10), then zero if that fails too),
    "zero" (no gradient term this step) or "none" (re-raise). Returns the
    estimate and how it was obtained.
    """
    try:
        return _ESTIMATORS[method](r_i, r_nb, psi_i, psi_nb), GradientStatus.OK
    except RankDeficientNeighbourhoodError:
        if fallback == "none":
            raise
    p = np.asarray(r_i).shape[-1]
    if fallback == "average" and method != "average":
        try:
            return gradient_average(r_i, r_nb, psi_i, psi_nb), GradientStatus.FALLBACK_AVERAGE
        except RankDeficientNeighbourhoodError:
            pass
    return np.zeros(p), GradientStatus.FALLBACK_ZERO


def estimate_all(
    method: str, fallback: str, positions: np.ndarray, values: np.ndarray, adjacency: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Batched, vectorised twin of ``estimate_with_fallback`` for all agents.

    ``positions`` (N, p), ``values`` (N,), ``adjacency`` (N, N) 0/1. Row i
    uses only agent i's and its neighbours' data, exactly as its node does.
    Returns the (N, p) estimates and the (N,) GradientStatus codes; agents
    whose neighbourhood is degenerate go through the per-agent fallback.
    """
    n, p = positions.shape
    z = positions[:, None, :] - positions[None, :, :]  # z_ij = r_i - r_j, (N, N, p)
    dpsi = values[:, None] - values[None, :]
    d2 = np.einsum("ijp,ijp->ij", z, z)
    linked = adjacency > 0
    degree = linked.sum(axis=1)
    coincident = (linked & (d2 == 0.0)).any(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_d2 = np.where(linked & (d2 > 0.0), 1.0 / d2, 0.0)
    g = np.zeros((n, p))
    if method == "average":  # eq. (2.10)
        valid = (degree > 0) & ~coincident
        g[valid] = np.einsum("ij,ijp->ip", inv_d2 * dpsi, z)[valid] / degree[valid, None]
    else:  # eqs. (2.3) / (2.7)
        w = np.where(linked, 1.0, 0.0) if method == "unweighted" else inv_d2
        m = np.einsum("ij,ijp,ijq->ipq", w, z, z)
        b = np.einsum("ij,ijp,ij->ip", w, z, dpsi)
        ev = np.linalg.eigvalsh(m)
        valid = (degree >= p) & (ev[:, -1] > 0.0) & (ev[:, 0] > ev[:, -1] / MAX_CONDITION)
        if method == "weighted":
            valid &= ~coincident
        if valid.any():
            g[valid] = np.linalg.solve(m[valid], b[valid][..., None])[..., 0]
    status = np.zeros(n, dtype=int)
    for i in np.flatnonzero(~valid):
        nbrs = np.flatnonzero(linked[i])
        g[i], status[i] = estimate_with_fallback(method, fallback, positions[i], positions[nbrs], values[i], values[nbrs])
    return g, status
