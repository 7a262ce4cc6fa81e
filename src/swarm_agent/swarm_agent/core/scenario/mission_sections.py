"""The mission sections of a scenario or mission file (what every agent needs): agents.model, formation, graph,
filters, estimator, controller, mode, obstacles, robots, formation_scale, plume_search -> schema.Mission, every error naming its
key (docs/scenarios.md)."""

from __future__ import annotations

import re

import numpy as np

import swarm_agent.core.scenario.generators as generators
from swarm_agent.core import consensus
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.gradient import FALLBACKS, METHODS
from swarm_agent.core.models import REGISTRY, Model
from swarm_agent.core.scenario.gas_sections import read_infotaxis, read_plume_search, read_surge_cast
from swarm_agent.core.scenario.presets import GRAPH_PRESETS
from swarm_agent.core.scenario.schema import (
    COMMAND_TIMEOUT_PERIODS,
    DEFAULT_NAMESPACE,
    FIELD_DIMENSION,
    LAWS,
    MAX_AGENTS,
    MAX_DESCRIPTION_CHARS,
    MODE_KINDS,
    BasinHoppingConfig,
    ControllerConfig,
    EstimatorConfig,
    FilterConfig,
    FormationScaleConfig,
    Mission,
    ModeConfig,
    Obstacle,
    Phase,
    RobotNames,
)
from swarm_agent.core.scenario.sections import (
    REQUIRED,
    Section,
    per_agent_values,
    read_number,
    read_points,
    read_vector,
    short,
)
from swarm_agent.core.scenario.vehicle_sections import read_vehicle


def read_mode(sec: Section, ctrl: ControllerConfig) -> ModeConfig:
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


def agent_count(top: Section) -> tuple[int, str]:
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


def read_offsets(fo: Section, n: int, dimension: int, counted_by: str) -> tuple[tuple[float, ...], ...]:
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


def read_generated_edges(gr: Section, offsets: tuple[tuple[float, ...], ...]) -> tuple[tuple[int, int], ...]:
    """graph: {generator: knn (k) | delaunay | ring | radius (radius) | complete}, on the formation offsets (in the
    plane)."""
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
    elif kind == "complete":
        edges = generators.complete_edges(n)
    else:
        edges = generators.radius_edges(points, gr.number("radius", positive=True))
    return tuple(edges)


def read_edges(gr: Section, offsets: tuple[tuple[float, ...], ...]) -> tuple[tuple[int, int], ...]:
    n = len(offsets)
    if [gr.has("preset"), gr.has("edges"), gr.has("generator")].count(True) != 1:
        raise ScenarioError(
            f"graph: give exactly one of 'preset' ({', '.join(GRAPH_PRESETS)}), 'edges' or 'generator' "
            f"({', '.join(generators.GRAPHS)})"
        )
    if gr.has("generator"):
        return read_generated_edges(gr, offsets)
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


def read_controller(top: Section, model: Model) -> ControllerConfig:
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


def read_formation_scale(sec: Section) -> FormationScaleConfig:
    d = FormationScaleConfig()
    scale = FormationScaleConfig(
        enabled=sec.flag("enabled", True),
        max_scale=sec.number("max_scale", d.max_scale, minimum=1.0),
        initial_scale=sec.number("initial_scale", d.initial_scale, minimum=1.0),
        stall_speed=sec.number("stall_speed", d.stall_speed, positive=True),
        velocity_window_s=sec.number("velocity_window_s", d.velocity_window_s, positive=True),
        expand_time_s=sec.number("expand_time_s", d.expand_time_s, positive=True),
        hold_time_s=sec.number("hold_time_s", d.hold_time_s, minimum=0.0),
        contract_time_s=sec.number("contract_time_s", d.contract_time_s, positive=True),
        rearm_distance=sec.number("rearm_distance", d.rearm_distance, minimum=0.0),
        agreement_gain=sec.number("agreement_gain", d.agreement_gain, minimum=0.0),
    )
    sec.finish()
    if scale.initial_scale > scale.max_scale:
        raise ScenarioError(
            f"{sec.where('initial_scale')}: {scale.initial_scale:g} is beyond max_scale {scale.max_scale:g}; "
            "start at most at the widest scale (1 to start at the shape's own size)"
        )
    return scale


MAX_LEGS = 12  # basin_hopping.leg_angles_deg: more legs than a mission's minutes could fly


def read_basin_hopping(sec: Section) -> BasinHoppingConfig:
    """basin_hopping: legs away from each maximum, then back to the highest (core.basin_hopping)."""
    d = BasinHoppingConfig()
    angles = sec.items("leg_angles_deg", list(d.leg_angles_deg))
    if len(angles) > MAX_LEGS:
        raise ScenarioError(f"{sec.where('leg_angles_deg')}: {len(angles)} legs; give at most {MAX_LEGS} (or [] for none)")
    hopping = BasinHoppingConfig(
        leg_angles_deg=tuple(read_number(a, f"{sec.where('leg_angles_deg')}[{k}]", limit=360.0) for k, a in enumerate(angles)),
        leg_m=sec.number("leg_m", d.leg_m, positive=True),
        stall_speed=sec.number("stall_speed", d.stall_speed, positive=True),
        velocity_window_s=sec.number("velocity_window_s", d.velocity_window_s, positive=True),
        warm_up_s=sec.number("warm_up_s", d.warm_up_s, minimum=0.0),
        margin=sec.number("margin", d.margin, minimum=0.0),
        arrive_m=sec.number("arrive_m", d.arrive_m, positive=True),
        search_s=sec.number("search_s", positive=True) if sec.has("search_s") else None,
    )
    sec.finish()
    return hopping


def read_robots(top: Section, n: int, model: Model) -> RobotNames:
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


def read_mission(top: Section, ag: Section, n: int, counted_by: str, source: str) -> Mission:
    model = REGISTRY[ag.choice("model", tuple(REGISTRY))]
    fo = top.section("formation")
    offsets = read_offsets(fo, n, model.position_dimension, counted_by)
    free_spacing = None
    if fo.choice("shape", ("fixed", "free"), "fixed") == "free":
        free_spacing = fo.number("spacing", positive=True)
    elif fo.has("spacing"):
        raise ScenarioError("formation.spacing: only a free formation (formation.shape: free) has a spacing; remove it")
    fo.finish()
    gr = top.section("graph")
    edges = read_edges(gr, offsets)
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

    controller = read_controller(top, model)
    mode = read_mode(top.section("mode", {"kind": "source_seeking"}), controller)
    obstacles = []
    for k, item in enumerate(top.items("obstacles", [])):
        o = Section(item, f"obstacles[{k}]")
        obstacles.append(Obstacle(read_vector(o.raw("center"), o.where("center")), o.number("radius", minimum=0.0)))  # type: ignore[arg-type]
        o.finish()
    period = top.number("control_period_s", positive=True)
    vehicle, min_damping = read_vehicle(top, model)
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
        robots=read_robots(top, n, model),
        vehicle=vehicle,
        min_damping=min_damping,
        free_spacing=free_spacing,
        formation_scale=read_formation_scale(top.section("formation_scale"))
        if top.has("formation_scale")
        else FormationScaleConfig(),
        plume_search=read_plume_search(top.section("plume_search")) if top.has("plume_search") else None,
        basin_hopping=read_basin_hopping(top.section("basin_hopping")) if top.has("basin_hopping") else None,
        infotaxis=read_infotaxis(top.section("infotaxis")) if top.has("infotaxis") else None,
        surge_cast=read_surge_cast(top.section("surge_cast")) if top.has("surge_cast") else None,
        source=source,
    )
