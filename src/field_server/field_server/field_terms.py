"""Spatial noise and plumes as Gaussian terms, so the simulator's closed-form field (value, gradient,
Hessian of a sum of Gaussians) covers them too (docs/beyond.md, "Fields"). The term counts the scenario's
validation bounds are core.scenario.schema's.

Spatial noise: one bump per cell of a square grid of side l (the correlation length) over the extent,
each at a uniformly jittered point of its cell, of width b = l / sqrt(2) and amplitude drawn from
N(0, (2 / pi) a^2) (bumps and dips), from its own seeded generator. Inside the extent the sum has
standard deviation a (bumps of density 1 / l^2: variance (2 / pi) a^2 pi b^2 / l^2 = a^2) and the
covariance a^2 exp(-|d|^2 / (4 b^2)) = a^2 exp(-|d|^2 / (2 l^2)): l is its correlation length.

Plume: the Gaussian puff model of a continuous release in a steady wind u with diffusivity D. The puff
released tau ago sits at c + u tau with sigma^2(tau) = sigma_0^2 + 2 D tau and carries the same mass,
so its amplitude is proportional to sigma_0^2 / sigma^2(tau); puffs follow each other every sigma_0 / 2
of travel up to the plume's length, and the amplitudes are scaled afterwards so the plume's highest
value is its ``peak`` (field_server.fields). Upwind it decays over sigma_0, downwind slowly and widening.
"""

from __future__ import annotations

import math

import numpy as np

from swarm_agent.core.scenario.schema import Plume, SpatialNoise, plume_puff_count


def spatial_noise_terms(noise: SpatialNoise) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(amplitudes (K,), centres (K, 2), sigmas (K,)) of the noise's bumps; deterministic for its seed."""
    (x0, y0), (x1, y1) = noise.extent
    length = noise.correlation_length
    nx, ny = math.ceil((x1 - x0) / length), math.ceil((y1 - y0) / length)
    gx, gy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    corners = np.stack([x0 + gx.ravel() * length, y0 + gy.ravel() * length], axis=1)
    rng = np.random.default_rng([noise.seed, 0x5EED])
    centres = corners + rng.uniform(0.0, length, size=corners.shape)
    amplitudes = rng.normal(0.0, noise.amplitude * math.sqrt(2.0 / math.pi), size=len(centres))
    return amplitudes, centres, np.full(len(centres), length / math.sqrt(2.0))


def plume_terms(plume: Plume) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(relative amplitudes (K,), centres (K, 2), sigmas (K,)) of the plume's puffs (peak not yet scaled)."""
    speed = math.hypot(*plume.wind)
    spacing = 0.5 * plume.source_width
    travelled = spacing * np.arange(plume_puff_count(plume.source_width, plume.length))
    ages = travelled / speed
    centres = np.array(plume.source) + np.outer(ages, plume.wind)
    variances = plume.source_width**2 + 2.0 * plume.diffusivity * ages
    return plume.source_width**2 / variances, centres, np.sqrt(variances)
