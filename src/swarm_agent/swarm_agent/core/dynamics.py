"""Agent dynamics and their exact discretisation (thesis Sec. 1.4).

The simulator integrates the truth with these functions and the agents use
the same models for their sampled-data checks. A zero-order hold is assumed
on every command: it is held constant over one control period T.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import expm


@dataclass(frozen=True)
class LinearModel:
    """xdot = A x + B u, r = C x (eq. (1.5)), one agent."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray


def single_integrator(p: int = 2) -> LinearModel:
    """rdot = u, eq. (1.1); state r (p,), input a velocity."""
    return LinearModel(np.zeros((p, p)), np.eye(p), np.eye(p))


def double_integrator(p: int = 2) -> LinearModel:
    """rdot = v, vdot = u, eq. (1.3); state [r, v] (2p,), input an acceleration."""
    z, i = np.zeros((p, p)), np.eye(p)
    return LinearModel(np.block([[z, i], [z, z]]), np.vstack([z, i]), np.hstack([i, z]))


def zero_order_hold(a: np.ndarray, b: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretisation: (A_d, B_d) = (e^{AT}, int_0^T e^{As} ds B).

    Computed from the exponential of the block matrix [[A, B], [0, 0]] T.
    """
    n, m = b.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a, b
    phi = expm(block * period)
    return phi[:n, :n], phi[:n, n:]


def linear_step(a_d: np.ndarray, b_d: np.ndarray, states: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """x[k+1] = A_d x[k] + B_d u[k] for every agent (rows of ``states``/``inputs``)."""
    return states @ a_d.T + inputs @ b_d.T


def unicycle_step(pose: np.ndarray, v: ArrayLike, w: ArrayLike, period: float) -> np.ndarray:
    """Exact step of the unicycle (eq. (1.7)) under constant (v, w) over T.

    ``pose`` (..., 3) = [x, y, phi]; the agent moves on a circular arc (a
    straight segment when w = 0). Returns the new pose, phi wrapped to [-pi, pi).
    """
    x, y, phi = pose[..., 0], pose[..., 1], pose[..., 2]
    v, w = np.asarray(v, float), np.asarray(w, float)
    dphi = w * period
    small = np.abs(dphi) < 1e-9
    safe_w = np.where(small, 1.0, w)
    dx = np.where(small, v * period * np.cos(phi + dphi / 2), v / safe_w * (np.sin(phi + dphi) - np.sin(phi)))
    dy = np.where(small, v * period * np.sin(phi + dphi / 2), -v / safe_w * (np.cos(phi + dphi) - np.cos(phi)))
    new_phi = (phi + dphi + np.pi) % (2 * np.pi) - np.pi
    return np.stack([x + dx, y + dy, new_phi], axis=-1)
