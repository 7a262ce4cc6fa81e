"""Scenario files: YAML -> validated, frozen dataclasses.

A scenario describes one run: the agents (model, initial states), formation
offsets, communication graph, field, noise, filters, estimator, controller
gains, mode, obstacles, disturbances, control period, duration and seed.
Every error names the field, the bad value and what is allowed; unknown
keys are errors. See docs/scenarios.md for the schema.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarm_agent.core import consensus, graph, sampled_data
from swarm_agent.core.errors import SampledDataUnstableError, ScenarioError
from swarm_agent.core.gradient import FALLBACKS, METHODS
from swarm_agent.core.models import REGISTRY, Model
from swarm_agent.core.scenario_file import read_scenario_data

FIELD_DIMENSION = 2  # the field and its gradient live in the horizontal plane


# Limits that keep every run bounded and every quantity finite after arithmetic (squares, sums, exp).
MAX_MAGNITUDE = 1e9  # any number in a scenario
MAX_LENGTH_M = 1e6  # any position, offset, centre, displacement or velocity component [m, m/s]
MIN_SIGMA_M = 1e-3  # a field component's width [m]
MAX_STEPS = 1_000_000  # control steps of one run
MAX_AGENT_STEPS = 20_000_000  # agents x steps of one run (1000 agents for 200 s at 100 Hz): bounds memory and bag
MAX_NAME_CHARS = 128
MAX_DESCRIPTION_CHARS = 2000
MAX_SEED = 2**63 - 1

LAWS = ("source_seeking", "level_curve")
# prescribed: single integrators move at a given velocity with a fixed shape (or stand still, a
# sensor network); estimators and filters run on the data but do not steer (thesis Secs. 2.3, 3.3).
MODE_KINDS = ("source_seeking", "level_curve", "combined", "prescribed")

# Field presets of the thesis (READING_NOTES.md): (amplitude, centre, sigma) per Gaussian.
FIELD_PRESETS: dict[str, tuple[tuple[float, tuple[float, float], tuple[float, float]], ...]] = {
    # eq. (1.8), used in Chs. 4, 5 and 7: A0 = 3, source at (40, 80).
    "thesis_eq_1_8": ((3.0, (40.0, 80.0), (30.0, 75.0)), (3.0, (40.0, 80.0), (80.0, 25.0))),
    # Sec. 2.3: one circular Gaussian, A = 10, sigma = 20, source at (60, 60).
    "thesis_ch2": ((10.0, (60.0, 60.0), (20.0, 20.0)),),
    # Sec. 6.5 (centred at r_s, see the erratum): A0 = 0.5, source at (70, 70).
    "thesis_ch6": ((0.5, (70.0, 70.0), (30.0, 75.0)), (0.5, (70.0, 70.0), (80.0, 25.0))),
}
GRAPH_PRESETS = {"thesis_fig_1_4": graph.THESIS_FIG_1_4_EDGES}


@dataclass(frozen=True)
class GaussianComponent:
    """A psi(r) = A exp(-1/2 (r-c)^T R S^-2 R^T (r-c)) term; sigma along the rotated axes [m]."""

    amplitude: float
    center: tuple[float, float]
    sigma: tuple[float, float]
    rotation_deg: float = 0.0


@dataclass(frozen=True)
class UniformSignal:
    """psi = offset + sum_k A_k sin(w_k t + phi_k), the same everywhere (the Sec. 3.3 test signals)."""

    offset: float
    terms: tuple[tuple[float, float, float], ...]  # (amplitude, frequency [rad/s], phase [rad])


@dataclass(frozen=True)
class FieldConfig:
    components: tuple[GaussianComponent, ...]
    source_velocity: tuple[float, float] = (0.0, 0.0)  # every centre moves at this velocity [m/s]
    spread_rate: float = 0.0  # sigmas scale by (1 + spread_rate t): > 0 expands, < 0 contracts [1/s]
    uniform_signal: UniformSignal | None = None  # added everywhere (a static sensor network's signal)


@dataclass(frozen=True)
class NoiseConfig:
    """Per-agent variances of white Gaussian noise, one sample per control period."""

    position_variance: tuple[float, ...]  # [m^2] per axis
    concentration_variance: tuple[float, ...]  # [field unit^2]
    velocity_variance: tuple[float, ...]  # [(m/s)^2] per axis

    @property
    def enabled(self) -> bool:
        return any(v > 0 for v in self.position_variance + self.concentration_variance + self.velocity_variance)


@dataclass(frozen=True)
class FilterConfig:
    enabled: bool
    kind: str  # consensus.KINDS
    beta_concentration: float  # beta_phi of eq. (3.22)
    beta_position: float  # beta_nu of eq. (3.23)
    initial_state: str  # "zero" (thesis), "first_measurement" or "given"
    initial_concentration: tuple[float, ...] | None = None  # "given": phi_i(0) per agent (positions start at 0)


@dataclass(frozen=True)
class EstimatorConfig:
    method: str  # gradient.METHODS
    fallback: str  # gradient.FALLBACKS
    normalise: bool  # use g/||g|| in the control law


@dataclass(frozen=True)
class ControllerConfig:
    k_f: float
    k_t: float
    gamma: float
    theta: float
    k_psi: float
    k_phi: float
    k_a: float
    k_o: float
    avoidance_radius: float  # s of eq. (6.3) [m]
    detection_radius: float  # S of eq. (6.3) [m]
    avoidance_cap: float  # largest push of one object [m/s]
    hold_position: tuple[float, float, float] = (0.0, 0.0, 0.0)  # quadrotors: where the LQR loop regulates to [m]


@dataclass(frozen=True)
class Phase:
    """One stretch of the mission: a control law from ``start_s`` on."""

    start_s: float
    law: str  # LAWS
    psi_ref: float | None
    k_t: float
    gamma: float


@dataclass(frozen=True)
class ModeConfig:
    kind: str  # MODE_KINDS
    phases: tuple[Phase, ...]
    clockwise: bool = False
    velocity: tuple[float, float] | None = None  # prescribed: every agent's velocity command [m/s]

    def phase_at(self, t: float) -> Phase:
        """The phase active at time t [s] (the last one started)."""
        active = self.phases[0]
        for phase in self.phases:
            if phase.start_s <= t + 1e-12:
                active = phase
        return active


@dataclass(frozen=True)
class Obstacle:
    center: tuple[float, float]
    radius: float


@dataclass(frozen=True)
class Disturbance:
    """A step displacement of some agents' true positions at ``time_s``."""

    time_s: float
    agents: tuple[int, ...]  # 1-based
    displacement: tuple[float, float]


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    model: Model  # models.REGISTRY[agents.model]
    initial_positions: tuple[tuple[float, ...], ...]
    initial_velocities: tuple[tuple[float, ...], ...]
    initial_headings_deg: tuple[float, ...]
    offsets: tuple[tuple[float, ...], ...]
    edges: tuple[tuple[int, int], ...]
    field: FieldConfig
    noise: NoiseConfig
    filters: FilterConfig
    estimator: EstimatorConfig
    controller: ControllerConfig
    mode: ModeConfig
    obstacles: tuple[Obstacle, ...]
    disturbances: tuple[Disturbance, ...]
    control_period_s: float
    duration_s: float
    seed: int
    source: str = dataclasses.field(default="<memory>", compare=False)

    @property
    def n_agents(self) -> int:
        return len(self.initial_positions)

    @property
    def steps(self) -> int:
        return int(round(self.duration_s / self.control_period_s))

    def adjacency(self) -> np.ndarray:
        return graph.adjacency(self.n_agents, self.edges)

    def neighbours(self) -> list[list[int]]:
        return graph.neighbour_lists(self.adjacency())


# --------------------------------------------------------------------------
# Reading with precise errors.

_REQUIRED = object()


class _Section:
    """A YAML mapping being read; records which keys were used."""

    def __init__(self, data: Any, path: str):
        if not isinstance(data, dict):
            raise ScenarioError(f"{path or 'scenario'}: expected a mapping of keys, got {_short(data)}")
        self.data, self.path = data, path
        self.used: set[str] = set()

    def where(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def has(self, key: str) -> bool:
        return self.data.get(key) is not None

    def raw(self, key: str, default: Any = _REQUIRED) -> Any:
        self.used.add(key)
        if key not in self.data or self.data[key] is None:
            if default is _REQUIRED:
                raise ScenarioError(f"{self.where(key)}: missing (required)")
            return default
        return self.data[key]

    def number(self, key: str, default: Any = _REQUIRED, minimum: float | None = None, positive: bool = False) -> float:
        value = self.raw(key, default)
        return _number(value, self.where(key), minimum, positive)

    def integer(self, key: str, default: Any = _REQUIRED, minimum: int = 0, maximum: int = MAX_SEED) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{self.where(key)}: {_short(value)} is not an integer")
        if not minimum <= value <= maximum:
            raise ScenarioError(f"{self.where(key)}: {value} is outside {minimum}..{maximum}")
        return value

    def choice(self, key: str, choices: tuple[str, ...], default: Any = _REQUIRED) -> str:
        value = self.raw(key, default)
        if value not in choices:
            raise ScenarioError(f"{self.where(key)}: {_short(value)} is not allowed; choose one of {', '.join(choices)}")
        return value

    def flag(self, key: str, default: Any = _REQUIRED) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise ScenarioError(f"{self.where(key)}: {_short(value)} is not true or false")
        return value

    def text(self, key: str, default: Any = _REQUIRED, max_chars: int = MAX_NAME_CHARS, one_line: bool = True) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise ScenarioError(f"{self.where(key)}: {_short(value)} is not a string")
        if len(value) > max_chars:
            raise ScenarioError(f"{self.where(key)}: {len(value)} characters; at most {max_chars}")
        if one_line and not value.isprintable():
            raise ScenarioError(f"{self.where(key)}: {_short(value)} must be one line of printable characters")
        return value

    def section(self, key: str, default: Any = _REQUIRED) -> _Section:
        return _Section(self.raw(key, default), self.where(key))

    def items(self, key: str, default: Any = _REQUIRED) -> list[Any]:
        value = self.raw(key, default)
        if not isinstance(value, list):
            raise ScenarioError(f"{self.where(key)}: expected a list, got {_short(value)}")
        return value

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used, key=str)
        if unknown:
            known = ", ".join(sorted(self.used)) or "none"
            raise ScenarioError(f"{self.where(str(unknown[0]))}: unknown key (known keys here: {known})")


def _number(value: Any, where: str, minimum: float | None = None, positive: bool = False, limit: float = MAX_MAGNITUDE) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{where}: {_short(value)} is not a finite number")
    if abs(value) > limit:
        raise ScenarioError(f"{where}: {value!r} is beyond the limit of {limit:g} in magnitude")
    if positive and value <= 0:
        raise ScenarioError(f"{where}: {value!r} must be positive")
    if minimum is not None and value < minimum:
        raise ScenarioError(f"{where}: {value!r} must be at least {minimum}")
    return float(value)


def _vector(value: Any, where: str, length: int = FIELD_DIMENSION) -> tuple[float, ...]:
    """A position-like vector: ``length`` numbers of at most MAX_LENGTH_M each."""
    if not isinstance(value, list) or len(value) != length:
        raise ScenarioError(f"{where}: expected a list of {length} numbers, got {_short(value)}")
    return tuple(_number(v, f"{where}[{k}]", limit=MAX_LENGTH_M) for k, v in enumerate(value))


def _short(value: Any, chars: int = 80) -> str:
    """repr(value), cut to ``chars`` so an error stays one readable line."""
    text = repr(value)
    return text if len(text) <= chars else text[: chars - 3] + "..."


def _points(values: list[Any], where: str, count: int, length: int) -> tuple[tuple[float, ...], ...]:
    if len(values) != count:
        raise ScenarioError(
            f"{where}: {len(values)} entries given, but agents.initial_positions has {count} agents (one entry per agent)"
        )
    return tuple(_vector(v, f"{where}[{k}]", length) for k, v in enumerate(values))


def _per_agent(section: _Section, key: str, count: int, default: float = 0.0) -> tuple[float, ...]:
    value = section.raw(key, default)
    where = section.where(key)
    if isinstance(value, list):
        if len(value) != count:
            raise ScenarioError(f"{where}: {len(value)} values given for {count} agents (give one per agent or one number)")
        return tuple(_number(v, f"{where}[{k}]", minimum=0.0) for k, v in enumerate(value))
    return (_number(value, where, minimum=0.0),) * count


def _read_signal(sec: _Section) -> UniformSignal:
    terms = []
    for k, item in enumerate(sec.items("terms", [])):
        t = _Section(item, f"{sec.path}.terms[{k}]")
        terms.append((t.number("amplitude"), t.number("frequency", minimum=0.0), t.number("phase", 0.0)))
        t.finish()
    signal = UniformSignal(sec.number("offset", 0.0), tuple(terms))
    sec.finish()
    return signal


def _per_agent_values(section: _Section, key: str, count: int) -> tuple[float, ...]:
    """A list of one number per agent (any sign)."""
    values = section.items(key)
    if len(values) != count:
        raise ScenarioError(f"{section.where(key)}: {len(values)} values given for {count} agents (give one per agent)")
    return tuple(_number(v, f"{section.where(key)}[{k}]") for k, v in enumerate(values))


def _read_field(sec: _Section) -> FieldConfig:
    if sec.has("preset") and sec.has("components"):
        raise ScenarioError(f"{sec.path}: give one of 'preset' ({', '.join(FIELD_PRESETS)}) or 'components', not both")
    signal = _read_signal(sec.section("uniform_signal")) if sec.has("uniform_signal") else None
    if not (sec.has("preset") or sec.has("components") or signal):
        raise ScenarioError(
            f"{sec.path}: give 'preset' ({', '.join(FIELD_PRESETS)}), 'components' (Gaussians) or 'uniform_signal'"
        )
    components: list[GaussianComponent] = []
    if sec.has("preset"):
        for amp, centre, sig in FIELD_PRESETS[sec.choice("preset", tuple(FIELD_PRESETS))]:
            components.append(GaussianComponent(amp, centre, sig))
    for k, item in enumerate(sec.items("extra_components", []) + (sec.items("components", []) if sec.has("components") else [])):
        where = f"{sec.path}.components[{k}]" if sec.has("components") else f"{sec.path}.extra_components[{k}]"
        c = _Section(item, where)
        sigma = _vector(c.raw("sigma"), c.where("sigma"))
        if min(sigma) < MIN_SIGMA_M:
            raise ScenarioError(f"{c.where('sigma')}: {list(sigma)}: each width must be at least {MIN_SIGMA_M} m")
        components.append(
            GaussianComponent(
                amplitude=c.number("amplitude", positive=True),
                center=_vector(c.raw("center"), c.where("center")),  # type: ignore[arg-type]
                sigma=sigma,  # type: ignore[arg-type]
                rotation_deg=c.number("rotation_deg", 0.0),
            )
        )
        c.finish()
    velocity = _vector(sec.raw("source_velocity", [0.0, 0.0]), sec.where("source_velocity"))
    spread = sec.number("spread_rate", 0.0)
    sec.finish()
    return FieldConfig(tuple(components), velocity, spread, signal)  # type: ignore[arg-type]


def _read_mode(sec: _Section, ctrl: ControllerConfig) -> ModeConfig:
    kind = sec.choice("kind", MODE_KINDS)
    clockwise = sec.flag("clockwise", False)
    if kind == "combined":
        phases = []
        for k, item in enumerate(sec.items("phases")):
            p = _Section(item, f"{sec.path}.phases[{k}]")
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
        velocity = _vector(sec.raw("velocity", [0.0, 0.0]), sec.where("velocity"))
        sec.finish()
        return ModeConfig(kind, (Phase(0.0, kind, None, 0.0, 1.0),), clockwise, velocity)  # type: ignore[arg-type]
    else:
        psi_ref = sec.number("psi_ref") if kind == "level_curve" else None
        phases = [Phase(0.0, kind, psi_ref, ctrl.k_t, ctrl.gamma)]
    sec.finish()
    return ModeConfig(kind, tuple(phases), clockwise)


def scenario_from_dict(data: Any, source: str = "<memory>") -> Scenario:
    """Build and validate a Scenario from parsed YAML; raises ScenarioError."""
    top = _Section(data, "")
    name = top.text("name")
    description = top.text("description", "", max_chars=MAX_DESCRIPTION_CHARS, one_line=False)

    ag = top.section("agents")
    model = REGISTRY[ag.choice("model", tuple(REGISTRY))]
    positions = ag.items("initial_positions")
    n = len(positions)
    dim = model.position_dimension
    if n < FIELD_DIMENSION + 1:
        raise ScenarioError(
            f"agents.initial_positions: {n} agent(s); a {FIELD_DIMENSION}-D gradient needs at least {FIELD_DIMENSION + 1}"
        )
    initial_positions = _points(positions, ag.where("initial_positions"), n, dim)
    initial_velocities = _points(ag.items("initial_velocities", [[0.0] * dim] * n), ag.where("initial_velocities"), n, dim)
    if ag.has("initial_velocities") and not model.has_velocity_state:
        raise ScenarioError(
            f"agents.initial_velocities: {model.name} agents are commanded in velocity and start at rest; remove it"
        )
    if ag.has("initial_headings_deg") and not model.has_heading:
        raise ScenarioError(f"agents.initial_headings_deg: {model.name} agents have no heading; remove it")
    headings = ag.items("initial_headings_deg", [0.0] * n)
    if len(headings) != n:
        raise ScenarioError(f"agents.initial_headings_deg: {len(headings)} entries for {n} agents")
    initial_headings = tuple(_number(h, f"agents.initial_headings_deg[{k}]") for k, h in enumerate(headings))
    ag.finish()

    fo = top.section("formation")
    offsets = _points(fo.items("offsets"), fo.where("offsets"), n, dim)
    fo.finish()

    gr = top.section("graph")
    if gr.has("preset") == gr.has("edges"):
        raise ScenarioError(f"graph: give exactly one of 'preset' ({', '.join(GRAPH_PRESETS)}) or 'edges'")
    if gr.has("preset"):
        preset = gr.choice("preset", tuple(GRAPH_PRESETS))
        edges = GRAPH_PRESETS[preset]
        if max(max(e) for e in edges) != n:
            raise ScenarioError(f"graph.preset: {preset} is a graph of 7 agents, but {n} agents are given")
    else:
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
        edges = tuple(edge_list)
    gr.finish()

    field_cfg = _read_field(top.section("field"))

    no = top.section("noise", {})
    noise = NoiseConfig(
        _per_agent(no, "position_variance", n),
        _per_agent(no, "concentration_variance", n),
        _per_agent(no, "velocity_variance", n),
    )
    no.finish()

    fi = top.section("filters", {"enabled": False})
    given = isinstance(fi.data.get("initial_state"), list)
    filters = FilterConfig(
        enabled=fi.flag("enabled"),
        kind=fi.choice("kind", consensus.KINDS, "modified"),
        beta_concentration=fi.number("beta_concentration", 1.0, positive=True),
        beta_position=fi.number("beta_position", 1.2, positive=True),
        initial_state="given" if given else fi.choice("initial_state", ("zero", "first_measurement"), "zero"),
        initial_concentration=_per_agent_values(fi, "initial_state", n) if given else None,
    )
    fi.finish()

    es = top.section("estimator", {})
    estimator = EstimatorConfig(
        method=es.choice("method", METHODS, "unweighted"),
        fallback=es.choice("fallback", FALLBACKS, "average"),
        normalise=es.flag("normalise", True),
    )
    es.finish()

    prescribed = isinstance(top.data.get("mode"), dict) and top.data["mode"].get("kind") == "prescribed"
    co = top.section("controller", {"k_f": 1.0, "k_t": 0.0} if prescribed else _REQUIRED)
    for key in model.unused_gains:
        if co.has(key):
            raise ScenarioError(f"controller.{key}: not used by {model.name} agents ({model.thesis}); remove it")
    controller = ControllerConfig(
        k_f=co.number("k_f", 1.0 if "k_f" in model.unused_gains else _REQUIRED, positive=True),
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
        hold_position=_vector(co.raw("hold_position", [0.0, 0.0, 0.0]), co.where("hold_position"), 3),  # type: ignore[arg-type]
    )
    for key in ("hold_position",):
        if co.has(key) and key not in model.model_only_gains:
            raise ScenarioError(f"controller.{key}: not used by {model.name} agents ({model.thesis}); remove it")
    co.finish()
    mode = _read_mode(top.section("mode", {"kind": "source_seeking"}), controller)

    obstacles = []
    for k, item in enumerate(top.items("obstacles", [])):
        o = _Section(item, f"obstacles[{k}]")
        obstacles.append(Obstacle(_vector(o.raw("center"), o.where("center")), o.number("radius", minimum=0.0)))  # type: ignore[arg-type]
        o.finish()
    disturbances = []
    for k, item in enumerate(top.items("disturbances", [])):
        d = _Section(item, f"disturbances[{k}]")
        ids = d.items("agents")
        for v in ids:
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= n:
                raise ScenarioError(f"disturbances[{k}].agents: {v!r} is not an agent id (agents are 1..{n})")
        disturbances.append(
            Disturbance(d.number("time_s", minimum=0.0), tuple(ids), _vector(d.raw("displacement"), d.where("displacement"), dim))  # type: ignore[arg-type]
        )
        d.finish()

    scenario = Scenario(
        name=name,
        description=description,
        model=model,
        initial_positions=initial_positions,
        initial_velocities=initial_velocities,
        initial_headings_deg=initial_headings,
        offsets=offsets,
        edges=edges,
        field=field_cfg,
        noise=noise,
        filters=filters,
        estimator=estimator,
        controller=controller,
        mode=mode,
        obstacles=tuple(obstacles),
        disturbances=tuple(disturbances),
        control_period_s=top.number("control_period_s", positive=True),
        duration_s=top.number("duration_s", positive=True),
        seed=top.integer("seed", 0, minimum=0, maximum=MAX_SEED),
        source=source,
    )
    top.finish()
    _check_consistency(scenario)
    return scenario


def _check_consistency(s: Scenario) -> None:
    """Checks across sections: run size, graph, start positions, modes, stability."""
    steps = s.duration_s / s.control_period_s
    if not steps <= MAX_STEPS or steps * s.n_agents > MAX_AGENT_STEPS:
        raise ScenarioError(
            f"duration_s / control_period_s: {steps:.3g} steps of {s.n_agents} agents; a run has at most {MAX_STEPS} steps "
            f"and {MAX_AGENT_STEPS:.3g} agent-steps (this bounds memory and the bag): shorten duration_s or lengthen "
            "control_period_s"
        )
    a = s.adjacency()
    offsets = np.array(s.offsets)
    if s.estimator.method == "average":
        problems = [p for p in graph.assumption_1_violations(a, offsets[:, :1]) if "collinear" not in p]
    else:
        problems = graph.assumption_1_violations(a, offsets[:, :FIELD_DIMENSION])
    if problems:
        raise ScenarioError(
            "graph: thesis Assumption 1 does not hold: "
            + "; ".join(problems)
            + ". Add edges so every agent has at least 2 non-collinear neighbours in the formation."
        )
    start = np.array(s.initial_positions)
    dist = np.linalg.norm(start[:, None] - start[None, :], axis=-1) + np.diag(np.full(s.n_agents, np.inf))
    i, j = np.unravel_index(np.argmin(dist), dist.shape)
    if dist[i, j] == 0.0:
        raise ScenarioError(
            f"agents.initial_positions: agents {i + 1} and {j + 1} both start at {list(start[i])}; "
            "two agents cannot share a point (move one of them)"
        )
    if s.model.avoids_collisions and s.controller.k_a > 0 and dist[i, j] <= s.controller.avoidance_radius:
        raise ScenarioError(
            f"agents.initial_positions: agents {i + 1} and {j + 1} start {dist[i, j]:.3g} m apart, inside the "
            f"avoidance radius controller.avoidance_radius = {s.controller.avoidance_radius} m"
        )
    c = s.controller
    if c.detection_radius <= c.avoidance_radius:
        raise ScenarioError(
            f"controller.detection_radius: {c.detection_radius} must exceed controller.avoidance_radius ({c.avoidance_radius})"
        )
    model_problem = s.model.check(c)
    if model_problem:
        raise ScenarioError(model_problem)
    if s.mode.kind not in s.model.mode_kinds:
        able = sorted(m.name for m in REGISTRY.values() if s.mode.kind in m.mode_kinds)
        raise ScenarioError(
            f"mode.kind: {s.mode.kind!r} is not available for {s.model.name} agents (they fly "
            f"{', '.join(s.model.mode_kinds)}); {s.mode.kind} needs {' or '.join(able)} agents"
        )
    if not s.model.avoids_collisions and (s.obstacles or c.k_a or c.k_o):
        able = sorted(m.name for m in REGISTRY.values() if m.avoids_collisions)
        raise ScenarioError(
            f"obstacles / controller.k_a / controller.k_o: avoidance is implemented for {' and '.join(able)} agents only, "
            f"not {s.model.name}"
        )
    if any(p.law == "level_curve" for p in s.mode.phases) and c.k_psi <= 0:
        raise ScenarioError("controller.k_psi: must be positive for level-curve tracking (eq. (7.2))")
    if 1.0 + s.field.spread_rate * s.duration_s <= 0.1:
        raise ScenarioError(
            f"field.spread_rate: {s.field.spread_rate} shrinks the field to nothing within duration_s = {s.duration_s}; "
            f"use a rate above {-0.9 / s.duration_s:.3g}"
        )
    for k, d in enumerate(s.disturbances):
        if d.time_s > s.duration_s:
            raise ScenarioError(f"disturbances[{k}].time_s: {d.time_s} is after the end of the run (duration_s = {s.duration_s})")
    if abs(s.steps * s.control_period_s - s.duration_s) > 1e-9 * s.duration_s:
        raise ScenarioError(f"duration_s: {s.duration_s} is not a whole number of control periods ({s.control_period_s} s)")
    check_sampled_stability(s)


def sampled_loop_radii(s: Scenario, period: float) -> list[sampled_data.LoopCheck]:
    """Spectral radii of every sampled linear loop of scenario ``s`` at control period ``period``."""
    checks = s.model.sampled_loops(s.adjacency(), s.controller, s.mode.phases, period)
    if s.filters.enabled:
        for label, beta in (("concentration", s.filters.beta_concentration), ("position", s.filters.beta_position)):
            f, _ = consensus.filter_matrices(s.filters.kind, s.adjacency(), beta)
            fastest = float(abs(np.linalg.eigvalsh(f)[0]))
            checks.append(sampled_data.LoopCheck(f"{label} consensus filter", sampled_data.euler_radius(fastest, period)))
    return checks


def check_sampled_stability(s: Scenario) -> None:
    """Refuse a (gains, graph, control period) whose sampled linear loop is unstable."""
    bad = [c for c in sampled_loop_radii(s, s.control_period_s) if c.radius >= 1.0]
    if bad:
        worst = max(bad, key=lambda c: c.radius)
        limit = sampled_data.largest_stable_period(lambda t: max(c.radius for c in sampled_loop_radii(s, t)))
        raise SampledDataUnstableError(
            f"control_period_s: {s.control_period_s} s makes the sampled closed loop unstable "
            f"(spectral radius {worst.radius:.3f} >= 1 in the {worst.name}). The largest stable control period "
            f"for these gains and this graph is {limit:.4g} s: set control_period_s below it, or lower the gains."
        )


def apply_changes(data: dict, changes: dict) -> dict:
    """A scenario's YAML data with ``changes`` applied (for variants and sweeps); validate with scenario_from_dict.

    Keys are dotted paths (``estimator.method``, ``filters.beta_concentration``);
    the key ``scale`` multiplies the formation offsets and the start
    positions' spread about agent 1 (the formation's size).
    """
    data = copy.deepcopy(data)
    for key, value in changes.items():
        if key == "scale":
            start = np.array(data["agents"]["initial_positions"], dtype=float)
            data["agents"]["initial_positions"] = (start[0] + value * (start - start[0])).tolist()
            data["formation"]["offsets"] = (value * np.array(data["formation"]["offsets"], dtype=float)).tolist()
            continue
        *path, last = key.split(".")
        node = data
        for part in path:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ScenarioError(f"{key}: {part} is not a section of the scenario")
            node = child
        node[last] = value
    return data


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file; every problem is a ScenarioError."""
    path = Path(path)
    data = read_scenario_data(path)
    try:
        return scenario_from_dict(data, str(path))
    except ScenarioError as exc:
        raise type(exc)(f"{path}: {exc}") from None
