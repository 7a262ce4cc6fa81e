"""Error types of the swarm-seek core.

Each role has one class; they subclass built-ins so callers may catch either.
"""


class ScenarioError(ValueError):
    """A scenario (YAML or typed config) is invalid.

    The message names the field, the bad value and what is allowed, e.g.
    ``graph.edges[3]: agent 9 does not exist (agents are 1..7)``.
    """


class SampledDataUnstableError(ScenarioError):
    """The (gains, graph, control period) triple gives an unstable sampled loop."""


class RankDeficientNeighbourhoodError(ArithmeticError):
    """An agent's neighbourhood does not determine a gradient.

    Raised when agent i and its neighbours are collinear or coincident, or
    when it has fewer than p neighbours (thesis Assumption 1): the
    least-squares matrix R_i^T R_i of eq. (2.3) is then singular.
    """
