"""How often each method finds the source, on random fields of eight classes:
``scripts/seek_benchmark.sh [--count N] [--out DIR] [--classes ...] [--methods ...] [--jobs J | --scheduler ADDRESS]``
(docs/beyond.md).

Every run is the batch simulator (which the ROS swarm equals) flying the mission of ``--base`` (by default
scenarios/beyond/spatial_noise_adaptive.yaml: seven double integrators, the thesis' shape at a quarter of
its size, consensus filters, light sensor noise; its formation_scale settings are the adaptive method's)
in a field drawn for it (field_server.experiments.benchmark_fields: four smooth classes, four filament plumes). The
methods of the smooth classes:

- ``fixed``: the thesis' fixed formation with the distributed gradient estimate;
- ``adaptive``: the same with the adaptive formation scale (core.formation_scale);
- ``true_gradient``: the fixed formation steered by the true gradient at each agent (the ideal estimate);
- ``centralised``: the fixed formation steered by one least-squares gradient from all agents' data;
- ``wide``: the fixed formation at the adaptive scale's widest (the offsets times max_scale), for reference;
- ``free``: no fixed shape (core.flocking): springs along the graph's edges, of the rest length of the
  formation's mean edge, with the distributed gradient estimate.

In the plume classes every method flies the same limited bodies with MOX sensors and anemometers:
``fixed``, ``adaptive``, ``true_gradient`` (of what the sensors read), ``plume_search`` (the fixed formation
steered by the swarm's plume search, core.plume_search), ``surge_cast`` (one robot, at the
swarm's start centroid, core.surge_cast) and ``surge_cast_n`` (as many independent surge-casters as the
swarm has agents; scored by the one that does best), ``surge_cast_stepwise`` and its ``_n`` (the classic
stepwise form, core.stepwise_surge_cast), ``infotaxis`` and ``infotaxis_n`` (the same for
core.infotaxis) and ``infotaxis_swarm`` (the swarm's agents searching by infotaxis, each pooling its
graph neighbours' hits; scored by the centroid). Opt-in (``--methods``): ``infotaxis_swarm_averaged``, the
swarm's infotaxis weighing four hit models at once (plume_searchers.AVERAGED_SWARM), the same by space-aware
infotaxis' cost (``infotaxis_swarm_averaged_space_aware``), the same with its robots kept apart as the shipped
scenarios keep them (``infotaxis_swarm_averaged_apart``: plume_searchers.kept_apart), the same with the
intermittent plume's measured hit table in place of its fitted model (``infotaxis_swarm_tabled``:
plume_searchers.tabled_swarm), the tabled swarm whose settled agents keep probing around the mode
(``infotaxis_swarm_probing``: plume_searchers.probing_swarm), the same on the complete graph, every agent pooling
every agent's hits (``infotaxis_swarm_probing_complete``: plume_searchers.heard_by_all), and
``infotaxis_swarm_calibrated``, the swarm's infotaxis with its hit model fitted to the class's plumes
(plume_searchers.CALIBRATED_SWARM).

A run succeeds when the formation's centroid (a robot) ends within 2 m of a source (the global maximum of
a smooth field). Its arrival ratio is the time it first came within 2 m over the straight-line time at
REFERENCE_SPEED; a failure counts as never arriving. DIR gets beyond.json (per class and method: success
rate with its 95 % Wilson interval, the arrival ratio's median and 90th percentile, the medians of the
time to success, the distance travelled and the final distance; per plume class its intermittency),
runs.csv (one row per run), beyond_<class>.png (example paths and the success rates), arrivals_<class>.png
(each method's fraction of runs that came within 2 m by time t) and table.md. Besides success (there at the
end), a run has *reached* the source if it came within 2 m at any time, and is *there at 150 s* if it was
within 2 m then (the benchmark's first budget: with a longer ``--duration`` the first table is a cut). The
runs go to a Dask cluster (field_server.experiments.cluster_runs): a local one by default.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from field_server.batch import run_batch
from field_server.experiments import cluster_runs, plume_classes
from field_server.experiments.baselines import load_source_seeking_scenario
from field_server.experiments.benchmark_fields import CLASSES, PLUME_CLASSES, draw_field, plume_world
from field_server.experiments.benchmark_scores import REFERENCE_SPEED, SUCCESS_RADIUS_M, markdown_table, score, summarise
from field_server.experiments.plume_searchers import (
    AVERAGED_SPACE_AWARE_SWARM,
    AVERAGED_SWARM,
    CALIBRATED_SWARM,
    INFOTAXIS,
    INFOTAXIS_SWARM,
    SURGE_CAST,
    SURGE_CAST_STEPWISE,
    heard_by_all,
    kept_apart,
    probing_swarm,
    run_infotaxis,
    run_surge_cast,
    tabled_swarm,
)
from field_server.fields import ScalarField
from field_server.filament_plume import FilamentPlume
from field_server.plotting import plot_arrivals, plot_benchmark_class
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import BasinHoppingConfig, FieldConfig, FormationScaleConfig, Scenario, load_scenario
from swarm_agent.core.scenario.gas_schema import InfotaxisConfig, PlumeSearchConfig
from swarm_agent.core.surge_cast import SurgeCastConfig

BASE = "scenarios/beyond/spatial_noise_adaptive.yaml"
SWARM_METHODS = ("fixed", "adaptive", "coarse_to_fine", "true_gradient", "centralised", "wide", "free", "basin_hopping")
# coarse_to_fine: the adaptive scale started at its widest, S = 6 (docs/beyond.md; swept on seed 1001, 30 fields
# of multi_source: S = 4, 6, 8 succeeded in 22, 24 and 23; the adaptive scale from 1 in 19, 20 and 23)
COARSE_SCALE = 6.0
# basin_hopping: its legs end at this share of the budget (search_s), so that it is back at its best maximum by the
# end (105 s of 150: no loss on one_source and plume, seed 1001's 30 fields; docs/beyond.md, section 18)
HOPPING_SEARCH_SHARE = 0.7
PLUME_METHODS = (
    *("fixed", "adaptive", "true_gradient", "plume_search"),
    *("surge_cast", "surge_cast_n", "surge_cast_stepwise", "surge_cast_stepwise_n"),
    *("infotaxis", "infotaxis_n", "infotaxis_swarm", "infotaxis_swarm_averaged", "infotaxis_swarm_averaged_space_aware"),
    "infotaxis_swarm_calibrated",
    "infotaxis_swarm_averaged_apart",
    "infotaxis_swarm_tabled",
    "infotaxis_swarm_probing",
    "infotaxis_swarm_probing_complete",
)
# Flown when --methods names them: the calibrated swarm is an oracle (it knows the plume's class); the averaged one
# (and its space-aware form) cost 2.4-2.8 x the swarm's infotaxis (four models), ~20 min more of a default run
# here each (docs/beyond.md, section 14).
OPT_IN = (
    *("infotaxis_swarm_calibrated", "infotaxis_swarm_averaged", "infotaxis_swarm_averaged_space_aware"),
    "infotaxis_swarm_averaged_apart",  # the averaged swarm as the shipped scenario flies it, its robots kept apart
    "infotaxis_swarm_tabled",  # the averaged swarm with the intermittent plume's measured hit table (as costly)
    "infotaxis_swarm_probing",  # the tabled swarm, its settled agents probing around the mode (as costly)
    "infotaxis_swarm_probing_complete",  # the probing swarm on the complete graph (1.6 x as costly)
)
# The methods that fly plume_searchers' own searches (each robot one, no formation): their settings per class.
# infotaxis is one robot (its _n N independent ones); the infotaxis_swarm* pool their neighbours' hits.
SEARCHES: dict[str, Callable[[str], SurgeCastConfig | InfotaxisConfig]] = {
    "surge_cast": lambda kind: SURGE_CAST,
    "surge_cast_stepwise": lambda kind: SURGE_CAST_STEPWISE,
    "infotaxis": lambda kind: INFOTAXIS,
    "infotaxis_swarm": lambda kind: INFOTAXIS_SWARM,
    "infotaxis_swarm_averaged": lambda kind: AVERAGED_SWARM,
    "infotaxis_swarm_averaged_space_aware": lambda kind: AVERAGED_SPACE_AWARE_SWARM,
    "infotaxis_swarm_calibrated": CALIBRATED_SWARM.__getitem__,
    "infotaxis_swarm_averaged_apart": lambda kind: AVERAGED_SWARM,
    "infotaxis_swarm_tabled": lambda kind: tabled_swarm(),
    "infotaxis_swarm_probing": lambda kind: probing_swarm(),
    "infotaxis_swarm_probing_complete": lambda kind: probing_swarm(),
}
BASE_CHANGES: dict[str, Callable[[Scenario], Scenario]] = {  # the methods that fly a changed base mission
    "infotaxis_swarm_averaged_apart": lambda base: base.replaced(controller=kept_apart(base.mission.controller)),
    "infotaxis_swarm_probing_complete": heard_by_all,  # (the rest: points, on the base mission's graph)
}
SCORED_WITH = {"surge_cast_n": "surge_cast", "surge_cast_stepwise_n": "surge_cast_stepwise", "infotaxis_n": "infotaxis"}
# (each _n is scored from the other's run)
METHODS = tuple(dict.fromkeys(SWARM_METHODS + PLUME_METHODS))
DEFAULT_METHODS = tuple(m for m in METHODS if m not in OPT_IN)
RECORD_EVERY = 10  # steps between recorded samples (0.5 s at 20 Hz): enough for distances and times
INTERMITTENCY_FIELDS = 3  # a plume class's intermittency is measured on its first fields' plumes


def methods_of(kind: str) -> tuple[str, ...]:
    return PLUME_METHODS if kind in PLUME_CLASSES else SWARM_METHODS


def method_scenario(base: Scenario, method: str, field: FieldConfig, duration_s: float) -> tuple[Scenario, str]:
    """The scenario and the gradient source (field_server.batch.GRADIENT_SOURCES) of one method."""
    adaptive = dataclasses.replace(base.mission.formation_scale, enabled=True)
    sc = base.replaced(field=field, duration_s=duration_s, formation_scale=FormationScaleConfig())
    if method == "adaptive":
        return sc.replaced(formation_scale=adaptive), "distributed"
    if method == "coarse_to_fine":
        wide_first = dataclasses.replace(adaptive, max_scale=COARSE_SCALE, initial_scale=COARSE_SCALE)
        return sc.replaced(formation_scale=wide_first), "distributed"
    if method == "wide":
        offsets = tuple(tuple(adaptive.max_scale * v for v in o) for o in base.mission.offsets)
        return sc.replaced(offsets=offsets), "distributed"
    if method == "basin_hopping":  # the fixed formation, leaving each maximum for legs (core.basin_hopping)
        hopping = BasinHoppingConfig(search_s=HOPPING_SEARCH_SHARE * duration_s)
        return sc.replaced(basin_hopping=hopping), "distributed"
    if method == "plume_search":
        return sc.replaced(plume_search=PlumeSearchConfig()), "distributed"
    if method == "free":
        points, edges = np.array(base.mission.offsets), np.array(base.mission.edges) - 1
        spacing = float(np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=-1).mean())
        return sc.replaced(free_spacing=spacing), "distributed"
    return sc, {"fixed": "distributed", "true_gradient": "true", "centralised": "centralised"}[method]


Job = tuple[str, int, str, int, float, str, int]  # class, field number, method, seed, duration [s], base scenario, start
START_SPACING_M = 10.0  # --starts grid9: the starts' grid spacing around the benchmark's start
STARTS = {  # the swarm's start offsets per field
    "one": ((0.0, 0.0),),
    "grid9": tuple(
        (dx, dy) for dx in (-START_SPACING_M, 0.0, START_SPACING_M) for dy in (-START_SPACING_M, 0.0, START_SPACING_M)
    ),
}


def fly(
    kind: str,
    method: str,
    field: FieldConfig,
    base: Scenario,
    duration_s: float,
    searcher: SurgeCastConfig | InfotaxisConfig | None = None,
    start: tuple[float, float] = (0.0, 0.0),
) -> tuple[np.ndarray, np.ndarray, float | None]:
    """One method's run in ``field``: the recorded positions (T, N, 3 or 2), their times, the largest formation
    scale. ``searcher``: surge-cast's or infotaxis' parameters instead of the benchmark's (SURGE_CAST, INFOTAXIS);
    ``start``: the swarm's start moved by this much [m]."""
    if start != (0.0, 0.0):
        moved = np.asarray(base.world.initial_positions, float)
        moved[:, :2] += start
        base = base.replaced(initial_positions=tuple(tuple(float(v) for v in p) for p in moved))
    if method in SEARCHES:
        if method in BASE_CHANGES:
            base = BASE_CHANGES[method](base)
        sc = plume_world(base.replaced(field=field, duration_s=duration_s), kind)
        default = SEARCHES[method](kind)
        if not isinstance(searcher, type(default) | None):
            raise TypeError(f"{method} takes a {type(default).__name__}, not a {type(searcher).__name__}")
        config = searcher or default
        if isinstance(config, SurgeCastConfig):
            robots = run_surge_cast(sc, config, record_every=RECORD_EVERY)
        else:
            robots = run_infotaxis(sc, config, pooled=method != "infotaxis", record_every=RECORD_EVERY)
        return robots.positions, robots.time, None
    sc, source = method_scenario(base, method, field, duration_s)
    swarm = run_batch(plume_world(sc, kind), gradient_source=source, record_every=RECORD_EVERY)
    return swarm.positions, swarm.time, float(swarm.formation_scales.max())


STARTS_OF = tuple(dict.fromkeys(s for grid in STARTS.values() for s in grid))  # a job's start: an index into this


def run_one(job: Job) -> tuple[list[dict], dict[str, np.ndarray] | None]:
    """One run (class, field number, method): its rows of runs.csv (surge-cast scores one robot and N),
    and on field 0 the paths for the figure."""
    kind, index, method, seed, duration_s, base_path, start = job
    field = draw_field(kind, seed, index)
    positions, times, scales = fly(kind, method, field, load_scenario(base_path), duration_s, start=STARTS_OF[start])
    rows, figure = score(kind, index, method, field, positions, times, scales)
    for row in rows:
        row["start"] = start
    return rows, figure if index == 0 and start == 0 else None


def measure_intermittency(job: tuple[str, int, int]) -> float:
    """A plume class's field ``index``: the fraction of 300 s its fixed MOX sensor detects (plume_classes)."""
    kind, index, seed = job
    filaments = draw_field(kind, seed, index).filaments
    if filaments is None:
        raise ValueError(f"field class {kind!r} has no filament plume whose intermittency could be measured")
    return plume_classes.intermittency(filaments)


def figure_background(kind: str, seed: int, duration_s: float, period: float) -> ScalarField | FilamentPlume:
    """Field 0 of class ``kind``: the field, or its filament plume half-way through the run."""
    field = draw_field(kind, seed, 0)
    if field.filaments is None:
        return ScalarField(field)
    plume = FilamentPlume(field.filaments, period)
    for _ in range(round(duration_s / 2 / period)):
        plume.advance(period)
    return plume


def parse_options(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="seek_benchmark.sh", description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=50, help="random fields per class (default 50)")
    parser.add_argument("--out", type=Path, default=Path("runs/seek_benchmark"), help="output directory")
    parser.add_argument("--seed", type=int, default=1, help="seed of the fields (default 1)")
    parser.add_argument("--duration", type=float, default=150.0, help="simulated seconds per run (default 150)")
    parser.add_argument("--classes", default=",".join(CLASSES), help="comma-separated classes (default: all)")
    parser.add_argument(
        "--methods",
        default=",".join(DEFAULT_METHODS),
        help=f"comma-separated methods (default: each class's all but {', '.join(OPT_IN)})",
    )
    parser.add_argument(
        "--starts", choices=tuple(STARTS), default="one", help="one start per field, or a 3 x 3 grid 10 m apart (grid9)"
    )
    parser.add_argument("--base", default=BASE, help=f"the scenario whose mission flies every run (default {BASE})")
    cluster_runs.add_arguments(parser)
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    opts = parse_options(argv)
    kinds = [k for k in opts.classes.split(",") if k]
    methods = [m for m in opts.methods.split(",") if m]
    unknown = [k for k in kinds if k not in CLASSES] + [m for m in methods if m not in METHODS]
    unflown = [k for k in kinds if not set(methods) & set(methods_of(k))]
    if opts.count < 1 or opts.jobs < 1 or not 0 < opts.duration <= 3600 or opts.seed < 0 or unknown or not kinds or unflown:
        print(
            "error: --count and --jobs must be at least 1, --duration within (0, 3600] s, --seed not negative, "
            f"--classes among {', '.join(CLASSES)}, --methods among {', '.join(METHODS)}, a method for every class"
            + (f" ({', '.join(unknown)}?)" if unknown else "")
            + (f" (none of the methods flies in {', '.join(unflown)})" if unflown else ""),
            file=sys.stderr,
        )
        return 2
    try:
        base = load_source_seeking_scenario(opts.base, "the benchmark seeks sources")
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    steps = opts.duration / base.mission.control_period_s
    if abs(steps - round(steps)) > 1e-9:
        print(
            f"error: --duration {opts.duration}: a whole number of control periods ({base.mission.control_period_s} s)",
            file=sys.stderr,
        )
        return 2
    opts.out.mkdir(parents=True, exist_ok=True)
    base_path = str(Path(opts.base).resolve())
    starts = [STARTS_OF.index(s) for s in STARTS[opts.starts]]
    jobs = [
        (k, i, m, opts.seed, opts.duration, base_path, s)
        for k in kinds
        for i in range(opts.count)
        for s in starts
        for m in methods_of(k)
        if m not in SCORED_WITH and (m in methods or any(SCORED_WITH.get(other) == m for other in methods))
    ]
    plume_kinds = [k for k in kinds if k in PLUME_CLASSES]
    plumes = [(k, i, opts.seed) for k in plume_kinds for i in range(min(opts.count, INTERMITTENCY_FIELDS))]
    started = time.perf_counter()
    try:
        with cluster_runs.cluster_client(opts.jobs, opts.scheduler) as client:
            fractions = cluster_runs.run_all(measure_intermittency, plumes, client)
            runs = cluster_runs.run_all(run_one, jobs, client)
    except OSError as exc:  # a scheduler that cannot be reached
        print(f"error: --scheduler {opts.scheduler}: {exc}", file=sys.stderr)
        return 2
    rows = [row for mine, _ in runs for row in mine]
    of_class = [job[0] for job in plumes]
    intermittency = {k: float(np.mean([f for c, f in zip(of_class, fractions, strict=True) if c == k])) for k in plume_kinds}
    with open(opts.out / "runs.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    classes = summarise(rows, opts.duration, {k: methods_of(k) for k in CLASSES})
    config = {"count": opts.count, "seed": opts.seed, "duration_s": opts.duration, "base": str(opts.base), "classes": kinds}
    config["starts"] = opts.starts
    config["methods"] = methods
    report = {
        "config": config,
        "success_radius_m": SUCCESS_RADIUS_M,
        "reference_speed_m_s": REFERENCE_SPEED,
        "intermittency": intermittency,
        "classes": classes,
    }
    (opts.out / "beyond.json").write_text(json.dumps(report, indent=2) + "\n")
    table = markdown_table(classes, intermittency)
    (opts.out / "table.md").write_text("\n".join(table) + "\n")
    for kind in kinds:
        paths = {}
        for job, (_, figure) in zip(jobs, runs, strict=True):
            if job[0] == kind and figure is not None:
                paths.update(figure)
        background = figure_background(kind, opts.seed, opts.duration, base.mission.control_period_s)
        plot_benchmark_class(kind, background, paths, classes[kind], opts.out / f"beyond_{kind}.png")
        plot_arrivals(kind, classes[kind], opts.out / f"arrivals_{kind}.png")
    print("\n".join(table))
    print(f"wrote {opts.out}/beyond.json, runs.csv, table.md and beyond_<class>.png in {time.perf_counter() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
