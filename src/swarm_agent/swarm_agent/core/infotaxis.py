"""Infotaxis: a search that moves where it expects to learn most about where the source is (Vergassola,
Villermaux & Shraiman, Nature 445, 2007; docs/beyond.md, section 8).

Each searcher holds a posterior over the source's position on a square grid (the search area). Every
``decision_s`` it closes an observation: a *hit* if its reading rose above ``threshold`` at any step of the
period (with a MOX sensor, its gate already zeroes the rest), else a *miss*, at its mean position over the
period. The hit probability of a period at r for a source at r0 follows the paper's encounter rate for
particles of diffusivity D, lifetime tau, carried by the mean wind u:

    mu(r | r0) = R exp(u . (r - r0) / (2 D)) K0(|r - r0| / lambda),   lambda = sqrt(D tau / (1 + |u|^2 tau / (4 D)))
    P(hit) = 1 - exp(-mu dt)                                            (Vergassola et al., eq. 1 and Methods)

with R folding the emission rate and the sensor's size (|r - r0| is floored at ``sensor_radius_m``, where
K0 diverges), u the searcher's anemometer averaged over ``wind_time_s``. Bayes' rule multiplies the
posterior by P(hit) or 1 - P(hit) (kept as a log). The move: of five legs of ``decision_s`` at ``speed``
(stay, upwind, the two crosswinds, downwind), the one whose end gives the least expected entropy of the
posterior after its next observation, sum over hit/miss of P(outcome) S(posterior | outcome) (the paper's
eq. 2 without its "found" term: a robot here has no source detector, so a source is never confirmed by
standing on it; ``Outcomes`` carries the term for a searcher that has one, as in the paper's grid world,
docs/beyond.md, section 10). With ``space_aware`` the cost is Loisy & Eloy's J instead (``space_aware_cost``,
distances in legs). Once ``settle_mass`` of the posterior lies within ``settle_radius_m`` of its mode, the
searcher flies to the mode and stays there while that holds (our stopping rule: the benchmark scores where
a run ends). With ``probe_radius_m`` it keeps probing instead: of the legs that end within that distance of
the mode it flies the one of least cost, and homes only when none does. A posterior can settle on a mode
short of the source (a plume denser than its model says it should be there, seen by searchers that stand
still); a leg upwind of such a mode meets the hits that refute it (docs/beyond.md, section 16).

One hit model rarely fits every plume (docs/beyond.md, section 11). With ``alternative_models`` the posterior
is over (source cell, hit model) pairs, every model a priori as likely: Bayes' rule weighs each model by how
well it predicted the hits and misses so far (Bayesian model averaging), the legs are chosen on the joint
entropy and the mode is the source's, summed over the models. A model is an encounter rate (HitModel: D, tau, R)
or a measured table (HitTable: P(hit) per period at offsets along and across the wind from the source,
``table_hit_rates``; docs/beyond.md, section 15), for a plume no encounter rate fits.

Swarm infotaxis pools hits (``pool_neighbours``): agent i multiplies in the observations of itself and of its
graph neighbours j, each at j's mean position over the period, from what j shares every step anyway (its
measured position and concentration, swarm_msgs/ConsensusState), under i's own averaged wind (the neighbours'
are not shared; a formation spans metres, and the benchmark's wind is uniform in space). Neighbouring posteriors
then agree more and each move is chosen on a posterior fed by several sensors. Without pooling each agent is a
single robot. Like every part of the one step (core.step), ``step`` advances the owned rows of a stack: an
agent its star (itself and the neighbours it heard), the batch simulator the whole swarm.
The wanted velocity is flown by surge-cast's velocity loop (core.surge_cast.accelerations).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import numpy as np
from scipy.interpolate import RegularGridInterpolator
from scipy.special import k0e

from swarm_agent.core.graph import SwarmGraph
from swarm_agent.core.scenario.gas_schema import HitModel, HitTable, InfotaxisConfig

EXCLUDED_LOG = -1e9  # the upwind prior's log weight of a cell downwind of the start: never a source
EXCLUDED = 0.5 * EXCLUDED_LOG  # below this a cell is excluded (no observation raises it by 5e8 nats)


@dataclass(frozen=True)
class InfotaxisState:
    """The owned agents' searches, and the current period's observations of every agent they hear."""

    log_posterior: np.ndarray  # (owned, H) unnormalised log posterior of each owned agent over support(config)
    hit: np.ndarray  # (N,) bool, per agent of the swarm: a detection in the current period
    position_sum: np.ndarray  # (N, 2) sum of the period's measured positions, per agent
    samples: np.ndarray  # (N,) int: steps of the period heard from each agent
    steps: int  # steps of the current period
    wind: np.ndarray  # (owned, 2) the averaged anemometer [m/s]; NaN before the first reading
    wanted: np.ndarray  # (owned, 2) the current leg's velocity [m/s]
    settled: np.ndarray  # (owned,) bool: flying to / holding the posterior's mode

    @staticmethod
    def initial(owned: int, agents: int, hypotheses: int) -> InfotaxisState:  # hypotheses: len(support(config)[0])
        z = np.zeros((owned, 2))
        period = (np.zeros(agents, bool), np.zeros((agents, 2)), np.zeros(agents, int), 0)
        posterior = np.zeros((owned, hypotheses))
        return InfotaxisState(posterior, *period, np.full((owned, 2), np.nan), z.copy(), np.zeros(owned, bool))


@functools.lru_cache(maxsize=16)  # (a benchmark flies many fields, each search area once)
def grid(config: InfotaxisConfig) -> np.ndarray:
    """The cells' centres (G, 2): a square of half-width grid_radius_m around grid_centre (read-only)."""
    axis = np.arange(-config.grid_radius_m, config.grid_radius_m + 1e-9, config.cell_m)
    xs, ys = np.meshgrid(config.grid_centre[0] + axis, config.grid_centre[1] + axis, indexing="ij")
    cells = np.stack([xs.ravel(), ys.ravel()], axis=1)
    cells.flags.writeable = False
    return cells


def hit_rates(
    config: InfotaxisConfig, at: np.ndarray, winds: np.ndarray, cells: np.ndarray, models: np.ndarray | None = None
) -> np.ndarray:
    """mu dt: the expected encounters of one period at ``at`` from a source in each cell, (..., G) for ``at``
    (..., 2) and ``winds`` (..., 2); a period's hit probability is 1 - exp(-mu dt). ``models`` (G,), ascending:
    each cell's hit model, an index into ``hit_models(config)`` (None: the config's own, for every cell)."""
    every = hit_models(config)
    if models is None:
        return model_hit_rates(config, every[0], at, winds, cells)
    bounds = np.searchsorted(models, np.arange(len(every) + 1))
    blocks = [
        model_hit_rates(config, model, at, winds, cells[lo:hi])
        for model, lo, hi in zip(every, bounds[:-1], bounds[1:], strict=True)
    ]
    return np.concatenate(blocks, axis=-1)


def model_hit_rates(
    config: InfotaxisConfig, model: HitModel | HitTable, at: np.ndarray, winds: np.ndarray, cells: np.ndarray
) -> np.ndarray:
    """hit_rates under one model: the encounter rate of the module's docstring, or a measured table."""
    if isinstance(model, HitTable):
        return table_hit_rates(config, model, at, winds, cells)
    speed2 = np.sum(winds**2, axis=-1)[..., None]
    length = np.sqrt(model.diffusivity * model.lifetime_s / (1.0 + speed2 * model.lifetime_s / (4.0 * model.diffusivity)))
    offset = at[..., None, :] - cells  # r - r0
    distance = np.maximum(np.linalg.norm(offset, axis=-1), config.sensor_radius_m)
    x = distance / length
    drift = np.einsum("...gk,...k->...g", offset, winds) / (2.0 * model.diffusivity)
    log_mu = np.log(model.hit_rate) + drift + np.log(k0e(x)) - x
    return np.exp(np.minimum(log_mu, 30.0)) * config.decision_s


TABLE_FLOOR = 1e-3  # a table's probabilities are kept within [this, 1 - this]: a measured 0 (or 1) of a few thousand
# periods is a finite sample, and a single hit (or miss) must not rule a cell out for good


def table_hit_rates(config: InfotaxisConfig, table: HitTable, at: np.ndarray, winds: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """hit_rates under a measured table: P(hit) at the offset r - r0 in the frame of the searcher's wind
    (along: downwind, across: either side), linear between the table's offsets, its last row farther
    downwind, TABLE_FLOOR upwind of its first row and beyond its last offset across; mu dt = -log(1 - P) per
    ``table.period_s``, scaled to ``decision_s`` (periods independent)."""
    speed = np.linalg.norm(winds, axis=-1, keepdims=True)
    down = np.where(speed > 1e-9, winds / np.maximum(speed, 1e-9), np.array([1.0, 0.0]))
    offset = at[..., None, :] - cells
    along = np.einsum("...gk,...k->...g", offset, down)
    across = np.abs(offset[..., 0] * down[..., None, 1] - offset[..., 1] * down[..., None, 0])
    lo, hi = table.along_m[0], table.across_m[-1]
    inside = np.stack([np.clip(along, lo, table.along_m[-1]), np.minimum(across, hi)], axis=-1)
    p = _interpolator(table)(inside.reshape(-1, 2)).reshape(along.shape)
    p = np.where((along < lo) | (across > hi), TABLE_FLOOR, p)
    return -np.log1p(-p) * (config.decision_s / table.period_s)


@functools.lru_cache(maxsize=16)
def _interpolator(table: HitTable) -> RegularGridInterpolator:
    probability = np.clip(np.array(table.probability), TABLE_FLOOR, 1.0 - TABLE_FLOOR)
    return RegularGridInterpolator((np.array(table.along_m), np.array(table.across_m)), probability)


def hit_models(config: InfotaxisConfig) -> list[HitModel | HitTable]:
    """The models the posterior weighs: the config's own encounter rate, then its alternative_models."""
    return [HitModel(config.diffusivity, config.lifetime_s, config.hit_rate), *config.alternative_models]


@functools.lru_cache(maxsize=16)
def support(config: InfotaxisConfig) -> tuple[np.ndarray, np.ndarray | None]:
    """The posterior's hypotheses: (source cell, hit model) pairs, model-major, as their cells (H, 2) and
    models (H,) (None with one model: H = G, the grid itself). Read-only."""
    cells = grid(config)
    count = len(hit_models(config))
    if count == 1:
        return cells, None
    tiled, models = np.tile(cells, (count, 1)), np.repeat(np.arange(count), len(cells))
    tiled.flags.writeable = models.flags.writeable = False
    return tiled, models


def marginal(config: InfotaxisConfig, posterior: np.ndarray) -> np.ndarray:
    """The posterior over the grid's cells alone (N, G), summed over the hit models."""
    return posterior.reshape(len(posterior), len(hit_models(config)), -1).sum(axis=1)


def normalised(log_posterior: np.ndarray) -> np.ndarray:
    p = np.exp(log_posterior - log_posterior.max(axis=-1, keepdims=True))
    return p / p.sum(axis=-1, keepdims=True)


def legs(winds: np.ndarray) -> np.ndarray:
    """The five leg directions of each searcher (N, 5, 2): stay, upwind, the two crosswinds, downwind."""
    speed = np.linalg.norm(winds, axis=1, keepdims=True)
    up = np.where(speed > 1e-9, -winds / np.maximum(speed, 1e-9), np.array([[1.0, 0.0]]))
    left = np.stack([-up[:, 1], up[:, 0]], axis=1)
    return np.stack([np.zeros_like(up), up, left, -left, -up], axis=1)


def step(
    config: InfotaxisConfig,
    state: InfotaxisState,
    period: float,
    graph: SwarmGraph,
    agents: np.ndarray,
    positions: np.ndarray,
    readings: np.ndarray,
    winds: np.ndarray,
) -> tuple[np.ndarray, InfotaxisState]:
    """One control period of the owned rows of a stack: their wanted velocities (owned, 2) and the next state.

    ``graph``: the stack's links (an owned row pools itself, then its neighbours in ascending order, with
    ``pool_neighbours``); ``agents`` (n,): the rows' agents (indices into the swarm); ``positions`` (n, 2) and
    ``readings`` (n,): the rows' measured positions and concentrations; ``winds`` (owned, 2): the owned agents'
    anemometers."""
    cells, models = support(config)
    owned = len(winds)
    gain = min(period / config.wind_time_s, 1.0)
    first = np.isnan(state.wind[:, 0])
    wind = np.where(first[:, None], winds, state.wind + gain * (winds - state.wind))
    log_posterior = state.log_posterior
    if config.upwind_prior and first.any():
        downwind = np.einsum("ngk,nk->ng", cells[None, :, :] - positions[:owned, None, :], winds) > 0.0
        log_posterior = np.where(first[:, None] & downwind, EXCLUDED_LOG, log_posterior)
    hit, position_sum, samples = state.hit.copy(), state.position_sum.copy(), state.samples.copy()
    hit[agents] |= readings > config.threshold
    position_sum[agents] += positions
    samples[agents] += 1
    state = replace(
        state, log_posterior=log_posterior, hit=hit, position_sum=position_sum, samples=samples, steps=state.steps + 1, wind=wind
    )
    if state.steps * period < config.decision_s - 1e-9:
        return state.wanted, state
    log_posterior = log_posterior.copy()
    for i in range(owned):  # Bayes' rule over the pooled observations, each under i's wind
        pool = agents[np.array([i, *graph.neighbours(i)]) if config.pool_neighbours else np.array([i])]
        heard = pool[samples[pool] > 0]
        where = position_sum[heard] / samples[heard, None]
        live = np.flatnonzero(log_posterior[i] > EXCLUDED)  # (the prior's excluded cells stay excluded)
        at_models = models[live] if models is not None else None
        mu = hit_rates(config, where, np.repeat(wind[i : i + 1], len(heard), axis=0), cells[live], at_models)  # (heard, L)
        likelihood = np.where(hit[heard, None], np.log(np.maximum(-np.expm1(-mu), 1e-300)), -mu)
        total = log_posterior[i, live]
        for row in likelihood:  # in the pool's order: an agent and the batch add the same terms alike
            total = total + row
        log_posterior[i, live] = total
    wanted, settled = choose_legs(config, normalised(log_posterior), positions[:owned], wind)
    cleared = InfotaxisState.initial(owned, len(hit), cells.shape[0])
    return wanted, replace(cleared, log_posterior=log_posterior, wind=wind, wanted=wanted, settled=settled)


def choose_legs(
    config: InfotaxisConfig, posterior: np.ndarray, positions: np.ndarray, winds: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each searcher's next leg velocity (N, 2): the least expected entropy (eq. 2 of the paper), or, settled,
    the mode (with ``probe_radius_m``, the least of the legs that end near it).

    ``posterior`` (N, H) over ``support(config)``. Over the hypotheses a searcher still gives weight (the rest
    add nothing to either outcome), the entropy of the posterior after outcome o, w = P P(o | h) normalised by
    rho_o = sum w, is log rho_o - sum w (log P + log P(o | h)) / rho_o. With several hit models it is the
    entropy over (source, model) pairs, the source's plus the model's given the source."""
    cells, models = support(config)
    directions = legs(winds)  # (N, 5, 2)
    ends = positions[:, None, :] + config.speed * config.decision_s * directions
    expected = np.zeros(directions.shape[:2])
    for i in range(len(positions)):  # each over its own cells: independent searchers' posteriors differ
        alive = np.flatnonzero(posterior[i] > 1e-12)
        prior = posterior[i, alive]
        at_models = models[alive] if models is not None else None
        mu = hit_rates(config, ends[i], np.repeat(winds[i : i + 1], 5, axis=0), cells[alive], at_models)  # (5, A)
        p = -np.expm1(-mu)
        likelihoods = np.stack([p, 1.0 - p], axis=1)  # (5 legs, hit / miss, A)
        log_likelihoods = np.stack([np.log(np.maximum(p, 1e-300)), -mu], axis=1)
        outcomes = Outcomes.of(prior, likelihoods, log_likelihoods)
        if config.space_aware:  # the cells' distances from each leg's end, in legs
            moves = np.linalg.norm(ends[i][:, None, :] - cells[alive][None], axis=-1) / (config.speed * config.decision_s)
            expected[i] = space_aware_cost(outcomes, moves)
        else:
            expected[i] = expected_entropy(outcomes)
    rows = np.arange(len(positions))
    wanted = config.speed * directions[rows, np.argmin(expected, axis=1)]
    where, over = grid(config), marginal(config, posterior)
    mode = where[np.argmax(over, axis=1)]  # (N, 2)
    near = np.linalg.norm(where[None, :, :] - mode[:, None, :], axis=-1) <= config.settle_radius_m
    settled = np.sum(np.where(near, over, 0.0), axis=1) >= config.settle_mass
    to_mode = mode - positions
    distance = np.linalg.norm(to_mode, axis=1, keepdims=True)
    homing = to_mode / np.maximum(distance, 1e-9) * np.minimum(config.speed, distance / config.decision_s)
    if config.probe_radius_m > 0.0:  # settled, the cheapest leg that ends near the mode (none there: home)
        inside = np.linalg.norm(ends - mode[:, None, :], axis=-1) <= config.probe_radius_m  # (N, 5)
        probe = config.speed * directions[rows, np.argmin(np.where(inside, expected, np.inf), axis=1)]
        homing = np.where(inside.any(axis=1)[:, None], probe, homing)
    return np.where(settled[:, None], homing, wanted), settled


@dataclass(frozen=True)
class Outcomes:
    """What each action's next observation o could leave of a posterior (Vergassola et al. 2007, eq. 2).

    For K actions, O outcomes other than "found" and A cells: ``found`` (K,) the probability that action k ends
    on the source; ``probability`` (K, O) rho_o = P(o | not found); ``entropy`` (K, O) [nats] and ``weight``
    (K, O, A) the posterior after o, unnormalised (weight / rho_o)."""

    found: np.ndarray
    probability: np.ndarray
    entropy: np.ndarray
    weight: np.ndarray

    @staticmethod
    def of(
        prior: np.ndarray,
        likelihoods: np.ndarray,
        log_likelihoods: np.ndarray,
        found: np.ndarray | None = None,
    ) -> Outcomes:
        """``prior`` (A,) normalised over the cells it gives weight, ``likelihoods`` (K, O, A) P(o | source in
        the cell) after action k (and their logs, given where they are known exactly, e.g. log(1 - P) = -mu),
        ``found`` (K, A) bool: the cells where action k would see the source (None: no source detector, the
        found term is zero). The entropy after o, with
        w = P' P(o | cell) and P' the prior given "not found", is log rho_o - sum w (log P' + log P(o | cell)) / rho_o."""
        k, log_prior = likelihoods.shape[0], np.log(prior)
        if found is None:
            p_found, kept, log_kept = np.zeros(k), prior[None, :], log_prior[None, :]
        else:
            p_found = np.sum(np.where(found, prior, 0.0), axis=1)  # (K,)
            rest = np.maximum(1.0 - p_found, 1e-300)[:, None]
            kept, log_kept = np.where(found, 0.0, prior) / rest, log_prior - np.log(rest)
        probability, entropy, weight = [], [], []
        for o in range(likelihoods.shape[1]):
            w = kept * likelihoods[:, o]
            rho = np.maximum(w.sum(axis=-1), 1e-300)
            entropy.append(np.log(rho) - np.sum(w * (log_kept + log_likelihoods[:, o]), axis=-1) / rho)
            probability.append(rho)
            weight.append(w)
        return Outcomes(p_found, np.stack(probability, axis=1), np.stack(entropy, axis=1), np.stack(weight, axis=1))


def expected_entropy(outcomes: Outcomes) -> np.ndarray:
    """Infotaxis's cost of each action (K,): the expected entropy after its observation, P_found 0 +
    (1 - P_found) sum_o rho_o S_o (Vergassola et al. 2007, eq. 2; the move minimises it)."""
    expected = np.zeros(outcomes.found.shape)
    for o in range(outcomes.probability.shape[1]):  # in outcome order: an agent and the batch add alike
        expected += outcomes.probability[:, o] * outcomes.entropy[:, o]
    return (1.0 - outcomes.found) * expected


def space_aware_cost(outcomes: Outcomes, distances: np.ndarray) -> np.ndarray:
    """Space-aware infotaxis's cost of each action (K,) (Loisy & Eloy, Proc. R. Soc. A 478, 2022, its
    definition of space-aware infotaxis):
    the expected J = log2(D + 2^(H - 1) - 1/2) after its observation, J = 0 once found, with H the entropy in
    bits and D = sum_x p(x) d(x) the posterior's mean distance to the searcher; ``distances`` (K, A): d of each
    cell from action k's end, in moves (the grid's Manhattan distance)."""
    rho = outcomes.probability
    mean_distance = np.einsum("koa,ka->ko", outcomes.weight, distances) / rho
    bits = outcomes.entropy / np.log(2.0)
    j = np.log2(np.maximum(mean_distance + 2.0 ** (bits - 1.0) - 0.5, 1e-300))
    return (1.0 - outcomes.found) * np.sum(rho * j, axis=1)
