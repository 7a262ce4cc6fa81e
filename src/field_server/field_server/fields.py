"""Ground-truth scalar fields: sums of Gaussians, moving and spreading in time,
plus an optional uniform time signal.

psi(r, t) = sum_k A_k exp(-1/2 (r - c_k(t))^T H_k(t) (r - c_k(t))),
c_k(t) = c_k + v t (a source moving at constant velocity, Sec. 7.5),
H_k(t) = R_k diag(1/sigma^2) R_k^T / s(t)^2 with s(t) = 1 + rate t (a field
expanding, rate > 0, or contracting, rate < 0; Ch. 7). Eq. (1.8) is the
case of two axis-aligned Gaussians with H = diag(1/(2 sigma^2)) in its
notation. The uniform signal offset + sum A sin(w t + phi) (the Sec. 3.3 test
signals a static sensor network fuses) adds to the value everywhere and
leaves gradient and Hessian alone. Value, gradient and Hessian are
closed-form and vectorised over points (..., 2).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from swarm_agent.core.scenario import FieldConfig


class ScalarField:
    """The field of a scenario; pure (no state besides its parameters)."""

    def __init__(self, config: FieldConfig):
        self.amplitudes = np.array([c.amplitude for c in config.components])
        self.centers = np.array([c.center for c in config.components], dtype=float)
        self.velocity = np.array(config.source_velocity, dtype=float)
        self.spread_rate = config.spread_rate
        precisions = []
        for c in config.components:
            a = np.deg2rad(c.rotation_deg)
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            precisions.append(rot @ np.diag(1.0 / np.square(c.sigma)) @ rot.T)
        self.precisions = np.array(precisions).reshape(-1, 2, 2)  # (K, 2, 2) at t = 0
        self.centers = self.centers.reshape(-1, 2)
        self._shared_centre = len(self.centers) > 0 and bool(np.allclose(self.centers, self.centers[0]))
        self.signal = config.uniform_signal

    @property
    def has_source(self) -> bool:
        """Whether the field has a maximum to find (a uniform signal alone has none)."""
        return len(self.amplitudes) > 0

    def signal_value(self, t: float) -> float:
        """The uniform signal's value at time t (0 without one)."""
        if self.signal is None:
            return 0.0
        return self.signal.offset + sum(a * np.sin(w * t + phi) for a, w, phi in self.signal.terms)

    def _terms(self, points: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        points = np.asarray(points, dtype=float)
        d = points[..., None, :] - (self.centers + self.velocity * t)  # (..., K, 2)
        h = self.precisions / (1.0 + self.spread_rate * t) ** 2
        hd = np.einsum("kab,...kb->...ka", h, d)
        e = self.amplitudes * np.exp(-0.5 * np.einsum("...ka,...ka->...k", d, hd))
        return e, hd, h

    def value(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """psi at ``points`` (..., 2) and time t [s]; shape (...)."""
        e, _, _ = self._terms(points, t)
        return e.sum(axis=-1) + self.signal_value(t)

    def gradient(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """grad psi = -sum_k e_k H_k d_k; shape (..., 2)."""
        e, hd, _ = self._terms(points, t)
        return -np.einsum("...k,...ka->...a", e, hd)

    def hessian(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Hessian = sum_k e_k (H_k d_k d_k^T H_k - H_k); shape (..., 2, 2)."""
        e, hd, h = self._terms(points, t)
        outer = np.einsum("...ka,...kb->...kab", hd, hd)
        return np.einsum("...k,...kab->...ab", e, outer - h)

    def source_position(self, t: float = 0.0) -> np.ndarray:
        """Location of the global maximum at time t (NaN without Gaussians).

        With every Gaussian centred at one point that point is the maximum;
        otherwise each centre seeds a local ascent and the highest wins.
        """
        if not self.has_source:
            return np.full(2, np.nan)
        centres = self.centers + self.velocity * t
        if self._shared_centre:
            return centres[0].copy()
        best, best_value = centres[0], -np.inf
        for c in centres:
            res = minimize(lambda r: -self.value(r, t), c, jac=lambda r: -self.gradient(r, t), method="BFGS")
            if -res.fun > best_value:
                best, best_value = res.x, -res.fun
        return np.asarray(best)
