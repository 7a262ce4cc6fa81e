"""Communication graphs: adjacency, Laplacians, connectivity (thesis Sec. 1.3).

Agents are numbered 1..N in scenarios and messages; arrays here are 0-based.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import sparse

# Fig. 1.4: the ring 2-3-4-5-6-7-2 plus spokes from the centre agent 1 to
# agents 2, 4 and 6. The thesis does not print the edges; this is the
# hexagon graph whose lambda_2(L) is the quoted 1.382 (READING_NOTES.md).
THESIS_FIG_1_4_EDGES: tuple[tuple[int, int], ...] = (
    (2, 3),
    (3, 4),
    (4, 5),
    (5, 6),
    (6, 7),
    (7, 2),
    (1, 2),
    (1, 4),
    (1, 6),
)


def adjacency(n_agents: int, edges: Iterable[Sequence[int]]) -> np.ndarray:
    """Symmetric 0/1 adjacency matrix A = [a_ij] of an undirected graph (Sec. 1.3).

    ``edges`` holds 1-based agent pairs; duplicates are harmless. Returns an
    (N, N) float array with a zero diagonal.
    """
    a = np.zeros((n_agents, n_agents))
    for i, j in edges:
        a[i - 1, j - 1] = a[j - 1, i - 1] = 1.0
    np.fill_diagonal(a, 0.0)
    return a


def degree_matrix(a: np.ndarray) -> np.ndarray:
    """Delta = diag(A 1), the agents' degrees d_i on the diagonal (Sec. 1.3)."""
    return np.diag(a.sum(axis=1))


def laplacian(a: np.ndarray) -> np.ndarray:
    """Graph Laplacian L = Delta - A (Sec. 1.3)."""
    return degree_matrix(a) - a


def normalised_laplacian(a: np.ndarray) -> np.ndarray:
    """Normalised Laplacian L_bar = I - A_bar, a_bar_ij = 1/|N_i| (Sec. 1.3, Fax & Murray)."""
    deg = a.sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        a_bar = np.where(deg[:, None] > 0, a / deg[:, None], 0.0)
    return np.eye(len(a)) - a_bar


def laplacian_spectrum(a: np.ndarray) -> np.ndarray:
    """Eigenvalues of L in ascending order (L is symmetric for undirected graphs)."""
    return np.linalg.eigvalsh(laplacian(a))


def algebraic_connectivity(a: np.ndarray) -> float:
    """lambda_2(L): positive if and only if the graph is connected (Sec. 1.3)."""
    if len(a) < 2:
        return 0.0
    return float(laplacian_spectrum(a)[1])


def connected_components(a: np.ndarray) -> list[list[int]]:
    """The graph's connected components as sorted lists of 1-based agent ids."""
    n = len(a)
    seen = np.zeros(n, dtype=bool)
    components = []
    for start in range(n):
        if seen[start]:
            continue
        stack, members = [start], []
        seen[start] = True
        while stack:
            k = stack.pop()
            members.append(k + 1)
            for j in np.flatnonzero(a[k]):
                if not seen[j]:
                    seen[j] = True
                    stack.append(int(j))
        components.append(sorted(members))
    return components


def is_connected(a: np.ndarray) -> bool:
    """True if every agent can reach every other one through the graph."""
    return len(connected_components(a)) == 1


def neighbour_lists(a: np.ndarray) -> list[list[int]]:
    """N_i for every agent i, as 0-based index lists in ascending order."""
    return [np.flatnonzero(row).tolist() for row in a]


def assumption_1_violations(a: np.ndarray, formation: np.ndarray, tol: float = 1e-9) -> list[str]:
    """Check thesis Assumption 1 on the desired formation; one message per violation.

    Each agent needs |N_i| >= p neighbours, and agent i with its neighbours
    must not be collinear (p = 2) or coincident (p = 1) in the formation
    offsets ``formation`` (N, p): the matrix R_i of eq. (2.2) must have
    rank p. Also N >= p + 1 and the graph connected. Returns [] if it holds.
    """
    n, p = formation.shape
    problems = []
    if n < p + 1:
        problems.append(f"{n} agents cannot estimate a {p}-D gradient (need at least {p + 1})")
    if not is_connected(a):
        comps = " and ".join(str(c) for c in connected_components(a))
        problems.append(f"the graph is not connected: {comps} share no edge")
    for i, nbrs in enumerate(neighbour_lists(a)):
        if len(nbrs) < p:
            problems.append(
                f"agent {i + 1} has {len(nbrs)} neighbour(s) {[j + 1 for j in nbrs]}; a {p}-D gradient needs at least {p}"
            )
            continue
        z = formation[i] - formation[nbrs]
        sv = np.linalg.svd(z, compute_uv=False)
        if sv[-1] <= tol * max(sv[0], 1.0):
            problems.append(
                f"agent {i + 1} and its neighbours {[j + 1 for j in nbrs]} are collinear "
                "in the formation, so its gradient is not determined"
            )
    return problems


DENSE_UP_TO = 128


@dataclass(frozen=True)
class SwarmGraph:
    """The links of a stack of agents, in the form the one step (core.step) uses: O(links) work per step.

    A stack has ``n`` rows; the first ``owned`` are the agents a step advances, the others only lend their
    data. The whole swarm is a stack owning every row (``from_adjacency``); one agent's star is a stack
    owning row 0, its neighbours after it (``star``). ``rows``/``cols`` hold every link (i, j), j in N_i,
    of the owned rows i, sorted by i and then j; ``laplacian`` holds the owned rows of L = Delta - A
    (Sec. 1.3), (owned, n): a sparse matrix for large swarms, dense up to DENSE_UP_TO agents (where a
    sparse product's overhead costs more than the N^2 work: 7 agents, 10x).
    """

    n: int  # rows of the stack
    owned: int  # the first rows, whose links these are
    rows: np.ndarray  # (E,) int: owned agent i of each link
    cols: np.ndarray  # (E,) int: its neighbour j
    degrees: np.ndarray  # (owned,) d_i = |N_i|
    laplacian: np.ndarray | sparse.csr_array  # (owned, n)
    incidence: np.ndarray | sparse.csr_array  # (owned, E): 1 where link e starts at owned row i (sums per agent)
    one_plus_degrees: np.ndarray  # (owned, 1) 1 + d_i (the consensus filters' own-input gain)

    @staticmethod
    def from_adjacency(a: np.ndarray) -> SwarmGraph:
        """The whole swarm: every row owned, both directions of each edge of adjacency ``a`` (N, N)."""
        rows, cols = np.nonzero(a)  # row-major: sorted by i, then j
        degrees = np.bincount(rows, minlength=len(a))
        n = len(a)
        links = (np.ones(len(rows)), (rows, np.arange(len(rows))))
        if n <= DENSE_UP_TO:
            lap: np.ndarray | sparse.csr_array = laplacian(a)
            incidence: np.ndarray | sparse.csr_array = sparse.csr_array(links, shape=(n, len(rows))).toarray()
        else:
            lap = sparse.csr_array(sparse.diags_array(degrees.astype(float)) - sparse.csr_array(a))
            incidence = sparse.csr_array(links, shape=(n, len(rows)))
        return SwarmGraph(n, n, rows, cols, degrees, lap, incidence, (1.0 + degrees)[:, None])

    @staticmethod
    def star(n_neighbours: int) -> SwarmGraph:
        """One agent (row 0, owned) linked to ``n_neighbours`` neighbours (rows 1..): what its node holds."""
        cols = np.arange(1, n_neighbours + 1)
        lap = np.full((1, n_neighbours + 1), -1.0)
        lap[0, 0] = float(n_neighbours)
        rows, degrees = np.zeros(n_neighbours, dtype=int), np.array([n_neighbours])
        return SwarmGraph(n_neighbours + 1, 1, rows, cols, degrees, lap, np.ones((1, n_neighbours)), 1.0 + degrees[:, None])

    def neighbours(self, i: int) -> np.ndarray:
        """N_i of owned row i, as row indices in ascending order."""
        start, end = np.searchsorted(self.rows, [i, i + 1])  # rows are sorted
        return self.cols[start:end]

    def max_with_neighbours(self, shared: np.ndarray, own: np.ndarray) -> np.ndarray:
        """max(own_i, shared_j for j in N_i) per owned agent i (max-consensus): ``shared`` (n,) the stack's rows,
        ``own`` (owned,) each owned agent's own value."""
        result = np.array(own, copy=True)
        np.maximum.at(result, self.rows, shared[self.cols].astype(result.dtype))
        return result

    def sum_per_agent(self, per_link: np.ndarray) -> np.ndarray:
        """sum over j in N_i of a per-link quantity (E,) or (E, q) -> (owned,) or (owned, q): one product."""
        return np.asarray(self.incidence @ per_link)
