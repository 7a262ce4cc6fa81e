"""A formation without a fixed shape (beyond the thesis; its outlook: "swarm behaviour ... like a fish
school looking for food"), docs/beyond.md, eq. (B.7).

The formation term e_i of the control laws (eqs. (4.2), (4.28), (6.2)) is replaced by springs of rest
length d along the communication graph's edges:

(B.7) e_i = sum_j (||r_j - r_i|| - d) (r_j - r_i) / ||r_j - r_i||

which pulls neighbours farther than d together (cohesion) and pushes nearer ones apart
(separation); the double integrator's relative-velocity damping theta sum_j (v_i - v_j) of eq. (4.28)
is the alignment, and the gradient term steers: the three rules of a flock (Reynolds; Olfati-Saber's
flocking with a navigational feedback) with the distributed gradient estimate as the food the school
seeks. The shape is whatever the springs settle to. Two agents at one point pull nothing (no direction).
"""

from __future__ import annotations

import numpy as np

from swarm_agent.core.graph import SwarmGraph


def spring_term(positions: np.ndarray, graph: SwarmGraph, spacing: float) -> np.ndarray:
    """Eq. (B.7) for every owned agent of the stack (rows): per link of the graph, summed per agent."""
    diff = positions[graph.cols] - positions[graph.rows]
    dist = np.linalg.norm(diff, axis=-1, keepdims=True)
    pull = np.divide(dist - spacing, dist, out=np.zeros_like(dist), where=dist > 0)
    return graph.sum_per_agent(pull * diff)
