"""The gas sections of a scenario file: ``field.filaments`` (a turbulent filament plume), ``sensors`` (a MOX
response, an anemometer) and the plume searches ``plume_search`` and ``infotaxis`` -> gas_schema, every error
naming its key (docs/scenarios.md)."""

from __future__ import annotations

import math

from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario.gas_schema import (
    MAX_FILAMENTS,
    MAX_WIND_SAMPLES,
    Filaments,
    HitModel,
    HitTable,
    InfotaxisConfig,
    MoxSensor,
    PlumeSearchConfig,
    Sensors,
    SurgeCastConfig,
    Wind,
)
from swarm_agent.core.scenario.schema import MAX_SEED, MIN_SIGMA_M
from swarm_agent.core.scenario.sections import Section, read_number, read_vector, short

MAX_SOURCES = 10
MAX_INFOTAXIS_CELLS = 40_000  # an agent's posterior: each decision weighs it five times


def read_wind(sec: Section) -> Wind:
    if sec.has("series"):
        for key in ("speed", "direction_deg", "meander_deg", "meander_time_s"):
            if sec.has(key):
                raise ScenarioError(f"{sec.where(key)}: give either 'series' or a mean wind ({key} ...), not both")
        rows = sec.items("series")
        if not 1 <= len(rows) <= MAX_WIND_SAMPLES:
            raise ScenarioError(
                f"{sec.where('series')}: {len(rows)} samples; give 1..{MAX_WIND_SAMPLES} of [time_s, speed, direction_deg]"
            )
        series: list[tuple[float, float, float]] = []
        for k, row in enumerate(rows):
            where = f"{sec.where('series')}[{k}]"
            if not isinstance(row, list) or len(row) != 3:
                raise ScenarioError(f"{where}: {short(row)}: give [time_s, speed, direction_deg]")
            t, speed, heading = (read_number(v, f"{where}[{j}]") for j, v in enumerate(row))
            if speed < 0:
                raise ScenarioError(f"{where}[1]: {speed}: a wind speed is not negative")
            if series and t <= series[-1][0]:
                raise ScenarioError(f"{where}[0]: {t}: the times must increase from one sample to the next")
            series.append((t, speed, heading))
        sec.finish()
        return Wind(series[0][1], series[0][2], series=tuple(series))
    wind = Wind(
        speed=sec.number("speed", positive=True),
        direction_deg=sec.number("direction_deg"),
        meander_deg=sec.number("meander_deg", 0.0, minimum=0.0),
        meander_time_s=sec.number("meander_time_s", 10.0, positive=True),
    )
    sec.finish()
    return wind


def read_filaments(sec: Section) -> Filaments:
    sources = sec.items("sources")
    if not 1 <= len(sources) <= MAX_SOURCES:
        raise ScenarioError(f"{sec.where('sources')}: {len(sources)} sources; give 1..{MAX_SOURCES} points [x, y]")
    rate, lifetime = sec.number("release_rate", positive=True), sec.number("lifetime_s", positive=True)
    alive = math.ceil(rate * lifetime) * len(sources)
    if alive > MAX_FILAMENTS:
        raise ScenarioError(
            f"{sec.path}: {alive} filaments alive at once (release_rate x lifetime_s x sources); at most {MAX_FILAMENTS}: "
            "release fewer or drop them sooner"
        )
    radius = sec.number("initial_radius", positive=True)
    if radius < MIN_SIGMA_M:
        raise ScenarioError(f"{sec.where('initial_radius')}: {radius} m; at least {MIN_SIGMA_M} m")
    filaments = Filaments(
        sources=tuple(read_vector(p, f"{sec.where('sources')}[{k}]") for k, p in enumerate(sources)),  # type: ignore[misc]
        wind=read_wind(sec.section("wind")),
        release_rate=rate,
        filament_amount=sec.number("filament_amount", positive=True),
        initial_radius=radius,
        growth_rate=sec.number("growth_rate", minimum=0.0),
        turbulence=sec.number("turbulence", minimum=0.0),
        lifetime_s=lifetime,
        seed=sec.integer("seed", 0, minimum=0, maximum=MAX_SEED),
    )
    sec.finish()
    return filaments


def read_sensors(sec: Section) -> Sensors:
    mox = None
    if sec.has("mox"):
        m = sec.section("mox")
        mox = MoxSensor(
            rise_time_s=m.number("rise_time_s", positive=True),
            decay_time_s=m.number("decay_time_s", positive=True),
            saturation=m.number("saturation", positive=True),
            threshold=m.number("threshold", 0.0, minimum=0.0),
        )
        if mox.threshold >= mox.saturation:
            raise ScenarioError(
                f"{m.where('threshold')}: {mox.threshold}: set it below saturation ({mox.saturation}) or it never detects"
            )
        m.finish()
    anemometer = None
    if sec.has("anemometer"):
        a = sec.section("anemometer")
        anemometer = a.number("noise_std", 0.0, minimum=0.0)
        a.finish()
    sec.finish()
    return Sensors(mox, anemometer)


def read_plume_search(sec: Section) -> PlumeSearchConfig:
    """plume_search: the swarm's search of a gas plume's source (core.plume_search)."""
    d = PlumeSearchConfig()
    config = PlumeSearchConfig(
        surge_time_s=sec.number("surge_time_s", d.surge_time_s, positive=True),
        wind_average_s=sec.number("wind_average_s", d.wind_average_s, positive=True),
        rise=sec.number("rise", d.rise, positive=True),
        rise_window_s=sec.number("rise_window_s", d.rise_window_s, positive=True),
        wait_s=sec.number("wait_s", d.wait_s, minimum=0.0),
        first_leg_s=sec.number("first_leg_s", d.first_leg_s, positive=True),
        leg_growth=sec.number("leg_growth", d.leg_growth, minimum=1.0),
        arrive_m=sec.number("arrive_m", d.arrive_m, positive=True),
        speed_factor=sec.number("speed_factor", d.speed_factor, positive=True),
    )
    sec.finish()
    return config


def read_infotaxis(sec: Section) -> InfotaxisConfig:
    """infotaxis: each agent's search by infotaxis, pooling its neighbours' hits (core.infotaxis)."""
    d = InfotaxisConfig()
    centre = read_vector(sec.raw("grid_centre"), sec.where("grid_centre"))
    config = InfotaxisConfig(
        speed=sec.number("speed", d.speed, positive=True),
        decision_s=sec.number("decision_s", d.decision_s, positive=True),
        velocity_gain=sec.number("velocity_gain", d.velocity_gain, positive=True),
        threshold=sec.number("threshold", d.threshold, minimum=0.0),
        grid_centre=(centre[0], centre[1]),
        grid_radius_m=sec.number("grid_radius_m", d.grid_radius_m, positive=True),
        cell_m=sec.number("cell_m", d.cell_m, positive=True),
        diffusivity=sec.number("diffusivity", d.diffusivity, positive=True),
        lifetime_s=sec.number("lifetime_s", d.lifetime_s, positive=True),
        hit_rate=sec.number("hit_rate", d.hit_rate, positive=True),
        sensor_radius_m=sec.number("sensor_radius_m", d.sensor_radius_m, positive=True),
        wind_time_s=sec.number("wind_time_s", d.wind_time_s, positive=True),
        settle_mass=sec.number("settle_mass", d.settle_mass, positive=True),
        settle_radius_m=sec.number("settle_radius_m", d.settle_radius_m, positive=True),
        probe_radius_m=sec.number("probe_radius_m", d.probe_radius_m, minimum=0.0),
        upwind_prior=sec.flag("upwind_prior", d.upwind_prior),
        pool_neighbours=sec.flag("pool_neighbours", d.pool_neighbours),
        space_aware=sec.flag("space_aware", d.space_aware),
        alternative_models=read_hit_models(sec, "alternative_models"),
    )
    sec.finish()
    cells = (2.0 * config.grid_radius_m / config.cell_m + 1.0) ** 2
    hypotheses = cells * (1 + len(config.alternative_models))
    if hypotheses > MAX_INFOTAXIS_CELLS:
        raise ScenarioError(
            f"{sec.where('cell_m')}: a grid of half-width {config.grid_radius_m} m at {config.cell_m} m has {cells:.0f} "
            f"cells, {hypotheses:.0f} with {len(config.alternative_models)} alternative_models; at most "
            f"{MAX_INFOTAXIS_CELLS}: use larger cells, a smaller grid_radius_m or fewer models"
        )
    if config.settle_mass > 1.0:
        raise ScenarioError(f"{sec.where('settle_mass')}: {config.settle_mass} is a share of the posterior: at most 1")
    return config


def read_hit_models(sec: Section, key: str) -> tuple[HitModel | HitTable, ...]:
    """A list of hit models, each a mapping of diffusivity, lifetime_s and hit_rate (all required), or a measured
    table: along_m, across_m, probability (and period_s)."""
    models: list[HitModel | HitTable] = []
    for k, item in enumerate(sec.items(key, [])):
        m = Section(item, f"{sec.where(key)}[{k}]")
        if m.has("probability"):
            models.append(read_hit_table(m))
        else:
            models.append(HitModel(*(m.number(name, positive=True) for name in ("diffusivity", "lifetime_s", "hit_rate"))))
        m.finish()
    return tuple(models)


def read_hit_table(m: Section) -> HitTable:
    """A measured hit table: offsets ascending (across from 0), one probability in [0, 1] per (along, across)."""
    along, across = (read_axis(m, name) for name in ("along_m", "across_m"))
    if across[0] < 0.0:
        where = m.where("across_m")
        raise ScenarioError(f"{where}: starts at {across[0]}; the offsets across the wind count from 0 (either side alike)")
    rows = m.items("probability")
    if len(rows) != len(along):
        raise ScenarioError(f"{m.where('probability')}: {len(rows)} rows; one per along_m offset ({len(along)})")
    probability = []
    for i, row in enumerate(rows):
        where = f"{m.where('probability')}[{i}]"
        if not isinstance(row, list) or len(row) != len(across):
            raise ScenarioError(f"{where}: expected {len(across)} probabilities, one per across_m offset, got {short(row)}")
        values = tuple(read_number(v, f"{where}[{j}]", minimum=0.0) for j, v in enumerate(row))
        if max(values) > 1.0:
            raise ScenarioError(f"{where}: {max(values)} is a probability: at most 1")
        probability.append(values)
    return HitTable(along, across, tuple(probability), m.number("period_s", HitTable.period_s, positive=True))


def read_axis(m: Section, key: str) -> tuple[float, ...]:
    """A table's offsets: at least two, strictly ascending."""
    values = m.items(key)
    axis = tuple(read_number(v, f"{m.where(key)}[{k}]") for k, v in enumerate(values))
    if len(axis) < 2 or any(b <= a for a, b in zip(axis, axis[1:], strict=False)):
        raise ScenarioError(f"{m.where(key)}: {short(values)}: at least two offsets, strictly ascending")
    return axis


def read_surge_cast(sec: Section) -> SurgeCastConfig:
    """surge_cast: each agent's surge-cast search on its own (core.surge_cast)."""
    d = SurgeCastConfig()
    config = SurgeCastConfig(
        speed=sec.number("speed", d.speed, positive=True),
        surge_time_s=sec.number("surge_time_s", d.surge_time_s, positive=True),
        first_leg_s=sec.number("first_leg_s", d.first_leg_s, positive=True),
        leg_growth=sec.number("leg_growth", d.leg_growth, minimum=1.0),
        velocity_gain=sec.number("velocity_gain", d.velocity_gain, positive=True),
        threshold=sec.number("threshold", d.threshold, minimum=0.0),
        stepwise=sec.flag("stepwise", d.stepwise),
        measure_s=sec.number("measure_s", d.measure_s, positive=True),
        step_m=sec.number("step_m", d.step_m, positive=True),
        window_s=sec.number("window_s", d.window_s, positive=True),
    )
    sec.finish()
    return config
