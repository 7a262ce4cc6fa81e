"""Infotaxis in its paper's own setting: the source-tracking grid world of Vergassola, Villermaux & Shraiman
(Nature 445, 2007), as Loisy & Eloy (Proc. R. Soc. A 478, 2022) define and evaluate it. A check of the method
against its papers, not a swarm method: it does not fly through core.step, but its choices are made by the
functions the swarm's infotaxis uses (core.infotaxis.Outcomes, expected_entropy, space_aware_cost).

``scripts/reproduce_infotaxis.sh [--episodes N] [--out DIR]`` writes the table of docs/beyond.md, section 10: ours
beside OTTO's evaluation of the same world and policy (REFERENCES), and whether each figure agrees.

The world (Loisy & Eloy, section 2; the OTTO package's documentation states the same):
- an n-dimensional grid of cells (n = 1 or 2 here); the searcher starts at its centre and each step moves to
  a neighbour along an axis (2n moves; staying is not allowed, a move off the grid is not offered);
- after a move it finds the source if it stands on it; otherwise it counts h hits, Poisson with mean
  mu(d) at Euclidean distance d (in cells) from the source, h >= H - 1 lumped into one outcome:
      n = 1: mu(d) = I 2L / (2L - 1) exp(-d / L)        n = 2: mu(d) = I K0(d / L) / ln(2L)
  with L = lambda / dx (the problem's size) and I = R dt (the source's intensity);
- the start: a first hit h0 >= 1, drawn from the distribution of hits in an infinite domain with a uniform
  source; the prior is p0(x) ~ P(h0 | x), zero under the searcher;
- the evaluation, which needs no drawn source: each step's hits are drawn from the posterior's own
  prediction, sum_x P(h | x) p(x); the episode's chance of finding the source on step t is P(T >= t) p(x_t),
  and it goes on until P(T > t) < 1e-6, or fails (a step budget, or the searcher going back and forth more than
  8 times). The mean arrival time is E[T] of the episodes that end, the probability of never arriving the
  episodes' mean P(T > t_end) over all;
- ties: moves whose costs lie within 1e-10 of the least are tied, and the one likeliest to find the source wins
  (then the first). Infotaxis needs it: once the posterior is certain, every move leaves it certain, so
  stepping onto the source and stepping away both cost 0 (eq. 2); OTTO breaks that tie the same way (a sure
  find costs -1e-10 there). Without it 1.1 % of 1-D episodes went back and forth beside the source, for good.

Sizes as OTTO sets them: H = ceil(mu(1) + sqrt(mu(1))) + 1 outcomes; the grid is the smallest whose ball holds
all but 1e-3 of p0 for every h0; the step budget 4 N in 1-D, else 5 10^n L, divided by sqrt(mu(L)) where
mu(L) < 1 (10 N^n where mu(L) < 1e-3).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.special import k0
from scipy.stats import poisson

from swarm_agent.core.infotaxis import Outcomes, expected_entropy, space_aware_cost

STOP_P = 1e-6  # an episode ends once the source has been found with probability 1 - STOP_P
STUCK_REPEATS = 8  # more back-and-forth moves than this in a row: stuck, a failure
TIE = 1e-10  # moves whose costs differ by less are tied (OTTO's EPSILON_CHOICE): the likeliest to find the source wins

Policy = Callable[[Outcomes, np.ndarray], np.ndarray]  # (outcomes, distances (K, A) in moves) -> cost (K,)
POLICIES: dict[str, Policy] = {  # what each move is worth: the least wins
    "infotaxis": lambda outcomes, distances: expected_entropy(outcomes),  # Vergassola et al. 2007
    "space_aware": space_aware_cost,  # Loisy & Eloy 2022
}


@dataclass(frozen=True)
class GridWorld:
    """The dimensionless problem: its dimension n, size L = lambda/dx and intensity I = R dt."""

    dims: int
    size: float
    intensity: float

    def mean_hits(self, distance: np.ndarray) -> np.ndarray:
        """mu(d) (the model above), d in cells and > 0."""
        d = np.asarray(distance, dtype=float)
        if self.dims == 1:
            return self.intensity * 2.0 * self.size / (2.0 * self.size - 1.0) * np.exp(-d / self.size)
        if self.dims == 2:
            return self.intensity * k0(d / self.size) / math.log(2.0 * self.size)
        raise ValueError(f"dims {self.dims}: the grid world here has 1 or 2 dimensions")

    @property
    def outcomes(self) -> int:
        """H: the hit counts 0 .. H - 2, and H - 1 or more."""
        mu1 = float(self.mean_hits(np.array(1.0)))
        return int(math.ceil(mu1 + math.sqrt(mu1))) + 1

    def hit_probabilities(self, distance: np.ndarray) -> np.ndarray:
        """P(h | d) (H, ...): Poisson, the last outcome lumping h >= H - 1."""
        mu = self.mean_hits(distance)
        h = np.arange(self.outcomes - 1).reshape((-1,) + (1,) * mu.ndim)
        below = poisson.pmf(h, mu)
        return np.concatenate([below, np.maximum(1.0 - below.sum(axis=0, keepdims=True), 0.0)])

    def lattice(self) -> np.ndarray:
        """The distances of the cells around a searcher (the infinite domain, cut at 60 L where p0 is nil)."""
        reach = int(60 * self.size)
        axis = np.arange(-reach, reach + 1)
        d = np.sqrt(sum(g**2 for g in np.meshgrid(*([axis] * self.dims), indexing="ij"))).ravel()
        return np.sort(d[(d > 0) & (d <= reach)])

    def first_hits(self) -> np.ndarray:
        """P(h0) for h0 = 1 .. H - 1 (index h0 - 1): hits in an infinite domain, uniform source."""
        p = self.hit_probabilities(self.lattice()).sum(axis=1)[1:]
        return p / p.sum()

    def cells_per_axis(self) -> int:
        """N (odd): the smallest grid whose ball of diameter N holds all but 1e-3 of p0 for every h0."""
        d = self.lattice()
        probabilities = self.hit_probabilities(d)
        radius = 0.0
        for h0 in range(1, self.outcomes):
            mass = np.cumsum(probabilities[h0])
            radius = max(radius, float(d[np.argmax(mass / mass[-1] > 1.0 - 1e-3)]))
        return 2 * int(math.ceil(radius)) + 1

    def step_budget(self, n: int) -> int:
        if self.dims == 1:
            return 4 * n
        at_size = float(self.mean_hits(np.array(self.size)))  # the mean hits one L from the source
        if at_size < 1e-3:
            return 10 * n**self.dims
        return int(round(5 * 10**self.dims * self.size / math.sqrt(min(at_size, 1.0))))


class Search:
    """One searcher on an N^n grid: its posterior, position and the likelihood tables it reads."""

    def __init__(self, world: GridWorld, n: int):
        self.world, self.n = world, n
        offsets = np.arange(-(n - 1), n)
        grids = np.meshgrid(*([offsets] * world.dims), indexing="ij")
        distance = np.sqrt(sum(g.astype(float) ** 2 for g in grids))
        table = world.hit_probabilities(np.maximum(distance, 1.0))
        table[(slice(None),) + (n - 1,) * world.dims] = 1.0 / world.outcomes  # under the searcher: found instead
        self.table = table  # P(h | offset) (H, 2N - 1, ...)
        self.log_table = np.log(np.maximum(table, 1e-300))
        self.manhattan = np.sum(np.abs(np.stack(grids)), axis=0).astype(float)
        self.moves = [tuple(int(s * (a == axis)) for a in range(world.dims)) for axis in range(world.dims) for s in (-1, 1)]

    def window(self, table: np.ndarray, at: tuple[int, ...]) -> np.ndarray:
        """``table`` (..., 2N - 1, ...) seen from cell ``at``: (..., N^n) over the grid's cells."""
        index = tuple(slice(self.n - 1 - a, 2 * self.n - 1 - a) for a in at)
        return table[(Ellipsis,) + index].reshape(table.shape[: table.ndim - self.world.dims] + (-1,))

    def flat(self, at: tuple[int, ...]) -> int:
        return int(np.ravel_multi_index(at, (self.n,) * self.world.dims))

    def choose(self, posterior: np.ndarray, at: tuple[int, ...], policy: Policy) -> tuple[int, ...]:
        """The next cell: the move whose observation leaves the least expected cost (infotaxis: entropy;
        space_aware: J)."""
        ends = [tuple(a + m for a, m in zip(at, move, strict=True)) for move in self.moves]
        ends = [e for e in ends if all(0 <= c < self.n for c in e)]
        alive = np.flatnonzero(posterior > 1e-300)
        prior = posterior[alive]
        likelihoods = np.stack([self.window(self.table, e)[:, alive] for e in ends])  # (K, H, A)
        log_likelihoods = np.stack([self.window(self.log_table, e)[:, alive] for e in ends])
        found = np.zeros((len(ends), len(alive)), bool)
        for k, e in enumerate(ends):
            found[k] = alive == self.flat(e)
        outcomes = Outcomes.of(prior, likelihoods, log_likelihoods, found)
        distances = np.stack([self.window(self.manhattan, e)[alive] for e in ends])
        cost = policy(outcomes, distances)
        tied = np.flatnonzero(cost <= cost.min() + TIE)
        return ends[int(tied[np.argmax(outcomes.found[tied])])]

    def episode(self, policy: Policy, rng: np.random.Generator) -> tuple[float, float]:
        """One search: (E[T] over its outcomes given it ends, P(it never ends))."""
        world = self.world
        centre = (self.n // 2,) * world.dims
        h0 = 1 + rng.choice(world.outcomes - 1, p=world.first_hits())
        posterior = self.window(self.table, centre)[h0].copy()
        posterior[self.flat(centre)] = 0.0
        posterior /= posterior.sum()
        at, before, back_and_forth = centre, centre, 0
        remaining, mean_t, found_mass = 1.0, 0.0, 0.0
        for t in range(1, world.step_budget(self.n) + 1):
            nxt = self.choose(posterior, at, policy)
            back_and_forth = back_and_forth + 1 if nxt == before else 0
            before, at = at, nxt
            here = self.flat(at)
            p_end = posterior[here]
            mean_t += t * remaining * p_end
            found_mass += remaining * p_end
            remaining *= 1.0 - p_end
            if remaining < STOP_P or back_and_forth > STUCK_REPEATS:
                break
            posterior[here] = 0.0
            posterior /= posterior.sum()
            likelihood = self.window(self.table, at)
            predicted = likelihood @ posterior
            h = rng.choice(world.outcomes, p=predicted / predicted.sum())
            posterior *= likelihood[h]
            posterior /= posterior.sum()
        return mean_t / max(found_mass, 1e-300), remaining


def evaluate(world: GridWorld, policy: str, episodes: int, seed: int) -> dict:
    """Mean arrival time (with a 95 % interval over episodes) and the probability of never arriving."""
    n = world.cells_per_axis()
    search = Search(world, n)
    rng = np.random.default_rng(seed)
    runs = np.array([search.episode(POLICIES[policy], rng) for _ in range(episodes)])
    arrival, never = runs[:, 0], runs[:, 1]
    weights = 1.0 - never
    mean = float(np.sum(weights * arrival) / np.sum(weights))
    half = 1.96 * float(np.std(arrival, ddof=1)) / math.sqrt(episodes)
    never_half = 1.96 * float(np.std(never, ddof=1)) / math.sqrt(episodes)
    return {
        "dims": world.dims,
        "size": world.size,
        "intensity": world.intensity,
        "policy": policy,
        "episodes": episodes,
        "seed": seed,
        "cells_per_axis": n,
        "hit_outcomes": world.outcomes,
        "mean_arrival_steps": mean,
        "mean_arrival_interval": [mean - half, mean + half],
        "failed_episodes": int(np.sum(never >= STOP_P)),  # stuck or out of steps
        "p_never_arrives": float(np.mean(never)),
        "p_never_arrives_lower_95": float(max(np.mean(never) - never_half, 0.0)),
        "p_never_arrives_upper_95": float(np.mean(never) + never_half),
    }


@dataclass(frozen=True)
class Reference:
    """A figure from outside this project for one world and policy: the mean arrival [steps] with its 95 %
    interval, and the probability of never arriving with its own (None where the source gives none)."""

    source: str
    mean_arrival_steps: float
    mean_arrival_interval: tuple[float, float] | None
    p_never_arrives: float | None
    p_never_arrives_interval: tuple[float, float] | None
    failed: str | None = None  # its failed episodes (stuck or out of steps), "k / episodes"

    def agrees(self, row: dict) -> dict[str, bool]:
        """Whether ``row`` (an ``evaluate`` result) meets each of this reference's figures: within 10 % of it, or
        the two 95 % intervals overlap (docs/beyond.md, section 10)."""
        checks = {
            "mean_arrival_steps": agreeing(
                row["mean_arrival_steps"], row["mean_arrival_interval"], self.mean_arrival_steps, self.mean_arrival_interval
            )
        }
        if self.p_never_arrives is not None:
            ours = (row["p_never_arrives_lower_95"], row["p_never_arrives_upper_95"])
            checks["p_never_arrives"] = agreeing(
                row["p_never_arrives"], ours, self.p_never_arrives, self.p_never_arrives_interval
            )
        return checks


def agreeing(ours: float, our_interval: tuple[float, float], theirs: float, their_interval: tuple[float, float] | None) -> bool:
    lo, hi = their_interval if their_interval is not None else (theirs, theirs)
    return abs(ours - theirs) <= 0.1 * abs(theirs) or (our_interval[0] <= hi and lo <= our_interval[1])


# OTTO's own evaluation: Loisy & Eloy's package (github.com/C0PEP0D/otto, commit 1467029), otto/evaluate/evaluate.py
# with its defaults but for the world and the policy (POLICY 0: infotaxis, 1: space-aware infotaxis), run on this
# machine on 2026-12-24: episodes until the mean's error is below 1 %. Its printed mean and 95 % half-width; P(never)
# and its interval from its per-episode p_not_found (docs/figures/infotaxis_gridworld/otto: its statistics and
# parameters, and summary.json, what was drawn from its per-episode monitoring file). Their tables and
# dataset are not reachable from here; this is the code that made them.
OTTO = "OTTO's evaluate.py (Loisy & Eloy's code, commit 1467029), run here"
REFERENCES = {
    (1, 2.0, 2.0, "infotaxis"): Reference(OTTO, 13.042, (12.893, 13.191), 1.985e-7, (1.947e-7, 2.024e-7), "0 / 16000"),
    (1, 2.0, 2.0, "space_aware"): Reference(OTTO, 7.294, (7.218, 7.370), 2.081e-7, (2.042e-7, 2.121e-7), "0 / 16000"),
    (2, 1.0, 1.0, "infotaxis"): Reference(OTTO, 14.022, (13.747, 14.297), 1.675e-4, (0.629e-4, 2.721e-4), "18 / 6400"),
    (2, 1.0, 1.0, "space_aware"): Reference(OTTO, 13.542, (13.286, 13.798), 4.257e-7, (4.002e-7, 4.513e-7), "1 / 6400"),
}
# The near-optimal policy of OTTO's README for the world of its learn defaults (deep reinforcement learning): no
# policy can arrive sooner on average, so a mean below it (beyond its interval) would mean our world is not theirs.
OPTIMUM = {(1, 2.0, 2.0): Reference("optimal (near-optimal deep RL, OTTO's README)", 7.15, None, None, None)}
SETTINGS = ((1, 2.0, 2.0), (2, 1.0, 1.0))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=2000, help="episodes per setting and policy (default 2000)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("runs/infotaxis_gridworld"))
    args = parser.parse_args(argv)
    if args.episodes < 2:
        parser.error("--episodes must be at least 2 (the interval needs two)")
    rows = [evaluate(GridWorld(*s), p, args.episodes, args.seed) for s in SETTINGS for p in POLICIES]
    for r in rows:
        ref = REFERENCES.get((r["dims"], r["size"], r["intensity"], r["policy"]))
        r["reference"] = {**asdict(ref), "agrees": ref.agrees(r)} if ref else None
    args.out.mkdir(parents=True, exist_ok=True)
    optimum = {str(k): asdict(v) for k, v in OPTIMUM.items()}
    (args.out / "infotaxis_gridworld.json").write_text(json.dumps({"rows": rows, "optimum": optimum}, indent=1))
    header = ("n", "L", "I", "policy", "mean arrival [steps] (95 %)", "P(never) (95 %), failed")
    print("| " + " | ".join((*header, "OTTO, same world: mean; P(never), failed", "agrees")) + " |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        lo, hi = r["mean_arrival_interval"]
        mean = f"{r['mean_arrival_steps']:.2f} ({lo:.2f}-{hi:.2f})"
        never = f"{r['p_never_arrives']:.1e} ({r['p_never_arrives_lower_95']:.1e}-{r['p_never_arrives_upper_95']:.1e})"
        never += f", {r['failed_episodes']} / {r['episodes']}"
        ref = r["reference"]
        cite, agrees = "not measured", "-"
        if ref is not None:
            cite = f"{ref['mean_arrival_steps']:.2f}; {ref['p_never_arrives']:.1e}, {ref['failed']}"
            agrees = ", ".join(f"{k}: {'yes' if v else 'NO'}" for k, v in ref["agrees"].items())
        print(f"| {r['dims']} | {r['size']:g} | {r['intensity']:g} | {r['policy']} | {mean} | {never} | {cite} | {agrees} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
