"""Reproducing the thesis' experiments through the ROS swarm: ``scripts/reproduce_thesis.sh [--quick]``.

Every experiment is a scenario of scenarios/thesis/ run by run_swarm.sh
(lockstep); its claim is checked on the run's summary and bag. The report
(``results.md``: thesis claim, our measurement, whether it holds) and the
figures (made from the bags) go to ``--out`` (default docs/, with figures
under docs/figures/). ``--quick`` runs shortened variants (the formation
starts near its goal and runs for fewer seconds) that check the same claims;
the test suite runs them.

An experiment may run its scenario several times with changes (its
variants: an estimator, a filter, a formation scale) and judge the claim
on all of them. Covered: Chs. 2 to 7. The report also carries the Ch. 3
filter analysis (bandwidths, Fig. 3.1) and the baselines the thesis argues
against (true gradient, centralised least squares; batch simulator, which
the lockstep ROS run equals), see ``baselines.py``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from swarm_agent.core.scenario import Scenario, apply_changes, load_scenario
from swarm_runtime.bag_reader import ConsensusSeries, Trajectories

ROOT = Path(__file__).resolve().parents[3]
THESIS = ROOT / "scenarios" / "thesis"
# Noisy normalised gradients disagree between agents, so their mean (what moves the centroid) is shorter
# than 1: with the Ch. 5 noise the swarm travels about 15 % below k_T x ramp gain (noise-free: about 5 %).
SPEED_TOLERANCE_QUADROTOR = 0.25
# Disturbance recovery: formation and level errors back below these (or their pre-disturbance range), for this long.
RECOVERED_LEVEL, RECOVERED_SHAPE_M, RECOVERY_HOLD_S = 0.02, 0.1, 10.0
TRAVEL_AFTER_S = 10.0  # the travel speed is the centroid's median speed after this, farther than 5 m from the source


@dataclass(frozen=True)
class Outcome:
    measured: str
    holds: bool


@dataclass(frozen=True)
class Variant:
    label: str  # "" for an experiment's only run
    changes: dict  # scenario changes (scenario.apply_changes): dotted keys, "scale"


ONE_RUN = (Variant("", {}),)


@dataclass(frozen=True)
class Experiment:
    name: str  # the scenario file's stem
    figure: str
    claim: str  # the thesis' claim, quoted or paraphrased
    check: Callable[[dict[str, dict]], Outcome]  # measurements per variant label -> outcome
    quick: dict = field(default_factory=dict)  # top-level scenario overrides for --quick
    quick_start_m: float | None = None  # --quick: the formation starts this far from the source
    variants: tuple[Variant, ...] = ONE_RUN
    quick_variants: tuple[str, ...] | None = None  # labels --quick runs (None: all)
    plot: Callable[[dict[str, RunData], Path], None] | None = None  # the experiment's own figure (else trajectories)
    measure: Callable[[RunData], dict] | None = None  # measurements from the consensus topics (estimators, filters)


@dataclass(frozen=True)
class RunData:
    scenario: Scenario
    trajectories: Trajectories
    consensus: ConsensusSeries | None  # read only for the experiments that measure estimators or filters

    @property
    def shared(self) -> ConsensusSeries:
        if self.consensus is None:
            raise ValueError("this experiment did not read the consensus topics (it has no measure)")
        return self.consensus


def _single(check: Callable[[dict], Outcome]) -> Callable[[dict[str, dict]], Outcome]:
    """A check of an experiment with one run."""
    return lambda runs: check(runs[""])


def _reaches_source(limit_m: float, formation_m: float) -> Callable[[dict], Outcome]:
    def check(s: dict) -> Outcome:
        d, f = s["final_distance_to_source"], s["formation_rms_error"]
        return Outcome(f"centroid {d:.2f} m from the source, formation RMS error {f:.2f} m", d < limit_m and f < formation_m)

    return check


def _formation_only(s: dict) -> Outcome:
    f = s["formation_rms_error"]
    return Outcome(f"formation RMS error {f:.3f} m (min inter-agent distance {s['min_interagent_distance']:.2f} m)", f < 0.1)


def _avoids(with_obstacles: bool, seeks: bool) -> Callable[[dict], Outcome]:
    def check(s: dict) -> Outcome:
        radius = s["avoidance_radius"]
        ok = s["min_interagent_distance"] > radius
        text = f"min inter-agent distance {s['min_interagent_distance']:.2f} m (avoidance radius {radius} m)"
        if with_obstacles:
            ok &= s["min_obstacle_clearance"] > radius
            text += f", min obstacle clearance {s['min_obstacle_clearance']:.2f} m"
        if seeks:
            ok &= s["final_distance_to_source"] < 1.0
            text += f", centroid {s['final_distance_to_source']:.2f} m from the source"
        else:
            ok &= s["formation_rms_error"] < 0.1
            text += f", formation RMS error {s['formation_rms_error']:.3f} m"
        return Outcome(text, bool(ok))

    return check


def _quadrotors_reach_source(limit_m: float, formation_m: float) -> Callable[[dict], Outcome]:
    """Ch. 5: source found, formation kept, and the travel speed is the one k_T sets (k_T x K_FT's ramp gain)."""

    def check(s: dict) -> Outcome:
        d, f, v, v_set = s["final_distance_to_source"], s["formation_rms_error"], s["travel_speed"], s["set_speed"]
        return Outcome(
            f"centroid {d:.2f} m from the source, formation RMS error {f:.2f} m; travel speed {v:.2f} m/s "
            f"(k_T x ramp gain of K_FT = {v_set:.2f} m/s); largest tilt {s['max_tilt_deg']:.0f} deg (start-up transient)",
            d < limit_m and f < formation_m and abs(v / v_set - 1) < SPEED_TOLERANCE_QUADROTOR,
        )

    return check


def _level(bound: float, speed: float | None = None) -> Callable[[dict], Outcome]:
    """Level error bounds after convergence; with ``speed``, the centroid's travel speed within 15 % of it."""

    def check(s: dict) -> Outcome:
        mean, mx, v = s["level_error_mean"], s["level_error_max"], s["travel_speed"]
        text = f"level error at the centroid mean {mean:.3f}, max {mx:.3f}; centroid speed {v:.2f} m/s"
        recovered = True
        if "recovery_s" in s:  # disturbance steps: back on the curve, and how fast
            recovered = bool(np.isfinite(s["recovery_s"]))
            text += f"; formation and level back {s['recovery_s']:.1f} s after the disturbance"
        return Outcome(text, mean < bound and mx < 2 * bound and (speed is None or abs(v / speed - 1) < 0.15) and recovered)

    return check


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


def _gradient_errors(run: RunData) -> dict:
    """Ch. 2: the recorded estimates against the true gradient at the true positions, agent 1 and all agents.

    The ConsensusState of step k carries the estimate made at step k - 1.
    """
    from field_server.fields import ScalarField

    field, traj, c = ScalarField(run.scenario.world.field), run.trajectories, run.shared
    made_at = c.steps[1:] - 1
    est = c.gradient[1:]
    true = np.array([field.gradient(traj.positions[k, :, :2], traj.time[k]) for k in made_at])
    err = np.linalg.norm(est - true, axis=-1)
    cos = np.einsum("kia,kia->ki", est, true) / np.maximum(np.linalg.norm(est, axis=-1) * np.linalg.norm(true, axis=-1), 1e-300)
    angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return {
        "rms_agent_1": float(np.sqrt(np.mean(err[:, 0] ** 2))),
        "rms_all": float(np.sqrt(np.mean(err**2))),
        "direction_deg_agent_1": float(angle[:, 0].mean()),
        "direction_deg_all": float(angle.mean()),
        "peak_gradient": float(np.linalg.norm(true, axis=-1).max()),
    }


def _estimators_compared(runs: dict[str, dict]) -> Outcome:
    """Thesis Sec. 2.3/2.4: weighted <= unweighted < average; errors grow with the formation's size."""
    ok, parts = True, []
    scales = [x for x in SCALES if f"unweighted x{x:g}" in runs]
    for x in scales:
        e = {m: runs[f"{m} x{x:g}"] for m in ESTIMATORS}
        ok &= e["weighted"]["rms_all"] <= e["unweighted"]["rms_all"] < e["average"]["rms_all"]
        parts.append(
            f"x{x:g}: RMS error all agents "
            + " / ".join(f"{m} {e[m]['rms_all']:.4f}" for m in ESTIMATORS)
            + ", agent 1 "
            + " / ".join(f"{e[m]['rms_agent_1']:.4f}" for m in ESTIMATORS)
            + ", direction error "
            + " / ".join(f"{e[m]['direction_deg_all']:.1f}" for m in ESTIMATORS)
            + " deg"
        )
    for m in ESTIMATORS:
        errors = [runs[f"{m} x{x:g}"]["rms_all"] for x in scales]
        ok &= all(a < b for a, b in zip(errors, errors[1:], strict=False))
    peak = runs[f"unweighted x{scales[0]:g}"]["peak_gradient"]
    return Outcome("; ".join(parts) + f" (peak true gradient {peak:.2f})", bool(ok))


def _fusion_errors(run: RunData) -> dict:
    """Ch. 3: filter states x_i[k] against the true signal r(t_k)."""
    from field_server.fields import ScalarField

    field, c = ScalarField(run.scenario.world.field), run.shared
    t = c.steps * run.scenario.mission.control_period_s
    truth = np.array([field.signal_value(tk) for tk in t])
    err = c.concentration_state - truth[:, None]
    mean_abs = np.abs(err).mean(axis=1)
    converged = np.flatnonzero(mean_abs < CONVERGED_WITHIN)
    return {
        "rms_after_transient": float(np.sqrt(np.mean(err[t >= TRANSIENT_S] ** 2))),
        "convergence_s": float(t[converged[0]]) if len(converged) else float("inf"),
    }


def _filters_compared(runs: dict[str, dict]) -> Outcome:
    """Thesis Sec. 3.3: for beta >= 1 the modified filter tracks with a smaller error and converges faster."""
    ok, parts = True, []
    for sig in [s for s in SIGNALS if f"Olfati-Saber {s}" in runs]:
        r = {f: runs[f"{f} {sig}"] for f in FILTERS}
        os_ = r["Olfati-Saber"]
        ok &= all(r[f]["rms_after_transient"] < os_["rms_after_transient"] for f in ("beta 1.4", "beta 2.5"))
        ok &= all(r[f]["convergence_s"] <= os_["convergence_s"] for f in ("beta 1.4", "beta 2.5"))
        parts.append(
            f"{sig}: RMS error after {TRANSIENT_S:g} s "
            + " / ".join(f"{f} {r[f]['rms_after_transient']:.3f}" for f in FILTERS)
            + ", converged after "
            + " / ".join(f"{r[f]['convergence_s']:.2f}" for f in FILTERS)
            + " s"
        )
    return Outcome("; ".join(parts), bool(ok))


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
        _estimators_compared,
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
        _filters_compared,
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
        _single(_reaches_source(1.0, 0.5)),
        {"duration_s": 22.0},
        5.0,
    ),
    Experiment(
        "ch4_single_integrator",
        "4.5-4.7",
        "agents maintain the desired formation and locate the maximum",
        _single(_reaches_source(1.0, 0.5)),
        {"duration_s": 14.0},
        8.0,
    ),
    Experiment(
        "ch5_quadrotor",
        "5.2-5.5",
        "quadrotors keep the formation, reach (40, 80) at a constant speed set by k_T = 0.5, and stop there",
        _single(_quadrotors_reach_source(1.5, 0.5)),
        {"duration_s": 42.0},
        20.0,
    ),
    Experiment(
        "ch6_case1_formation", "6.2", "all agents reach the desired formation", _single(_formation_only), {"duration_s": 20.0}
    ),
    Experiment(
        "ch6_case2_avoidance",
        "6.3",
        "agents reach the formation and avoid entering each other's region",
        _single(_avoids(False, False)),
        {"duration_s": 20.0},
    ),
    Experiment(
        "ch6_case3_seeking",
        "6.4",
        "the group moves up the gradient, avoids collisions and locates the source",
        _single(_avoids(False, True)),
        {"duration_s": 25.0},
        8.0,
    ),
    Experiment(
        "ch6_case4_obstacles",
        "6.5",
        "as 6.4, and agents avoid the obstacles on the way",
        _single(_avoids(True, True)),
        {"duration_s": 75.0},
        45.0,
    ),
    Experiment(
        "ch7_level_curve",
        "7.2",
        "the formation moves along psi = 1 and rejects the disturbance steps at 600 s",
        _single(_level(0.05)),
        {"duration_s": 100.0, "disturbances": [{"time_s": 60.0, "agents": [1, 3, 4], "displacement": [4.0, -4.0]}]},
        80.0,
    ),  # quick: start on the curve psi = 1, 80 m from the source
    Experiment(
        "ch7_combined",
        "7.3",
        "seek, then track the level curves psi = 1 and 2 in turn",
        _single(_level(0.1)),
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
        _single(_level(0.25)),
        {"duration_s": 100.0},
    ),
    Experiment(
        "ch7_expanding",
        "7 (text)",
        "the agents track a level curve of an expanding field",
        _single(_level(0.15)),
        {"duration_s": 70.0},
    ),
    Experiment(
        "ch7_quadrotor_moving_source",
        "7.4",
        "quadrotors track psi = 1 at 0.5 m/s while the source moves at 0.2 m/s",
        _single(_level(0.1, speed=0.5)),
        {"duration_s": 25.0},
        70.0,
    ),  # quick: start near the curve psi = 1
)


def _variant_file(exp: Experiment, variant: Variant, quick: bool, workdir: Path) -> Path:
    path = THESIS / f"{exp.name}.yaml"
    if quick:
        path = _quick_variant(exp, path, workdir)
    if not variant.changes:
        return path
    data = apply_changes(yaml.safe_load(path.read_text()), variant.changes)
    out = workdir / f"{exp.name}_{variant.label.replace(' ', '_').replace('.', '')}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _quick_variant(exp: Experiment, path: Path, workdir: Path) -> Path:
    data = yaml.safe_load(path.read_text())
    data.update(exp.quick)
    if exp.quick_start_m is not None:
        scenario = load_scenario(path)
        from field_server.fields import ScalarField

        source = ScalarField(scenario.world.field).source_position(0.0)
        start = np.array(scenario.world.initial_positions)
        centroid = start.mean(axis=0)[:2]
        shift = np.zeros(start.shape[1])
        shift[:2] = (source - centroid) * (1.0 - exp.quick_start_m / np.linalg.norm(source - centroid))
        data["agents"]["initial_positions"] = (start + shift).tolist()
        if "hold_position" in scenario.mission.model.model_only_gains:  # the LQR loop holds the thesis' origin: move it along
            data["controller"]["hold_position"] = (np.array(scenario.mission.controller.hold_position) + shift).tolist()
    out = workdir / f"{exp.name}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def _extras(scenario, traj) -> dict:
    """Measurements the checks need beyond summary.json."""
    from field_server.fields import ScalarField
    from field_server.metrics import source_track

    extras: dict = {"avoidance_radius": scenario.mission.controller.avoidance_radius}
    centroid = traj.positions.mean(axis=1)[:, :2]
    speed = np.linalg.norm(np.diff(centroid, axis=0), axis=1) / np.diff(traj.time)
    far = np.linalg.norm(centroid - source_track(ScalarField(scenario.world.field), traj.time), axis=1)[1:] > 5.0
    travelling = speed[far & (traj.time[1:] > TRAVEL_AFTER_S)]
    extras["travel_speed"] = float(np.median(travelling)) if len(travelling) else float("nan")
    set_speed = scenario.mission.model.set_speed(scenario.mission.controller)
    if set_speed is not None:
        extras["set_speed"] = set_speed
    if scenario.mission.model.attitude_size:
        extras["max_tilt_deg"] = float(np.degrees(traj.tilts.max()))
    if scenario.world.disturbances and any(p.psi_ref is not None for p in scenario.mission.mode.phases):
        extras["recovery_s"] = _recovery_time(scenario, traj, centroid)
    return extras


def _recovery_time(scenario, traj, centroid: np.ndarray) -> float:
    """Seconds from the first disturbance until formation and level are back within what they were before.

    Back means: the formation's RMS shape error and the centroid's level error
    below the largest values of the RECOVERY_HOLD_S before the disturbance
    (at least RECOVERED_SHAPE_M / RECOVERED_LEVEL), and staying there for RECOVERY_HOLD_S.
    """
    from field_server.fields import ScalarField

    field, t_d = ScalarField(scenario.world.field), min(d.time_s for d in scenario.world.disturbances)
    ref = np.array([np.nan if (p := scenario.mission.mode.phase_at(t).psi_ref) is None else p for t in traj.time])
    level = np.abs(np.array([field.value(c, t) for c, t in zip(centroid, traj.time, strict=True)]) - ref)
    offsets = np.array(scenario.mission.offsets)
    shape = (traj.positions - traj.positions.mean(axis=1, keepdims=True)) - (offsets - offsets.mean(axis=0))
    shape_rms = np.sqrt(np.mean(np.sum(shape**2, axis=-1), axis=1))
    before = (traj.time >= t_d - RECOVERY_HOLD_S) & (traj.time < t_d)
    if not before.any():
        return float("nan")
    ok = (level <= max(RECOVERED_LEVEL, float(np.nanmax(level[before])))) & (
        shape_rms <= max(RECOVERED_SHAPE_M, float(shape_rms[before].max()))
    )
    hold = int(round(RECOVERY_HOLD_S / scenario.mission.control_period_s))
    for k in np.flatnonzero(traj.time >= t_d):
        if k + hold <= len(ok) and ok[k : k + hold].all():
            return float(traj.time[k] - t_d)
    return float("inf")


def _bar(done: int, total: int, label: str) -> str:
    width = 30
    filled = int(width * done / total)
    return f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label}"


def run_experiments(out: Path, quick: bool, only: list[str] | None = None) -> list[tuple[Experiment, Outcome]]:
    from field_server.plotting import plot_run, plot_states
    from swarm_runtime.bag_reader import consensus_series

    chosen = [e for e in EXPERIMENTS if not only or e.name in only]
    plan = [(exp, v) for exp in chosen for v in exp.variants if not quick or v.label in (exp.quick_variants or (v.label,))]
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    rows = []
    done = 0
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for exp in chosen:
            measurements: dict[str, dict] = {}
            data: dict[str, RunData] = {}
            failure = None
            for _, variant in [(e, v) for e, v in plan if e is exp]:
                print(_bar(done, len(plan), f"{exp.name} {variant.label}".strip()), flush=True)
                done += 1
                path = _variant_file(exp, variant, quick, work)
                run_dir = work / f"{exp.name}_{len(data)}"
                # lockstep; the agents read stamps, so they need no /clock (20 % faster); the figures are this module's
                proc = subprocess.run(
                    [sys.executable, "-m", "swarm_runtime.launcher", str(path), "--out", str(run_dir), "--no-sim-time"]
                    + ["--no-figures"],
                    capture_output=True,
                    text=True,
                )
                if proc.returncode != 0:
                    failure = f"the run {variant.label} failed: {proc.stderr.strip().splitlines()[-1]}".replace("run  ", "run ")
                    break
                scenario = load_scenario(path)
                traj = Trajectories.load(run_dir / "trajectories.npz")  # the launcher's reading of the bag
                shared = consensus_series(run_dir / "run.mcap", scenario.n_agents) if exp.measure else None
                run = RunData(scenario, traj, shared)
                data[variant.label] = run
                summary = json.loads((run_dir / "summary.json").read_text())
                measurements[variant.label] = summary | _extras(scenario, traj) | (exp.measure(run) if exp.measure else {})
            if failure:
                rows.append((exp, Outcome(failure, False)))
                continue
            if exp.plot is not None:
                exp.plot(data, figures / f"{exp.name}.png")
            else:
                run = data[""]
                s, traj = run.scenario, run.trajectories
                plot_run(s, traj.time, traj.positions, traj.velocities, figures / f"{exp.name}.png")
                plot_states(s, traj.time, traj.positions, traj.velocities, figures / f"{exp.name}_states.png")
            rows.append((exp, exp.check(measurements)))
        print(_bar(len(plan), len(plan), "done"), flush=True)
    return rows


THESIS_BANDWIDTHS = {"Olfati-Saber": 3.6, "beta 1.4": 13.3, "beta 2.5": 24.0}  # rad/s, Sec. 3.3


def filter_analysis(figures: Path) -> list[str]:
    """Ch. 3 analysis of eq. (3.5) on the Fig. 1.4 graph: bandwidths next to the thesis' and Fig. 3.1."""
    from field_server.plotting import plot_singular_values
    from swarm_agent.core import consensus, graph

    a = graph.adjacency(7, graph.THESIS_FIG_1_4_EDGES)
    omegas = np.geomspace(0.01, 1000.0, 400)
    plot_singular_values(
        omegas,
        {f: consensus.singular_values(kind, a, beta, omegas) for f, (kind, beta) in FILTERS.items()},
        figures / "ch3_singular_values.png",
    )
    lam_max = float(np.linalg.eigvalsh(graph.degree_matrix(a) + graph.laplacian(a))[-1])
    lines = [
        "",
        "## Ch. 3 filter analysis (eq. (3.5) on the Fig. 1.4 graph; [Fig. 3.1](figures/ch3_singular_values.png))",
        "",
        "Bandwidth: where the largest singular value of the network filter falls 3 dB below its DC value.",
        "",
        "| filter | thesis [rad/s] | ours [rad/s] |",
        "|---|---|---|",
    ]
    for f, (kind, beta) in FILTERS.items():
        lines.append(f"| {f} | {THESIS_BANDWIDTHS[f]:g} | {consensus.network_bandwidth(kind, a, beta):.2f} |")
    lines += [
        "",
        f"The modified filter's bandwidth is exactly beta (1 + lambda_max(Delta + L)) = beta x {1 + lam_max:.3f} on this graph "
        "(Sec. 3.2.1). The thesis' 13.3 and 24 rad/s imply 1 + lambda_max = 9.5 and 9.6, which no single graph gives "
        "for both; our graph is the one whose lambda_2(L) = 1.382 the text quotes (READING_NOTES), and Olfati-Saber "
        "& Shamma's 3.6 rad/s matches it. We take the thesis' two numbers as read off its plot.",
    ]
    return lines


def baseline_comparison() -> list[str]:
    """The baselines the thesis argues against, on scenarios/default.yaml (batch simulator)."""
    from field_server.baselines import compare, markdown_table

    scenario = load_scenario(ROOT / "scenarios" / "default.yaml")
    return [
        "",
        f"## Baselines on scenarios/default.yaml ({scenario.world.duration_s:g} s; `scripts/compare_baselines.sh`)",
        "",
        "The batch simulator (equal to the lockstep ROS run, tests/test_runtime.py) with the gradient replaced by the "
        "true gradient (the ideal limit) or by one least-squares gradient from all agents' data at the formation's "
        "centre (all-to-all, what the thesis argues against), and each distributed estimator; with the consensus "
        "filters and without them (raw noisy measurements).",
        "",
        *markdown_table(compare(scenario)),
    ]


def _previous_rows(path: Path) -> dict[str, str]:
    """Table rows of an existing report, by experiment name (kept when --only re-runs some)."""
    if not path.exists():
        return {}
    rows = {}
    for line in path.read_text().splitlines():
        if line.startswith("| [") and "](figures/" in line:
            rows[line[3 : line.index("]")]] = line
    return rows


def write_report(rows: list[tuple[Experiment, Outcome]], out: Path, quick: bool, keep_others: bool = False) -> Path:
    lines = [
        "# Thesis experiments reproduced through the ROS swarm",
        "",
        f"Generated by `scripts/reproduce_thesis.sh{' --quick' if quick else ''}`: every row is a lockstep run of "
        "`scenarios/thesis/<experiment>.yaml` through `scripts/run_swarm.sh`; figures are made from the bags.",
        "Deviations from the thesis (gains, noise convention, errata) are in docs/design.md and the scenario files.",
        "",
        "| experiment | thesis figure | thesis claim | measured | holds |",
        "|---|---|---|---|---|",
    ]
    fresh = {
        exp.name: f"| [{exp.name}](figures/{exp.name}.png) | {exp.figure} | {exp.claim} | {outcome.measured} | "
        f"{'yes' if outcome.holds else 'NO'} |"
        for exp, outcome in rows
    }
    previous = _previous_rows(out / "results.md") if keep_others else {}
    lines += [fresh.get(e.name) or previous[e.name] for e in EXPERIMENTS if e.name in fresh or e.name in previous]
    lines += filter_analysis(out / "figures")
    if not quick:  # batch runs of a full scenario; tests/test_baselines.py checks the comparison itself
        lines += baseline_comparison()
    path = out / "results.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reproduce_thesis.sh", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shortened variants checking the same claims")
    parser.add_argument("--out", default=str(ROOT / "docs"), help="where results.md and figures/ go")
    parser.add_argument("--only", nargs="+", help="only these experiments (their rows replace those of an existing report)")
    opts = parser.parse_args(argv)
    out = Path(opts.out)
    rows = run_experiments(out, opts.quick, opts.only)
    report = write_report(rows, out, opts.quick, keep_others=bool(opts.only))
    failed = [exp.name for exp, outcome in rows if not outcome.holds]
    for exp, outcome in rows:
        print(f"  {'ok  ' if outcome.holds else 'FAIL'} {exp.name}: {outcome.measured}")
    print(f"wrote {report}" + (f"; claims not holding: {failed}" if failed else "; every claim holds"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
