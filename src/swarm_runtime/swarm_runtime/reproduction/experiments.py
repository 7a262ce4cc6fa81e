"""The thesis' experiments as data: which scenario, which claim, which variants, how to judge and draw it.

Every experiment is a scenario of scenarios/thesis/ (its file's stem is the
experiment's name). ``quick`` and ``quick_start_m`` make the shortened
variant the test suite runs (fewer seconds, the formation started nearer its
goal); ``variants`` run the scenario several times with dotted-key changes
(core.scenario.variants) and the check judges all of them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from field_server.trajectories import Trajectories
from swarm_agent.core.scenario import Scenario
from swarm_runtime.bag_reader import ConsensusSeries
from swarm_runtime.reproduction import claims
from swarm_runtime.reproduction.claims import Check

TRANSIENT_S = 3.0  # Ch. 3: tracking errors count after this (the slowest filter mode decays in 0.3 s)
CONVERGED_WITHIN = 1.0  # Ch. 3: converged once the mean |x_i - r| across sensors is below this
ESTIMATORS = ("unweighted", "weighted", "average")
SCALES = (0.5, 1.0, 2.0)
SIGNALS = {  # Sec. 3.3 test signals: (offset, [(amplitude, frequency, phase)])
    "r_a": (5.0, [(1.0, 1.0, 0.0), (1.0, 2.0, 3.0), (1.0, 5.0, 4.0)]),
    "r_b": (5.0, [(1.0, 2.0, 0.0)]),
    "r_c": (5.0, [(1.0, 5.0, 0.0)]),
}
FILTERS = {"Olfati-Saber": ("olfati_saber", 1.0), "beta 1.4": ("modified", 1.4), "beta 2.5": ("modified", 2.5)}


@dataclass(frozen=True)
class RunData:
    """One variant's run: its scenario, the true trajectories and (if measured) what the agents shared."""

    scenario: Scenario
    trajectories: Trajectories
    consensus: ConsensusSeries | None  # read only for the experiments that measure estimators or filters

    @property
    def shared(self) -> ConsensusSeries:
        if self.consensus is None:
            raise ValueError("this experiment did not read the consensus topics (it has no measure)")
        return self.consensus


@dataclass(frozen=True)
class Variant:
    label: str  # "" for an experiment's only run
    changes: dict  # scenario changes (core.scenario.apply_changes): dotted keys, "scale"


ONE_RUN = (Variant("", {}),)


@dataclass(frozen=True)
class Experiment:
    name: str  # the scenario file's stem
    figure: str
    claim: str  # the thesis' claim, quoted or paraphrased
    check: Check  # measurements per variant label -> outcome
    quick: dict = field(default_factory=dict)  # top-level scenario overrides for --quick
    quick_start_m: float | None = None  # --quick: the formation starts this far from the source
    variants: tuple[Variant, ...] = ONE_RUN
    quick_variants: tuple[str, ...] | None = None  # labels --quick runs (None: all)
    plot: Callable[[dict[str, RunData], Path], None] | None = None  # the experiment's own figure (else the run's two)
    measure: Callable[[RunData], dict] | None = None  # measurements from the consensus topics (estimators, filters)


def _gradient_errors(run: RunData) -> dict:
    from field_server.fields import ScalarField
    from field_server.metrics import gradient_errors

    traj, c = run.trajectories, run.shared
    return gradient_errors(ScalarField(run.scenario.world.field), traj.time, traj.positions, c.steps, c.gradient)


def _fusion_errors(run: RunData) -> dict:
    from field_server.fields import ScalarField
    from field_server.metrics import fusion_errors

    c = run.shared
    t = c.steps * run.scenario.mission.control_period_s
    return fusion_errors(ScalarField(run.scenario.world.field), t, c.concentration_state, TRANSIENT_S, CONVERGED_WITHIN)


def _plot_estimators(runs: dict[str, RunData], path: Path) -> None:
    from field_server.fields import ScalarField
    from field_server.plotting import plot_gradient_estimates

    one = 1.0 if "unweighted x1" in runs else next(x for x in SCALES if f"unweighted x{x:g}" in runs)
    base = runs[f"unweighted x{one:g}"]
    field, traj, c = ScalarField(base.scenario.world.field), base.trajectories, base.shared
    made_at = c.steps[1:] - 1
    true = np.array([field.gradient(traj.positions[k, 0, :2], traj.time[k]) for k in made_at])
    estimates = {m: runs[f"{m} x{one:g}"].shared.gradient[1:, 0] for m in ESTIMATORS}
    plot_gradient_estimates(traj.time[made_at], true, estimates, f"agent 1's gradient estimates (formation x{one:g})", path)


def _plot_fusion(runs: dict[str, RunData], path: Path) -> None:
    from field_server.fields import ScalarField
    from field_server.plotting import plot_fusion

    sig = next(s for s in SIGNALS if f"Olfati-Saber {s}" in runs)
    base = runs[f"Olfati-Saber {sig}"]
    t = base.shared.steps * base.scenario.mission.control_period_s
    truth = np.array([ScalarField(base.scenario.world.field).signal_value(tk) for tk in t])
    states = {f: runs[f"{f} {sig}"].shared.concentration_state for f in FILTERS}
    plot_fusion(t, truth, states, f"sensor fusion of {sig} + noise: node states x_i", path)


def _signal_changes(sig: str) -> dict:
    offset, terms = SIGNALS[sig]
    return {
        "field.uniform_signal": {"offset": offset, "terms": [{"amplitude": a, "frequency": w, "phase": p} for a, w, p in terms]}
    }


EXPERIMENTS = (
    Experiment(
        "ch2_estimators",
        "2.3-2.4",
        "unweighted and weighted estimates are close to the true gradient, the average one is worse; weighted "
        "beats unweighted (Sec. 2.4); the error grows with the distance between agents",
        claims.estimators_compared(ESTIMATORS, SCALES),
        {"duration_s": 30.0},
        25.0,
        variants=tuple(Variant(f"{m} x{x:g}", {"estimator.method": m, "scale": x}) for x in SCALES for m in ESTIMATORS),
        quick_variants=tuple(f"{m} x1" for m in ESTIMATORS),
        plot=_plot_estimators,
        measure=_gradient_errors,
    ),
    Experiment(
        "ch3_sensor_network",
        "3.2-3.7",
        "for beta >= 1 the modified filter tracks r_a, r_b, r_c with a smaller error and converges faster than "
        "Olfati-Saber & Shamma's",
        claims.filters_compared(tuple(FILTERS), tuple(SIGNALS), TRANSIENT_S),
        {"duration_s": 6.0},
        variants=tuple(
            Variant(f"{f} {sig}", {"filters.kind": kind, "filters.beta_concentration": beta, **_signal_changes(sig)})
            for sig in SIGNALS
            for f, (kind, beta) in FILTERS.items()
        ),
        quick_variants=tuple(f"{f} r_c" for f in FILTERS),
        plot=_plot_fusion,
        measure=_fusion_errors,
    ),
    Experiment(
        "ch4_double_integrator",
        "4.2-4.4",
        "agents maintain the formation and locate the maximum at (40, 80)",
        claims.single(claims.reaches_source(1.0, 0.5)),
        {"duration_s": 22.0},
        5.0,
    ),
    Experiment(
        "ch4_single_integrator",
        "4.5-4.7",
        "agents maintain the desired formation and locate the maximum",
        claims.single(claims.reaches_source(1.0, 0.5)),
        {"duration_s": 14.0},
        8.0,
    ),
    Experiment(
        "ch5_quadrotor",
        "5.2-5.5",
        "quadrotors keep the formation, reach (40, 80) at a constant speed set by k_T = 0.5, and stop there",
        claims.single(claims.quadrotors_reach_source(1.5, 0.5)),
        {"duration_s": 42.0},
        20.0,
    ),
    Experiment(
        "ch6_case1_formation",
        "6.2",
        "all agents reach the desired formation",
        claims.single(claims.formation_only),
        {"duration_s": 20.0},
    ),
    Experiment(
        "ch6_case2_avoidance",
        "6.3",
        "agents reach the formation and avoid entering each other's region",
        claims.single(claims.avoids(False, False)),
        {"duration_s": 20.0},
    ),
    Experiment(
        "ch6_case3_seeking",
        "6.4",
        "the group moves up the gradient, avoids collisions and locates the source",
        claims.single(claims.avoids(False, True)),
        {"duration_s": 25.0},
        8.0,
    ),
    Experiment(
        "ch6_case4_obstacles",
        "6.5",
        "as 6.4, and agents avoid the obstacles on the way",
        claims.single(claims.avoids(True, True)),
        {"duration_s": 75.0},
        45.0,
    ),
    Experiment(
        "ch7_level_curve",
        "7.2",
        "the formation moves along psi = 1 and rejects the disturbance steps at 600 s",
        claims.single(claims.level(0.05)),
        {"duration_s": 100.0, "disturbances": [{"time_s": 60.0, "agents": [1, 3, 4], "displacement": [4.0, -4.0]}]},
        80.0,
    ),  # quick: start on the curve psi = 1, 80 m from the source
    Experiment(
        "ch7_combined",
        "7.3",
        "seek, then track the level curves psi = 1 and 2 in turn",
        claims.single(claims.level(0.1)),
        {
            "duration_s": 160.0,
            "mode": {
                "kind": "combined",
                "phases": [
                    {"start_s": 0, "law": "source_seeking", "k_t": 1.0, "gamma": 1.5},
                    {"start_s": 30, "law": "level_curve", "psi_ref": 1.0, "k_t": 0.75, "gamma": 1.5},
                    {"start_s": 95, "law": "level_curve", "psi_ref": 2.0, "k_t": 0.75, "gamma": 1.5},
                ],
            },
        },
    ),
    Experiment(
        "ch7_moving_source",
        "7.5 (text)",
        "the agents track a level curve while the source moves at 0.2 m/s",
        claims.single(claims.level(0.25)),
        {"duration_s": 100.0},
    ),
    Experiment(
        "ch7_expanding",
        "7 (text)",
        "the agents track a level curve of an expanding field",
        claims.single(claims.level(0.15)),
        {"duration_s": 70.0},
    ),
    Experiment(
        "ch7_quadrotor_moving_source",
        "7.4",
        "quadrotors track psi = 1 at 0.5 m/s while the source moves at 0.2 m/s",
        claims.single(claims.level(0.1, speed=0.5)),
        {"duration_s": 25.0},
        70.0,
    ),  # quick: start near the curve psi = 1
)
