"""Distributed control laws (thesis Chs. 4, 6 and 7).

Every law is written for one agent i and, because it only uses elementwise
arithmetic on the last axis, works unchanged on stacked (N, p) arrays for
all agents at once. The graph enters only through the formation error e_i
and the velocity disagreement, computed from the Laplacian rows of a stack's
owned agents (core.graph.SwarmGraph: one agent's star, or the whole swarm).

Positions in metres, velocities in m/s, commands in m/s (single
integrator, unicycle v), m/s^2 (double integrator) and rad/s (unicycle w).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from swarm_agent.core.graph import SwarmGraph

# Counter-clockwise rotation by 90 degrees, the matrix T of eq. (7.2).
ROTATE_CCW = np.array([[0.0, -1.0], [1.0, 0.0]])


def formation_error(positions: np.ndarray, offsets: np.ndarray, graph: SwarmGraph) -> np.ndarray:
    """e_i = sum_j [(r_Fi - r_Fj) - (r_i - r_j)], the formation term of eqs. (4.2), (4.28), (6.2): e = L (r_F - r)
    (eq. (4.3)), one row per owned agent of the stack (``positions``, ``offsets`` (n, p))."""
    return np.asarray(graph.laplacian @ (offsets - positions))


def formation_targets(positions: np.ndarray, offsets: np.ndarray, graph: SwarmGraph) -> np.ndarray:
    """Where each owned agent's formation term (eq. (4.3)) vanishes with its neighbours held where they are:
    r_i + e_i / d_i, i.e. the mean over neighbours j of r_j + (r_Fi - r_Fj). What a viewer shows as the
    agent's formation target."""
    return positions[: graph.owned] + formation_error(positions, offsets, graph) / graph.degrees[:, None]


def velocity_disagreement(velocities: np.ndarray, graph: SwarmGraph) -> np.ndarray:
    """sum_j (v_i - v_j), the damping term of eqs. (4.28) and (7.2): L v, one row per owned agent."""
    return np.asarray(graph.laplacian @ velocities)


def normalised(g: np.ndarray) -> np.ndarray:
    """g / ||g|| along the last axis (Sec. 4.2); a zero gradient stays zero."""
    g = np.asarray(g, float)
    norm = np.sqrt(np.einsum("...p,...p->...", g, g))[..., None]  # np.linalg.norm's arithmetic, fewer calls
    return np.divide(g, norm, out=np.zeros_like(g), where=norm > 0.0)


def single_integrator_command(e_i: ArrayLike, g_i: ArrayLike, k_f: float, k_t: float) -> np.ndarray:
    """Velocity command of thesis eq. (4.2): u_i = k_F e_i + k_T g_i."""
    return k_f * np.asarray(e_i) + k_t * np.asarray(g_i)


def double_integrator_command(
    e_i: ArrayLike, dv_i: ArrayLike, v_i: ArrayLike, g_i: ArrayLike, k_f: float, k_t: float, gamma: float, theta: float
) -> np.ndarray:
    """Acceleration command of thesis eq. (4.28).

    u_i = k_F (e_i - theta sum_j (v_i - v_j)) + k_T (g_i - gamma v_i); the
    formation moves at g/gamma (1/gamma m/s with a normalised gradient).
    """
    return k_f * (np.asarray(e_i) - theta * np.asarray(dv_i)) + k_t * (np.asarray(g_i) - gamma * np.asarray(v_i))


def level_curve_command(
    e_i: ArrayLike,
    dv_i: ArrayLike,
    v_i: ArrayLike,
    g_i: ArrayLike,
    psi_i: ArrayLike,
    psi_ref: float,
    k_f: float,
    k_psi: float,
    k_t: float,
    gamma: float,
    theta: float,
    clockwise: bool = False,
) -> np.ndarray:
    """Acceleration command of thesis eq. (7.2), level-curve tracking in the plane.

    u_i = k_F (e_i - theta sum_j (v_i - v_j)) + k_psi (psi_ref - psi_i) n_i
          + k_T T n_i - gamma v_i,   n_i = g_i / ||g_i||,
    T the counter-clockwise quarter turn (or -T, ``clockwise``). Along the
    curve the formation moves at k_T / gamma.
    """
    n_i = normalised(np.asarray(g_i, float))
    rotation = -ROTATE_CCW if clockwise else ROTATE_CCW
    psi_err = np.asarray(psi_ref - np.asarray(psi_i, float))[..., None]
    return (
        k_f * (np.asarray(e_i) - theta * np.asarray(dv_i))
        + k_psi * psi_err * n_i
        + k_t * n_i @ rotation.T
        - gamma * np.asarray(v_i)
    )


def lti_level_curve_input(
    g_i: ArrayLike, psi_i: ArrayLike, psi_ref: float, k_psi: float, k_t: float, clockwise: bool = False
) -> np.ndarray:
    """e_T of thesis eq. (7.17): k_psi (psi_ref - psi_i) n_i + k_T T n_i, n_i = g_i / ||g_i||.

    The tracking input of the LTI (quadrotor) formation controller; in
    source seeking (eq. (5.3)) it is k_T g_i instead. In the plane (2,).
    """
    n_i = normalised(np.asarray(g_i, float))
    rotation = -ROTATE_CCW if clockwise else ROTATE_CCW
    psi_err = np.asarray(psi_ref - np.asarray(psi_i, float))[..., None]
    return k_psi * psi_err * n_i + k_t * n_i @ rotation.T


def with_altitude(planar: np.ndarray) -> np.ndarray:
    """A horizontal (..., 2) vector as (..., 3) with zero altitude component (the field is planar)."""
    planar = np.asarray(planar, float)
    return np.concatenate([planar, np.zeros(planar.shape[:-1] + (1,))], axis=-1)


def avoidance_push(
    offsets: ArrayLike, clearances: ArrayLike, owners: ArrayLike, n: int, s: float, big_s: float, cap: float
) -> np.ndarray:
    """Repulsion -dV/dr_i from detected objects, thesis eq. (6.3) corrected, summed per agent.

    V = (min{0, (d^2 - S^2)/(d^2 - s^2)})^2 (the printed denominator
    ``d - s^2`` is an erratum), so for s < d < S
    -dV/dr_i = 4 (S^2 - s^2)(S^2 - d^2) / (d^2 - s^2)^3 (r_i - r_a),
    which points AWAY from the object (the printed ``+ k_a dV/dr`` attracts).
    ``offsets`` (m, 2) are r_i - r_a (to an obstacle's centre) of every object
    some agent detects, ``clearances`` (m,) the distances d to each object's
    surface, ``owners`` (m,) the agent (0..n-1) that detects it. Each object's
    push is capped at ``cap``; inside the avoidance radius (d <= s), where the
    printed gradient vanishes, the capped push keeps acting so an agent that
    got inside is always pushed out. Returns the (n, 2) pushes.
    """
    offsets = np.asarray(offsets, float).reshape(-1, 2)
    d, owners = np.asarray(clearances, float).reshape(-1), np.asarray(owners, dtype=int).reshape(-1)
    centre_dist = np.sqrt(np.einsum("mp,mp->m", offsets, offsets))
    unit = np.divide(offsets, centre_dist[:, None], out=np.zeros_like(offsets), where=centre_dist[:, None] > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        magnitude = 4 * (big_s**2 - s**2) * (big_s**2 - d**2) * d / (d**2 - s**2) ** 3
    magnitude = np.where(d <= s, cap, np.minimum(magnitude, cap))
    magnitude = np.where(d >= big_s, 0.0, magnitude)
    push = magnitude[:, None] * unit
    return np.stack([np.bincount(owners, weights=push[:, c], minlength=n) for c in range(2)], axis=1)


def unicycle_direction(
    e_i: ArrayLike,
    g_i: ArrayLike,
    push_agents: ArrayLike,
    push_obstacles: ArrayLike,
    k_f: float,
    k_t: float,
    k_a: float,
    k_o: float,
) -> np.ndarray:
    """E_i = k_F e_i + k_T g_i + k_a push_a + k_o push_o, the desired velocity of eq. (6.2)."""
    return k_f * np.asarray(e_i) + k_t * np.asarray(g_i) + k_a * np.asarray(push_agents) + k_o * np.asarray(push_obstacles)


def wrap_angle(a: ArrayLike) -> np.ndarray:
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(a, float) + np.pi) % (2 * np.pi) - np.pi


def unicycle_command(
    direction: ArrayLike, heading: ArrayLike, previous_desired_heading: ArrayLike, k_phi: float, period: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unicycle inputs of thesis eq. (6.2) from the desired velocity E_i.

    phi_d = atan2(E_y, E_x), D = ||E||, e_phi = phi - phi_d,
    v = cos(e_phi) D, w = -k_phi e_phi + dphi_d/dt, where dphi_d/dt is the
    backward difference of phi_d over one control period. Where E = 0 the
    desired heading is kept. Returns (v, w, phi_d); phi_d is the agent's
    controller state for the next step. Works on (N, 2) arrays too.
    """
    e = np.asarray(direction, float)
    magnitude = np.linalg.norm(e, axis=-1)
    phi_d = np.where(magnitude > 0, np.arctan2(e[..., 1], e[..., 0]), previous_desired_heading)
    e_phi = wrap_angle(np.asarray(heading) - phi_d)
    v = np.cos(e_phi) * magnitude
    w = -k_phi * e_phi + wrap_angle(phi_d - previous_desired_heading) / period
    return v, w, phi_d


def agent_pushes(nearby_agents: list[np.ndarray], n: int, s: float, big_s: float, cap: float) -> np.ndarray:
    """Eq. (6.3)'s repulsion (avoidance_push) from the other agents a proximity sensor sees: ``nearby_agents``
    per agent i of n, the offsets r_i - r_j (m_i, 2) of those it sees, each at the distance of their centres."""
    seen = [np.asarray(o, float).reshape(-1, 2) for o in nearby_agents]
    offsets = np.concatenate(seen) if seen else np.zeros((0, 2))
    owners = np.repeat(np.arange(len(seen)), [len(o) for o in seen])
    return avoidance_push(offsets, np.sqrt(np.einsum("mp,mp->m", offsets, offsets)), owners, n, s, big_s, cap)
