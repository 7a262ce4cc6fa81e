"""Scenario and mission files -> validated dataclasses (schema.py), every error naming its key.

A scenario file holds a mission and a world (schema.py); a mission file is
the mission sections alone (no ``field``), what a robot's agent reads.
Both are read strictly: unknown keys are errors. Cross-field checks are
checks.py's.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from swarm_agent.core import consensus
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.gradient import FALLBACKS, METHODS
from swarm_agent.core.models import REGISTRY, Model
from swarm_agent.core.scenario import checks, generators
from swarm_agent.core.scenario.field_terms import noise_term_count, plume_puff_count
from swarm_agent.core.scenario.presets import FIELD_PRESETS, GRAPH_PRESETS
from swarm_agent.core.scenario.reading import (
    REQUIRED,
    Section,
    per_agent_values,
    per_agent_variances,
    read_number,
    read_points,
    read_vector,
    short,
)
from swarm_agent.core.scenario.schema import (
    COMMAND_TIMEOUT_PERIODS,
    DEFAULT_NAMESPACE,
    FIELD_DIMENSION,
    LAWS,
    MAX_AGENTS,
    MAX_DESCRIPTION_CHARS,
    MAX_FIELD_TERMS,
    MAX_SEED,
    MIN_SIGMA_M,
    MODE_KINDS,
    ControllerConfig,
    Disturbance,
    EstimatorConfig,
    FieldConfig,
    FilterConfig,
    FormationScaleConfig,
    GaussianComponent,
    Mission,
    ModeConfig,
    NoiseConfig,
    Obstacle,
    Phase,
    Plume,
    RobotNames,
    Scenario,
    SpatialNoise,
    UniformSignal,
    World,
)
from swarm_agent.core.scenario.yaml_file import read_scenario_data


def _read_signal(sec: Section) -> UniformSignal:
    terms = []
    for k, item in enumerate(sec.items("terms", [])):
        t = Section(item, f"{sec.path}.terms[{k}]")
        terms.append((t.number("amplitude"), t.number("frequency", minimum=0.0), t.number("phase", 0.0)))
        t.finish()
    signal = UniformSignal(sec.number("offset", 0.0), tuple(terms))
    sec.finish()
    return signal


def _read_spatial_noise(sec: Section) -> SpatialNoise:
    length = sec.number("correlation_length", positive=True)
    if length < MIN_SIGMA_M:
        raise ScenarioError(f"{sec.where('correlation_length')}: {length} m; at least {MIN_SIGMA_M} m")
    extent = sec.items("extent")
    if len(extent) != 2:
        raise ScenarioError(f"{sec.where('extent')}: {short(extent)}: give two corners [[x_min, y_min], [x_max, y_max]]")
    corners = tuple(read_vector(v, f"{sec.where('extent')}[{k}]", FIELD_DIMENSION) for k, v in enumerate(extent))
    (x0, y0), (x1, y1) = corners
    if not (x1 > x0 and y1 > y0):
        raise ScenarioError(
            f"{sec.where('extent')}: {[list(c) for c in corners]}: give [[x_min, y_min], [x_max, y_max]] with max > min"
        )
    terms = noise_term_count(corners, length)  # type: ignore[arg-type]
    if terms > MAX_FIELD_TERMS:
        raise ScenarioError(
            f"{sec.path}: {terms} bumps of {length} m over the extent; at most {MAX_FIELD_TERMS}: "
            "make correlation_length longer or the extent smaller"
        )
    noise = SpatialNoise(
        amplitude=sec.number("amplitude", minimum=0.0),
        correlation_length=length,
        extent=corners,  # type: ignore[arg-type]
        seed=sec.integer("seed", 0, minimum=0, maximum=MAX_SEED),
    )
    sec.finish()
    return noise


def _read_plume(sec: Section) -> Plume:
    width, length = sec.number("source_width", positive=True), sec.number("length", positive=True)
    if width < MIN_SIGMA_M:
        raise ScenarioError(f"{sec.where('source_width')}: {width} m; at least {MIN_SIGMA_M} m")
    wind = read_vector(sec.raw("wind"), sec.where("wind"))
    if wind[0] == 0.0 and wind[1] == 0.0:
        raise ScenarioError(f"{sec.where('wind')}: {list(wind)}: a plume needs wind; for still air use a component")
    if plume_puff_count(width, length) > MAX_FIELD_TERMS:
        raise ScenarioError(
            f"{sec.path}: {plume_puff_count(width, length)} puffs (one per half source_width over length); "
            f"at most {MAX_FIELD_TERMS}: make source_width larger or length shorter"
        )
    plume = Plume(
        source=read_vector(sec.raw("source"), sec.where("source")),  # type: ignore[arg-type]
        wind=wind,  # type: ignore[arg-type]
        diffusivity=sec.number("diffusivity", minimum=0.0),
        source_width=width,
        length=length,
        peak=sec.number("peak", positive=True),
    )
    sec.finish()
    return plume


def _read_field(sec: Section) -> FieldConfig:
    if sec.has("preset") and sec.has("components"):
        raise ScenarioError(f"{sec.path}: give one of 'preset' ({', '.join(FIELD_PRESETS)}) or 'components', not both")
    signal = _read_signal(sec.section("uniform_signal")) if sec.has("uniform_signal") else None
    plume = _read_plume(sec.section("plume")) if sec.has("plume") else None
    if not (sec.has("preset") or sec.has("components") or signal or plume):
        raise ScenarioError(
            f"{sec.path}: give 'preset' ({', '.join(FIELD_PRESETS)}), 'components' (Gaussians), 'plume' or 'uniform_signal'"
        )
    spatial_noise = _read_spatial_noise(sec.section("spatial_noise")) if sec.has("spatial_noise") else None
    components: list[GaussianComponent] = []
    if sec.has("preset"):
        for amp, centre, sig in FIELD_PRESETS[sec.choice("preset", tuple(FIELD_PRESETS))]:
            components.append(GaussianComponent(amp, centre, sig))
    for k, item in enumerate(sec.items("extra_components", []) + (sec.items("components", []) if sec.has("components") else [])):
        where = f"{sec.path}.components[{k}]" if sec.has("components") else f"{sec.path}.extra_components[{k}]"
        c = Section(item, where)
        sigma = read_vector(c.raw("sigma"), c.where("sigma"))
        if min(sigma) < MIN_SIGMA_M:
            raise ScenarioError(f"{c.where('sigma')}: {list(sigma)}: each width must be at least {MIN_SIGMA_M} m")
        components.append(
            GaussianComponent(
                amplitude=c.number("amplitude", positive=True),
                center=read_vector(c.raw("center"), c.where("center")),  # type: ignore[arg-type]
                sigma=sigma,  # type: ignore[arg-type]
                rotation_deg=c.number("rotation_deg", 0.0),
            )
        )
        c.finish()
    velocity = read_vector(sec.raw("source_velocity", [0.0, 0.0]), sec.where("source_velocity"))
    spread = sec.number("spread_rate", 0.0)
    sec.finish()
    return FieldConfig(tuple(components), velocity, spread, signal, spatial_noise, plume)  # type: ignore[arg-type]


def _read_mode(sec: Section, ctrl: ControllerConfig) -> ModeConfig:
    kind = sec.choice("kind", MODE_KINDS)
    clockwise = sec.flag("clockwise", False)
    if kind == "combined":
        phases = []
        for k, item in enumerate(sec.items("phases")):
            p = Section(item, f"{sec.path}.phases[{k}]")
            law = p.choice("law", LAWS)
            phases.append(
                Phase(
                    start_s=p.number("start_s", minimum=0.0),
                    law=law,
                    psi_ref=p.number("psi_ref") if law == "level_curve" else None,
                    k_t=p.number("k_t", ctrl.k_t, positive=True),
                    gamma=p.number("gamma", ctrl.gamma, positive=True),
                )
            )
            p.finish()
        if not phases or phases[0].start_s != 0.0:
            raise ScenarioError(f"{sec.where('phases')}: the first phase must have start_s: 0")
        if any(b.start_s <= a.start_s for a, b in zip(phases, phases[1:], strict=False)):
            raise ScenarioError(f"{sec.where('phases')}: start_s must increase from phase to phase")
    elif kind == "prescribed":
        velocity = read_vector(sec.raw("velocity", [0.0, 0.0]), sec.where("velocity"))
        sec.finish()
        return ModeConfig(kind, (Phase(0.0, kind, None, 0.0, 1.0),), clockwise, velocity)  # type: ignore[arg-type]
    else:
        psi_ref = sec.number("psi_ref") if kind == "level_curve" else None
        phases = [Phase(0.0, kind, psi_ref, ctrl.k_t, ctrl.gamma)]
    sec.finish()
    return ModeConfig(kind, tuple(phases), clockwise)


def _agent_count(top: Section) -> tuple[int, str]:
    """How many agents, and the key that says so: agents.initial_positions (scenario), formation.offsets
    (mission), or formation.offsets.count (a generated formation)."""
    agents = top.data.get("agents")
    formation = top.data.get("formation")
    offsets = formation.get("offsets") if isinstance(formation, dict) else None
    if isinstance(agents, dict) and isinstance(agents.get("initial_positions"), list):
        n, counted_by = len(agents["initial_positions"]), "agents.initial_positions"
    elif isinstance(offsets, dict):
        count = offsets.get("count")
        if isinstance(count, bool) or not isinstance(count, int):
            raise ScenarioError(f"formation.offsets.count: {short(count)} is not a whole number of agents (required)")
        n, counted_by = count, "formation.offsets.count"
    else:
        n, counted_by = (len(offsets), "formation.offsets") if isinstance(offsets, list) else (0, "formation.offsets")
    if n < FIELD_DIMENSION + 1:
        raise ScenarioError(f"{counted_by}: {n} agent(s); a {FIELD_DIMENSION}-D gradient needs at least {FIELD_DIMENSION + 1}")
    if n > MAX_AGENTS:
        raise ScenarioError(f"{counted_by}: {n} agents; at most {MAX_AGENTS} (the checks on load use dense N x N matrices)")
    return n, counted_by


def _read_offsets(fo: Section, n: int, dimension: int, counted_by: str) -> tuple[tuple[float, ...], ...]:
    """formation.offsets: one point per agent, or ``{generator, count, spacing}`` (generators.FORMATIONS)."""
    if not isinstance(fo.raw("offsets"), dict):
        return read_points(fo.items("offsets"), fo.where("offsets"), n, dimension, counted_by)
    ge = fo.section("offsets")
    kind = ge.choice("generator", generators.FORMATIONS)
    count = ge.integer("count", minimum=FIELD_DIMENSION + 1, maximum=MAX_AGENTS)
    if count != n:
        raise ScenarioError(f"formation.offsets.count: {count}, but {counted_by} has {n} agents")
    planar = generators.formation(kind, count, ge.number("spacing", positive=True))
    ge.finish()
    points = np.hstack([planar, np.zeros((n, dimension - FIELD_DIMENSION))])
    return tuple(tuple(float(v) for v in row) for row in points)


def _read_generated_edges(gr: Section, offsets: tuple[tuple[float, ...], ...]) -> tuple[tuple[int, int], ...]:
    """graph: {generator: knn (k) | delaunay | ring | radius (radius)}, on the formation offsets (in the plane)."""
    kind = gr.choice("generator", generators.GRAPHS)
    points = np.array(offsets)[:, :FIELD_DIMENSION]
    n = len(points)
    if kind == "knn":
        edges = generators.knn_edges(points, gr.integer("k", minimum=FIELD_DIMENSION, maximum=n - 1))
    elif kind == "delaunay":
        try:
            edges = generators.delaunay_edges(points)
        except ValueError as exc:  # scipy's QhullError: collinear or coincident offsets
            raise ScenarioError(f"graph.generator: delaunay needs offsets that span the plane ({exc})") from None
    elif kind == "ring":
        edges = generators.ring_edges(n)
    else:
        edges = generators.radius_edges(points, gr.number("radius", positive=True))
    return tuple(edges)


def _read_edges(gr: Section, offsets: tuple[tuple[float, ...], ...]) -> tuple[tuple[int, int], ...]:
    n = len(offsets)
    if [gr.has("preset"), gr.has("edges"), gr.has("generator")].count(True) != 1:
        raise ScenarioError(
            f"graph: give exactly one of 'preset' ({', '.join(GRAPH_PRESETS)}), 'edges' or 'generator' "
            f"({', '.join(generators.GRAPHS)})"
        )
    if gr.has("generator"):
        return _read_generated_edges(gr, offsets)
    if gr.has("preset"):
        preset = gr.choice("preset", tuple(GRAPH_PRESETS))
        edges = GRAPH_PRESETS[preset]
        if max(max(e) for e in edges) != n:
            raise ScenarioError(f"graph.preset: {preset} is a graph of 7 agents, but {n} agents are given")
        return edges
    edge_list: list[tuple[int, int]] = []
    for k, e in enumerate(gr.items("edges")):
        where = f"graph.edges[{k}]"
        if not isinstance(e, list) or len(e) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in e):
            raise ScenarioError(f"{where}: expected a pair of agent ids like [1, 2], got {e!r}")
        for v in e:
            if not 1 <= v <= n:
                raise ScenarioError(f"{where}: agent {v} does not exist (agents are 1..{n})")
        if e[0] == e[1]:
            raise ScenarioError(f"{where}: an edge from agent {e[0]} to itself is not allowed")
        if (e[0], e[1]) in edge_list or (e[1], e[0]) in edge_list:
            raise ScenarioError(f"{where}: duplicate edge {e} (edges are undirected: list each pair once)")
        edge_list.append((e[0], e[1]))
    return tuple(edge_list)


def _read_controller(top: Section, model: Model) -> ControllerConfig:
    prescribed = isinstance(top.data.get("mode"), dict) and top.data["mode"].get("kind") == "prescribed"
    co = top.section("controller", {"k_f": 1.0, "k_t": 0.0} if prescribed else REQUIRED)
    for key in model.unused_gains:
        if co.has(key):
            raise ScenarioError(f"controller.{key}: not used by {model.name} agents ({model.thesis}); remove it")
    for key in ("hold_position",):
        if co.has(key) and key not in model.model_only_gains:
            raise ScenarioError(f"controller.{key}: not used by {model.name} agents ({model.thesis}); remove it")
    controller = ControllerConfig(
        k_f=co.number("k_f", 1.0 if "k_f" in model.unused_gains else REQUIRED, positive=True),
        k_t=co.number("k_t", minimum=0.0),
        gamma=co.number("gamma", 1.0, positive=True),
        theta=co.number("theta", 0.0, minimum=0.0),
        k_psi=co.number("k_psi", 0.0, minimum=0.0),
        k_phi=co.number("k_phi", 0.0, minimum=0.0),
        k_a=co.number("k_a", 0.0, minimum=0.0),
        k_o=co.number("k_o", 0.0, minimum=0.0),
        avoidance_radius=co.number("avoidance_radius", 1.0, positive=True),
        detection_radius=co.number("detection_radius", 3.0, positive=True),
        avoidance_cap=co.number("avoidance_cap", 20.0, positive=True),
        hold_position=read_vector(co.raw("hold_position", [0.0, 0.0, 0.0]), co.where("hold_position"), 3),  # type: ignore[arg-type]
    )
    co.finish()
    return controller


ROS_NAMESPACE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")  # absolute, tokens of letters, digits, _; no digit first


def _read_formation_scale(sec: Section) -> FormationScaleConfig:
    d = FormationScaleConfig()
    scale = FormationScaleConfig(
        enabled=sec.flag("enabled", True),
        max_scale=sec.number("max_scale", d.max_scale, minimum=1.0),
        stall_speed=sec.number("stall_speed", d.stall_speed, positive=True),
        velocity_window_s=sec.number("velocity_window_s", d.velocity_window_s, positive=True),
        expand_time_s=sec.number("expand_time_s", d.expand_time_s, positive=True),
        hold_time_s=sec.number("hold_time_s", d.hold_time_s, minimum=0.0),
        contract_time_s=sec.number("contract_time_s", d.contract_time_s, positive=True),
        rearm_distance=sec.number("rearm_distance", d.rearm_distance, minimum=0.0),
        agreement_gain=sec.number("agreement_gain", d.agreement_gain, minimum=0.0),
    )
    sec.finish()
    return scale


def _read_robots(top: Section, n: int, model: Model) -> RobotNames:
    """``robots``: ``namespace`` (a pattern with {id}, or a list of one namespace per agent) and
    ``unstamped_commands`` (plain Twist on cmd_vel, for the models commanded in velocity)."""
    ro = top.section("robots", {})
    where = ro.where("namespace")
    given = ro.raw("namespace", DEFAULT_NAMESPACE)
    if isinstance(given, str):
        if "{id}" not in given:
            raise ScenarioError(f"{where}: {short(given)} names every robot the same; put {{id}} where the agent id goes")
        names = [given.replace("{id}", str(i)) for i in range(1, n + 1)]
    elif isinstance(given, list) and all(isinstance(v, str) for v in given):
        if len(given) != n:
            raise ScenarioError(f"{where}: {len(given)} namespaces for {n} agents; give one per agent, or a pattern with {{id}}")
        names = list(given)
    else:
        raise ScenarioError(f"{where}: {short(given)} is neither a pattern like '/tb3_{{id}}' nor a list of namespaces")
    for i, name in enumerate(names, start=1):
        if not ROS_NAMESPACE.fullmatch(name):
            raise ScenarioError(
                f"{where}: {short(name)} (agent {i}) is not an absolute ROS namespace: '/' then tokens of letters, "
                "digits and '_' (no digit first), e.g. /tb3_1 or /lab/robot_1"
            )
    twins = sorted({name for name in names if names.count(name) > 1})
    if twins:
        raise ScenarioError(f"{where}: {twins[0]} is given to more than one agent; each robot needs its own namespace")
    unstamped = ro.flag("unstamped_commands", False)
    if unstamped and model.has_velocity_state:
        raise ScenarioError(
            f"robots.unstamped_commands: {model.name} agents are not commanded in velocity; plain Twist commands are for "
            "single_integrator and unicycle agents (remove it)"
        )
    ro.finish()
    return RobotNames(tuple(names), unstamped)


def _read_mission(top: Section, ag: Section, n: int, counted_by: str, source: str) -> Mission:
    model = REGISTRY[ag.choice("model", tuple(REGISTRY))]
    fo = top.section("formation")
    offsets = _read_offsets(fo, n, model.position_dimension, counted_by)
    free_spacing = None
    if fo.choice("shape", ("fixed", "free"), "fixed") == "free":
        free_spacing = fo.number("spacing", positive=True)
    elif fo.has("spacing"):
        raise ScenarioError("formation.spacing: only a free formation (formation.shape: free) has a spacing; remove it")
    fo.finish()
    gr = top.section("graph")
    edges = _read_edges(gr, offsets)
    gr.finish()

    fi = top.section("filters", {"enabled": False})
    given = isinstance(fi.data.get("initial_state"), list)
    filters = FilterConfig(
        enabled=fi.flag("enabled"),
        kind=fi.choice("kind", consensus.KINDS, "modified"),
        beta_concentration=fi.number("beta_concentration", 1.0, positive=True),
        beta_position=fi.number("beta_position", 1.2, positive=True),
        initial_state="given" if given else fi.choice("initial_state", ("zero", "first_measurement"), "zero"),
        initial_concentration=per_agent_values(fi, "initial_state", n) if given else None,
    )
    fi.finish()

    es = top.section("estimator", {})
    estimator = EstimatorConfig(
        method=es.choice("method", METHODS, "unweighted"),
        fallback=es.choice("fallback", FALLBACKS, "average"),
        normalise=es.flag("normalise", True),
    )
    es.finish()

    controller = _read_controller(top, model)
    mode = _read_mode(top.section("mode", {"kind": "source_seeking"}), controller)
    obstacles = []
    for k, item in enumerate(top.items("obstacles", [])):
        o = Section(item, f"obstacles[{k}]")
        obstacles.append(Obstacle(read_vector(o.raw("center"), o.where("center")), o.number("radius", minimum=0.0)))  # type: ignore[arg-type]
        o.finish()
    period = top.number("control_period_s", positive=True)
    return Mission(
        name=top.text("name"),
        description=top.text("description", "", max_chars=MAX_DESCRIPTION_CHARS, one_line=False),
        model=model,
        offsets=offsets,
        edges=edges,
        filters=filters,
        estimator=estimator,
        controller=controller,
        mode=mode,
        obstacles=tuple(obstacles),
        control_period_s=period,
        command_timeout_s=top.number("command_timeout_s", COMMAND_TIMEOUT_PERIODS * period, positive=True),
        robots=_read_robots(top, n, model),
        free_spacing=free_spacing,
        formation_scale=_read_formation_scale(top.section("formation_scale"))
        if top.has("formation_scale")
        else FormationScaleConfig(),
        source=source,
    )


def _read_start_positions(ag: Section, n: int, dimension: int, seed: int) -> tuple[tuple[float, ...], ...]:
    """agents.initial_positions: one point per agent, or ``{generator: cluster, center, spread}`` (seeded)."""
    if not isinstance(ag.raw("initial_positions"), dict):
        return read_points(ag.items("initial_positions"), ag.where("initial_positions"), n, dimension)
    ge = ag.section("initial_positions")
    ge.choice("generator", generators.START_POSITIONS)
    center = read_vector(ge.raw("center"), ge.where("center"), dimension)
    planar = generators.cluster(n, center, ge.number("spread", positive=True), seed)
    ge.finish()
    points = np.hstack([planar, np.tile(center[FIELD_DIMENSION:], (n, 1))])
    return tuple(tuple(float(v) for v in row) for row in points)


def _read_world(top: Section, ag: Section, mission: Mission) -> World:
    n, model, dim = mission.n_agents, mission.model, mission.model.position_dimension
    initial_positions = _read_start_positions(ag, n, dim, top.integer("seed", 0, minimum=0, maximum=MAX_SEED))
    initial_velocities = read_points(ag.items("initial_velocities", [[0.0] * dim] * n), ag.where("initial_velocities"), n, dim)
    if ag.has("initial_velocities") and not model.has_velocity_state:
        raise ScenarioError(
            f"agents.initial_velocities: {model.name} agents are commanded in velocity and start at rest; remove it"
        )
    if ag.has("initial_headings_deg") and not model.has_heading:
        raise ScenarioError(f"agents.initial_headings_deg: {model.name} agents have no heading; remove it")
    headings = ag.items("initial_headings_deg", [0.0] * n)
    if len(headings) != n:
        raise ScenarioError(f"agents.initial_headings_deg: {len(headings)} entries for {n} agents")
    field_cfg = _read_field(top.section("field"))
    no = top.section("noise", {})
    noise = NoiseConfig(
        per_agent_variances(no, "position_variance", n),
        per_agent_variances(no, "concentration_variance", n),
        per_agent_variances(no, "velocity_variance", n),
    )
    no.finish()
    disturbances = []
    for k, item in enumerate(top.items("disturbances", [])):
        d = Section(item, f"disturbances[{k}]")
        ids = d.items("agents")
        for v in ids:
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= n:
                raise ScenarioError(f"disturbances[{k}].agents: {v!r} is not an agent id (agents are 1..{n})")
        displacement = read_vector(d.raw("displacement"), d.where("displacement"), dim)
        disturbances.append(Disturbance(d.number("time_s", minimum=0.0), tuple(ids), displacement))  # type: ignore[arg-type]
        d.finish()
    return World(
        initial_positions=initial_positions,
        initial_velocities=initial_velocities,
        initial_headings_deg=tuple(read_number(h, f"agents.initial_headings_deg[{k}]") for k, h in enumerate(headings)),
        field=field_cfg,
        noise=noise,
        disturbances=tuple(disturbances),
        duration_s=top.number("duration_s", positive=True),
        seed=top.integer("seed", 0, minimum=0, maximum=MAX_SEED),
    )


def scenario_from_dict(data: Any, source: str = "<memory>") -> Scenario:
    """Build and validate a Scenario (mission and world) from parsed YAML; raises ScenarioError."""
    top = Section(data, "")
    if not is_scenario_data(data):
        raise ScenarioError(
            "field: missing (required). A scenario is a mission flown in a world (field, agents.initial_positions, "
            "duration_s); this looks like a mission file, which is what agent_node reads (docs/scenarios.md)"
        )
    n, counted_by = _agent_count(top)
    ag = top.section("agents")
    mission = _read_mission(top, ag, n, counted_by, source)
    world = _read_world(top, ag, mission)
    ag.finish()
    top.finish()
    checks.check_mission(mission)
    scenario = Scenario(mission, world, source)
    checks.check_world(scenario)
    return scenario


def mission_from_dict(data: Any, source: str = "<memory>") -> Mission:
    """Build and validate a mission from parsed YAML: the mission sections only (world keys are unknown here)."""
    top = Section(data, "")
    n, counted_by = _agent_count(top)
    ag = top.section("agents")
    mission = _read_mission(top, ag, n, counted_by, source)
    ag.finish()
    top.finish()
    checks.check_mission(mission)
    return mission


def is_scenario_data(data: Any) -> bool:
    """A scenario file has a field; a mission file does not (docs/scenarios.md)."""
    return isinstance(data, dict) and "field" in data


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file; every problem is a ScenarioError."""
    path = Path(path)
    data = read_scenario_data(path)
    try:
        return scenario_from_dict(data, str(path))
    except ScenarioError as exc:
        raise type(exc)(f"{path}: {exc}") from None


def load_mission(path: str | Path) -> Mission:
    """An agent's configuration from a mission file, or from a scenario file (its mission; the world is validated too)."""
    path = Path(path)
    data = read_scenario_data(path)
    try:
        return scenario_from_dict(data, str(path)).mission if is_scenario_data(data) else mission_from_dict(data, str(path))
    except ScenarioError as exc:
        raise type(exc)(f"{path}: {exc}") from None
