"""The scenario schema: frozen dataclasses for what a run is, split by who needs it.

A *mission* is what the agents need (model, formation, graph, gains, mode,
filters, estimator, mapped obstacles, control period); a robot runs from a
mission alone. A *world* is what only the simulator needs (start states,
field, noise, disturbances, duration, seed). A *scenario* is both: one run.
docs/scenarios.md is the reference for the YAML keys.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from swarm_agent.core import graph
from swarm_agent.core.scenario.gas_schema import Filaments, InfotaxisConfig, PlumeSearchConfig, Sensors, SurgeCastConfig
from swarm_agent.core.scenario.vehicle_schema import Physics, Vehicle

if TYPE_CHECKING:  # the schema is a leaf: a mission holds its model, the models read the schema
    from swarm_agent.core.models import Model

FIELD_DIMENSION = 2  # the field and its gradient live in the horizontal plane


# Limits that keep every run bounded and every quantity finite after arithmetic (squares, sums, exp).
MAX_MAGNITUDE = 1e9  # any number in a scenario
MAX_LENGTH_M = 1e6  # any position, offset, centre, displacement or velocity component [m, m/s]
MIN_SIGMA_M = 1e-3  # a field component's width [m]
MAX_FIELD_TERMS = 5000  # Gaussians a spatial noise or plume may expand to (each is evaluated per agent and step)
MAX_COMMANDS = 100  # a run's schedule of swarm commands (topics.MISSION_COMMAND_QOS keeps 100)
MAX_AGENTS = 2000  # the checks on load (connectivity, Assumption 1, sampled loops) use dense N x N matrices
MAX_STEPS = 1_000_000  # control steps of one run
MAX_AGENT_STEPS = 20_000_000  # agents x steps of one run (1000 agents for 200 s at 100 Hz): bounds memory and bag
MAX_NAME_CHARS = 128
MAX_DESCRIPTION_CHARS = 2000
MAX_SEED = 2**63 - 1
COMMAND_TIMEOUT_PERIODS = 5  # default command timeout, in control periods

LAWS = ("source_seeking", "level_curve")
# prescribed: single integrators move at a given velocity with a fixed shape (or stand still, a
# sensor network); estimators and filters run on the data but do not steer (thesis Secs. 2.3, 3.3).
MODE_KINDS = ("source_seeking", "level_curve", "combined", "prescribed")


class CommandKind(enum.StrEnum):
    """What a swarm command says (core.swarm_command); in swarm_msgs/MissionCommand.kind it is ``code``."""

    SEEK = "seek"
    TRACK = "track"
    PAUSE = "pause"
    RESUME = "resume"
    ABORT = "abort"

    @property
    def code(self) -> int:
        """MissionCommand.SEEK = 1 ... ABORT = 5, in this order (tests/test_msgs.py holds them equal)."""
        return list(CommandKind).index(self) + 1

    @staticmethod
    def from_code(code: int) -> CommandKind | None:
        kinds = list(CommandKind)
        return kinds[code - 1] if 1 <= code <= len(kinds) else None

    @property
    def holds(self) -> bool:
        """Flown with the model's hold law (pause, abort)."""
        return self in (CommandKind.PAUSE, CommandKind.ABORT)

    @property
    def flies_a_law(self) -> bool:
        """Seek or track: a control law with its gains (and a formation scale)."""
        return self in (CommandKind.SEEK, CommandKind.TRACK)


COMMAND_KINDS = tuple(kind.value for kind in CommandKind)  # as the YAML and the command line name them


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


def noise_term_count(extent: tuple[tuple[float, float], tuple[float, float]], correlation_length: float) -> int:
    """How many bumps a spatial noise of this extent and correlation length has."""
    (x0, y0), (x1, y1) = extent
    return math.ceil((x1 - x0) / correlation_length) * math.ceil((y1 - y0) / correlation_length)


def plume_puff_count(source_width: float, length: float) -> int:
    """Puffs of a plume: one every half source width along its length, the youngest at the source."""
    return math.ceil(length / (0.5 * source_width)) + 1


@dataclass(frozen=True)
class SpatialNoise:
    """A seeded random field added to the sources over ``extent``: standard deviation ``amplitude`` and a
    Gaussian covariance of length ``correlation_length`` (bumps and dips, field_server.field_terms)."""

    amplitude: float  # the noise's standard deviation inside the extent [field unit]
    correlation_length: float  # l: the covariance falls to exp(-1/2) at this distance [m]
    extent: tuple[tuple[float, float], tuple[float, float]]  # (x_min, y_min), (x_max, y_max) [m]
    seed: int


@dataclass(frozen=True)
class Plume:
    """A source in a steady wind as a train of Gaussian puffs (the puff model of dispersion, docs/beyond.md):
    released at ``source``, carried by ``wind``, spreading by ``diffusivity``, followed ``length`` downwind."""

    source: tuple[float, float]  # [m]
    wind: tuple[float, float]  # [m/s]
    diffusivity: float  # [m^2/s]
    source_width: float  # sigma of the youngest puff [m]
    length: float  # how far downwind the puffs are followed [m]
    peak: float  # the plume's highest value [field unit]


@dataclass(frozen=True)
class FieldConfig:
    components: tuple[GaussianComponent, ...]
    source_velocity: tuple[float, float] = (0.0, 0.0)  # every centre moves at this velocity [m/s]
    spread_rate: float = 0.0  # sigmas scale by (1 + spread_rate t): > 0 expands, < 0 contracts [1/s]
    uniform_signal: UniformSignal | None = None  # added everywhere (a static sensor network's signal)
    spatial_noise: SpatialNoise | None = None  # spatial noise with local maxima (beyond the thesis)
    plume: Plume | None = None  # a plume (beyond the thesis)
    filaments: Filaments | None = None  # a turbulent filament plume (beyond the thesis; the simulator's state)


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
class FormationScaleConfig:
    """The adaptive formation scale (docs/beyond.md, eqs. (B.1)-(B.6)): expand on a stall, then contract."""

    enabled: bool = False
    max_scale: float = 4.0  # S: the largest factor on the offsets
    initial_scale: float = 1.0  # s_0: the scale the formation starts at, armed (1..S; S: it seeks wide first) (B.5)
    stall_speed: float = 0.15  # v_s: an averaged speed below this is a stall [m/s]
    velocity_window_s: float = 4.0  # T_v: time constant of the velocity average [s]
    expand_time_s: float = 20.0  # P: a stall expands the formation from 1 to S over this time [s]
    hold_time_s: float = 10.0  # T_h: then it looks this long at the widest before it concludes [s]
    contract_time_s: float = 10.0  # T_c: time constant of the contraction back to 1 [s]
    rearm_distance: float = 10.0  # D: an agent checks a new stall only this far from its last check [m]
    agreement_gain: float = 2.0  # k_s: consensus gain on the scale [1/s]


@dataclass(frozen=True)
class BasinHoppingConfig:
    """basin_hopping: leave each maximum climbed to, climb again elsewhere, return to the highest (core.basin_hopping)."""

    leg_angles_deg: tuple[float, ...] = (0.0, 120.0, -120.0)  # alpha_h: the legs' headings from the first climb's (H.4)
    leg_m: float = 15.0  # a leg's length [m]
    stall_speed: float = 0.15  # v_s: an averaged speed below this is a stall [m/s] (H.1)
    velocity_window_s: float = 4.0  # T_v: time constant of the velocity average [s]
    warm_up_s: float = 8.0  # a stall counts only after climbing this long [s]
    margin: float = 0.05  # a maximum replaces the best only if higher by this (H.3)
    arrive_m: float = 1.0  # the return ends this close to the best maximum [m] (H.5)
    search_s: float | None = None  # from this mission time on, no more legs: back to the best (H.5) [s]; None: no limit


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


DEFAULT_NAMESPACE = "/agent_{id}"


@dataclass(frozen=True)
class RobotNames:
    """How the robots are named on ROS (docs/scenarios.md, robots): one namespace per agent, and whether their
    velocity commands go as plain geometry_msgs/Twist (no header) instead of TwistStamped."""

    namespaces: tuple[str, ...]  # e.g. ("/tb3_1", ...); the default is "/agent_<id>"
    unstamped_commands: bool = False

    @staticmethod
    def default(n_agents: int) -> RobotNames:
        return RobotNames(tuple(DEFAULT_NAMESPACE.format(id=i) for i in range(1, n_agents + 1)))


@dataclass(frozen=True)
class Mission:
    """What every agent of the swarm needs to fly (the mission sections of a scenario file)."""

    name: str
    description: str
    model: Model  # models.REGISTRY[agents.model]
    offsets: tuple[tuple[float, ...], ...]  # formation offsets r_Fi, one per agent (p components)
    edges: tuple[tuple[int, int], ...]  # the communication graph, 1-based, undirected
    filters: FilterConfig
    estimator: EstimatorConfig
    controller: ControllerConfig
    mode: ModeConfig
    obstacles: tuple[Obstacle, ...]  # the agents' map of the obstacles (eq. (6.3)); the simulator's too
    control_period_s: float
    command_timeout_s: float  # real time: a command older than this is stale; the base brakes to a stop
    robots: RobotNames
    vehicle: Vehicle = Vehicle()  # what the agents assume of their vehicle (an ideal one: the thesis)
    min_damping: float = 0.0  # vehicle.min_damping: every sampled vehicle mode reaches it (0: stability alone)
    free_spacing: float | None = None  # formation.shape free: no offsets, springs of this rest length (eq. (B.7)) [m]
    formation_scale: FormationScaleConfig = FormationScaleConfig()
    plume_search: PlumeSearchConfig | None = None  # seek a gas plume's source upwind (core.plume_search); None: the gradient
    basin_hopping: BasinHoppingConfig | None = None  # leave maxima to find a higher one (core.basin_hopping); None: stay
    infotaxis: InfotaxisConfig | None = None  # each agent searches by infotaxis (core.infotaxis), no formation
    surge_cast: SurgeCastConfig | None = None  # each agent surge-casts on its own (core.surge_cast), no formation
    source: str = dataclasses.field(default="<memory>", compare=False)

    @property
    def n_agents(self) -> int:
        return len(self.offsets)

    @property
    def own_search(self) -> str | None:
        """The section of the search each agent flies in place of the formation's laws (infotaxis, surge_cast)."""
        return "infotaxis" if self.infotaxis is not None else "surge_cast" if self.surge_cast is not None else None

    @property
    def senses_nearby_agents(self) -> bool:
        """Its agents read a proximity sensor (the nearby_agents topic): the model's own (unicycles), or an own
        search that keeps its robots apart (controller.k_a > 0; core.step)."""
        return self.model.senses_nearby_agents or (self.own_search is not None and self.controller.k_a > 0)

    @property
    def steers_by_wind(self) -> bool:
        """Its agents read their anemometers (the plume searches steer upwind)."""
        return self.plume_search is not None or self.own_search is not None

    def adjacency(self) -> np.ndarray:
        return graph.adjacency(self.n_agents, self.edges)

    def neighbours(self) -> list[list[int]]:
        return graph.neighbour_lists(self.adjacency())


@dataclass(frozen=True)
class SwarmCommand:
    """One command to the whole swarm (swarm_msgs/MissionCommand; what it does: core.swarm_command)."""

    sequence: int  # 1, 2, ...: the newest wins
    kind: CommandKind
    switch_s: float  # mission time at which every agent switches [s]
    psi_ref: float | None = None  # track: the level to track
    formation_scale: float = 1.0  # seek, track: the factor on the formation offsets while it is flown


@dataclass(frozen=True)
class World:
    """What only the simulator needs: the truth the agents measure."""

    initial_positions: tuple[tuple[float, ...], ...]
    initial_velocities: tuple[tuple[float, ...], ...]  # zeros for models without a velocity state
    initial_headings_deg: tuple[float, ...]  # zeros for models without a heading
    field: FieldConfig
    noise: NoiseConfig
    disturbances: tuple[Disturbance, ...]
    duration_s: float
    seed: int
    commands: tuple[SwarmCommand, ...] = ()  # the run's schedule of swarm commands (the simulator issues them)
    sensors: Sensors = Sensors()  # a MOX response, an anemometer
    body: Vehicle | None = None  # agents.body: the bodies' response and limits; None: the mission's vehicle
    physics: Physics | None = None  # bodies from a physics simulator; None: the model's dynamics


@dataclass(frozen=True)
class Scenario:
    """One run: a mission flown in a world."""

    mission: Mission
    world: World
    source: str = dataclasses.field(default="<memory>", compare=False)

    @property
    def name(self) -> str:
        return self.mission.name

    @property
    def n_agents(self) -> int:
        return self.mission.n_agents

    @property
    def steps(self) -> int:
        return int(round(self.world.duration_s / self.mission.control_period_s))

    @property
    def body(self) -> Vehicle:
        """What the simulated bodies do: ``agents.body``, else the vehicle the mission assumes."""
        return self.world.body if self.world.body is not None else self.mission.vehicle

    def replaced(self, **changes: Any) -> Scenario:
        """A copy with fields of its mission or its world changed by name (not validated again)."""
        mission_keys = {f.name for f in dataclasses.fields(Mission)}
        world_keys = {f.name for f in dataclasses.fields(World)}
        unknown = set(changes) - mission_keys - world_keys
        if unknown:
            raise TypeError(f"no mission or world field {sorted(unknown)}")
        mission = dataclasses.replace(self.mission, **{k: v for k, v in changes.items() if k in mission_keys})
        world = dataclasses.replace(self.world, **{k: v for k, v in changes.items() if k in world_keys})
        return Scenario(mission, world, self.source)
