"""Generated formations, graphs and start positions for large swarms (docs/scenarios.md, "Large swarms").

A scenario may give ``formation.offsets: {generator: triangular_lattice, count: 100, spacing: 6}``,
``graph: {generator: knn, k: 6}`` and ``agents.initial_positions: {generator: cluster, ...}`` instead of
lists. Everything here is deterministic (the cluster draws from its own seeded generator), and what it
makes is validated like a written list: connectivity and thesis Assumption 1 (checks.py).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay, cKDTree

FORMATIONS = ("triangular_lattice", "square_lattice", "ring")
GRAPHS = ("knn", "delaunay", "ring", "radius", "complete")
START_POSITIONS = ("cluster",)


def _nearest_lattice_points(candidates: np.ndarray, count: int) -> np.ndarray:
    """The ``count`` candidates nearest the origin, ordered by distance, then angle (deterministic)."""
    distance = np.round(np.hypot(candidates[:, 0], candidates[:, 1]), 9)
    angle = np.round(np.mod(np.arctan2(candidates[:, 1], candidates[:, 0]), 2 * np.pi), 9)
    order = np.lexsort((angle, distance))
    return candidates[order[:count]]


def triangular_lattice(count: int, spacing: float) -> np.ndarray:
    """Offsets of a hexagonal patch: the ``count`` points of the triangular lattice (side ``spacing``)
    nearest agent 1, which sits at the origin. (N, 2) [m]."""
    reach = int(np.ceil(np.sqrt(count))) + 2
    grid_a, grid_b = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1))
    a, b = grid_a.ravel(), grid_b.ravel()
    points = np.stack([a + 0.5 * b, b * np.sqrt(3.0) / 2.0], axis=1)
    return _nearest_lattice_points(points, count) * spacing


def square_lattice(count: int, spacing: float) -> np.ndarray:
    """The ``count`` points of the square lattice (side ``spacing``) nearest agent 1 at the origin. (N, 2) [m]."""
    reach = int(np.ceil(np.sqrt(count))) + 2
    a, b = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1))
    points = np.stack([a.ravel(), b.ravel()], axis=1).astype(float)
    return _nearest_lattice_points(points, count) * spacing


def ring(count: int, spacing: float) -> np.ndarray:
    """``count`` points on a circle, ``spacing`` apart along it (chord), agent 1 on the +x axis. (N, 2) [m]."""
    radius = spacing / (2.0 * np.sin(np.pi / count))
    angle = 2.0 * np.pi * np.arange(count) / count
    return radius * np.stack([np.cos(angle), np.sin(angle)], axis=1)


def formation(generator: str, count: int, spacing: float) -> np.ndarray:
    return {"triangular_lattice": triangular_lattice, "square_lattice": square_lattice, "ring": ring}[generator](count, spacing)


def knn_edges(points: np.ndarray, k: int) -> list[tuple[int, int]]:
    """Each agent linked to its ``k`` nearest others in the formation, made undirected (1-based, sorted)."""
    _, nearest = cKDTree(points).query(points, k=k + 1)
    pairs = {(min(i, int(j)), max(i, int(j))) for i, row in enumerate(nearest) for j in row[1:]}
    return sorted((i + 1, j + 1) for i, j in pairs)


def delaunay_edges(points: np.ndarray) -> list[tuple[int, int]]:
    """The edges of the Delaunay triangulation of the formation (1-based, sorted)."""
    pairs = set()
    for simplex in Delaunay(points).simplices:
        for a in range(3):
            i, j = int(simplex[a]), int(simplex[(a + 1) % 3])
            pairs.add((min(i, j), max(i, j)))
    return sorted((i + 1, j + 1) for i, j in pairs)


def ring_edges(count: int) -> list[tuple[int, int]]:
    """1-2, 2-3, ..., N-1."""
    return [(i, i + 1) for i in range(1, count)] + [(1, count)]


def complete_edges(count: int) -> list[tuple[int, int]]:
    """Every pair: each agent hears every other (1-based, sorted)."""
    return [(i, j) for i in range(1, count + 1) for j in range(i + 1, count + 1)]


def radius_edges(points: np.ndarray, radius: float) -> list[tuple[int, int]]:
    """Agents whose formation offsets are within ``radius`` of each other (on a lattice, just above the
    spacing gives the lattice's own graph) (1-based, sorted)."""
    return sorted((i + 1, j + 1) for i, j in cKDTree(points).query_pairs(radius))


def cluster(count: int, center: tuple[float, ...], spread: float, seed: int) -> np.ndarray:
    """Start positions drawn uniformly in a disc of radius ``spread`` around ``center`` (its own generator,
    seeded by the scenario's seed, so the noise stream is untouched). (N, 2) [m]."""
    rng = np.random.default_rng([seed, 0x5157])
    radius = spread * np.sqrt(rng.uniform(size=count))
    angle = rng.uniform(0.0, 2.0 * np.pi, size=count)
    return np.array(center[:2]) + radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
