"""The schema of a turbulent gas plume and of the gas sensors that read it (beyond the thesis; docs/beyond.md).

A filament plume (``field.filaments``) is the filament model of Farrell et al. (2002), which GADEN also
builds on: filaments released at the sources, carried by a wind that meanders, spread by turbulence and
growing with age. The sensors (``sensors``) are a metal-oxide (MOX) response on the concentration reading
and an anemometer. Both are the simulator's: a robot's own sensors have their own physics.
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_FILAMENTS = 20_000  # alive at once over all sources (release_rate x lifetime_s each): bounds memory and time
MAX_WIND_SAMPLES = 10_000  # a given wind time series


@dataclass(frozen=True)
class Wind:
    """A wind uniform in space: a mean speed and direction whose direction meanders as an Ornstein-Uhlenbeck
    process (standard deviation ``meander_deg``, time constant ``meander_time_s``), or a given time series."""

    speed: float  # mean speed [m/s]
    direction_deg: float  # where it blows towards, counter-clockwise from +x [deg]
    meander_deg: float = 0.0  # stationary standard deviation of the direction about its mean [deg]
    meander_time_s: float = 10.0  # the direction's correlation time [s]
    series: tuple[tuple[float, float, float], ...] = ()  # (time_s, speed, direction_deg), linear in between


@dataclass(frozen=True)
class Filaments:
    """Filaments released at each source, advected, random-walked and growing (field_server.filament_plume)."""

    sources: tuple[tuple[float, float], ...]  # [m]; equal sources
    wind: Wind
    release_rate: float  # filaments per second per source [1/s]
    filament_amount: float  # Q: what one filament carries [field unit m^2]; a filament reads Q / (2 pi R^2) at its centre
    initial_radius: float  # R_0 [m]
    growth_rate: float  # gamma: R^2 = R_0^2 + gamma age [m^2/s]
    turbulence: float  # the random walk's standard deviation per axis after one second [m / sqrt(s)]
    lifetime_s: float  # a filament is dropped this long after its release [s]
    seed: int


@dataclass(frozen=True)
class MoxSensor:
    """A metal-oxide gas sensor: a first-order response rising with ``rise_time_s`` and decaying with
    ``decay_time_s``, clipped at ``saturation``; readings below ``threshold`` read 0 (no detection)."""

    rise_time_s: float  # [s]
    decay_time_s: float  # [s]
    saturation: float  # [field unit]
    threshold: float  # [field unit]


@dataclass(frozen=True)
class Sensors:
    """The simulated sensors beyond position, velocity and the (noisy) concentration."""

    mox: MoxSensor | None = None  # the concentration reading goes through a MOX response
    anemometer_noise_std: float | None = None  # an anemometer on each agent, white noise per axis [m/s]; None: none

    @property
    def has_anemometer(self) -> bool:
        return self.anemometer_noise_std is not None


@dataclass(frozen=True)
class PlumeSearchConfig:
    """plume_search: the swarm seeks a gas plume's source upwind, remembering where gas rose furthest upwind
    (core.plume_search; docs/beyond.md, section 7)."""

    surge_time_s: float = 0.5  # the formation surges upwind this long after the last detection anyone shared [s]
    wind_average_s: float = 20.0  # each agent's anemometer, low-passed with this time constant: "upwind" [s]
    rise: float = 0.3  # a detection: the reading rose by more than this within rise_window_s
    rise_window_s: float = 0.5  # [s]
    wait_s: float = 10.0  # after a surge it goes back to the remembered point and waits there until this long after [s]
    first_leg_s: float = 2.0  # casting: crosswind legs, the first this long [s] ...
    leg_growth: float = 1.5  # ... each next one this many times longer
    arrive_m: float = 0.2  # the formation is at the remembered point within this distance [m]
    speed_factor: float = 1.0  # the direction's length, in place of the normalised gradient's 1: the formation
    # travels this many times the source-seeking speed (1/gamma with the double integrator)


@dataclass(frozen=True)
class HitModel:
    """One encounter-rate model of infotaxis' hits (core.infotaxis.hit_rates): D, tau and R."""

    diffusivity: float  # D [m^2/s]
    lifetime_s: float  # tau [s]
    hit_rate: float  # R [1/s]


@dataclass(frozen=True)
class HitTable:
    """A measured hit model (core.infotaxis.table_hit_rates): the probability of a hit in one period of
    ``period_s`` at each offset from the source, along the mean wind (downwind positive) and across it (either
    side alike), as field_server.experiments.hit_table measures it in a plume."""

    along_m: tuple[float, ...]  # ascending [m]
    across_m: tuple[float, ...]  # ascending from 0 [m]
    probability: tuple[tuple[float, ...], ...]  # (along, across)
    period_s: float = 1.0  # the period the probabilities were counted over [s]


@dataclass(frozen=True)
class InfotaxisConfig:
    """infotaxis: each agent moves where it expects to learn most about where the source is, on a posterior
    over a grid fed by its own hits and misses and, pooled, its graph neighbours' (core.infotaxis;
    docs/beyond.md, section 8)."""

    speed: float = 1.0  # the wanted speed of a leg [m/s]
    decision_s: float = 1.0  # one observation and one leg [s]
    velocity_gain: float = 2.0  # k_v [1/s]
    threshold: float = 0.0  # a reading above this is a detection
    grid_centre: tuple[float, float] = (0.0, 0.0)  # the search area: a square around this point [m] ...
    grid_radius_m: float = 40.0  # ... of this half-width
    cell_m: float = 1.0  # its cells' spacing [m]
    diffusivity: float = 1.0  # D [m^2/s]
    lifetime_s: float = 20.0  # tau [s]
    hit_rate: float = 3.0  # R [1/s]
    sensor_radius_m: float = 0.5  # |r - r0| floor [m]
    wind_time_s: float = 20.0  # the anemometer's averaging time [s]
    settle_mass: float = 0.5
    settle_radius_m: float = 2.0
    # settled, a searcher keeps choosing legs by their cost among those that end this close to the mode [m]; with
    # none there, or 0, it flies to the mode and holds (core.infotaxis.choose_legs)
    probe_radius_m: float = 0.0
    upwind_prior: bool = True  # the prior: uniform over the cells upwind of the agent at its first reading
    pool_neighbours: bool = True  # pool the graph neighbours' hits and misses (False: each agent alone)
    space_aware: bool = False  # choose legs by space-aware infotaxis' cost (Loisy & Eloy 2022), not the entropy
    # more hit models the posterior weighs beside (diffusivity, lifetime_s, hit_rate), each a priori as likely:
    # the hits and misses tell which fits the plume (Bayesian model averaging; core.infotaxis)
    alternative_models: tuple[HitModel | HitTable, ...] = ()


@dataclass(frozen=True)
class SurgeCastConfig:
    """surge_cast: each agent surges upwind on a detection and casts crosswind in growing legs when it has lost
    the plume, alone (core.surge_cast; docs/beyond.md, section 7)."""

    speed: float = 1.0  # the wanted speed, surging and casting [m/s]
    surge_time_s: float = 1.0  # it surges on this long after its last detection [s]
    first_leg_s: float = 2.0  # the first cast leg [s]
    leg_growth: float = 1.5  # each next leg is this many times longer
    velocity_gain: float = 2.0  # k_v [1/s]
    threshold: float = 0.0  # a reading above this is a detection
    stepwise: bool = False  # the classic stepwise form instead (core.stepwise_surge_cast): stop, measure, move
    measure_s: float = 2.0  # stepwise: how long it stands and measures [s]
    step_m: float = 1.0  # stepwise: a surge's length, the first cast leg's (the second's is twice it) [m]
    window_s: float = 4.0  # stepwise: the readings that tell a lost plume or a found one [s]
