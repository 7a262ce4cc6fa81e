"""How often each method finds the global maximum, on random fields of four classes:
``scripts/seek_benchmark.sh [--count N] [--out DIR]`` (docs/beyond.md).

Every run is the batch simulator (which the ROS swarm equals) flying the mission of
``--base`` (by default scenarios/beyond/spatial_noise_adaptive.yaml: seven double integrators, the thesis' shape at a quarter
of its size, consensus filters, light sensor noise; its formation_scale settings are the adaptive
method's) in a field drawn for it. Per class, N fields are
drawn from a generator seeded by (--seed, class, field number), so a run of the script is reproducible
and its fields are the same for every method. The methods:

- ``fixed``: the thesis' fixed formation with the distributed gradient estimate;
- ``adaptive``: the same with the adaptive formation scale (core.formation_scale);
- ``true_gradient``: the fixed formation steered by the true gradient at each agent (the ideal estimate);
- ``centralised``: the fixed formation steered by one least-squares gradient from all agents' data;
- ``wide``: the fixed formation at the adaptive scale's widest (the offsets times max_scale), for reference;
- ``free``: no fixed shape (core.flocking): springs along the graph's edges, of the rest length of the
  formation's mean edge, with the distributed gradient estimate.

A run succeeds when the formation's centroid ends within 2 m of the field's global maximum. DIR gets
beyond.json (per class and method: success rate with its 95 % Wilson interval, and the medians of the
time to success, the distance the centroid travelled and the final distance), runs.csv (one row per
run), beyond_<class>.png (example trajectories and the success rates) and table.md.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from scipy.stats import binomtest

from field_server.baselines import load_source_seeking_scenario
from field_server.batch import run_batch
from field_server.fields import ScalarField
from field_server.plotting import plot_benchmark_class
from swarm_agent.core.errors import ScenarioError
from swarm_agent.core.scenario import FieldConfig, FormationScaleConfig, GaussianComponent, Scenario, load_scenario
from swarm_agent.core.scenario.schema import Plume, SpatialNoise

BASE = "scenarios/beyond/spatial_noise_adaptive.yaml"
CLASSES = ("one_source", "spatial_noise", "multi_source", "plume")
METHODS = ("fixed", "adaptive", "true_gradient", "centralised", "wide", "free")
SUCCESS_RADIUS_M = 2.0
RECORD_EVERY = 10  # steps between recorded samples (0.5 s at 20 Hz): enough for distances and times
MAIN_AMPLITUDE, MAIN_SIGMA_M = 3.0, 15.0  # the source of every class but the plume
DISTANCE_M = (20.0, 35.0)  # the source's distance from the start, drawn uniformly
NOISE_STD, NOISE_LENGTH_M = 0.3, 3.0  # spatial_noise
DECOYS, DECOY_AMPLITUDE, DECOY_SIGMA_M, DECOY_DISTANCE_M = 2, (1.0, 2.0), (4.0, 8.0), (8.0, 20.0)  # multi_source
WIND_SPEED, WIND_JITTER_DEG, DIFFUSIVITY, PUFF_WIDTH_M, PLUME_LENGTH_M = 1.0, 10.0, 0.5, 2.0, 60.0  # plume


def draw_field(kind: str, seed: int, index: int) -> FieldConfig:
    """Field ``index`` of class ``kind``; the swarm starts around the origin."""
    rng = np.random.default_rng([seed, CLASSES.index(kind), index])
    angle, distance = rng.uniform(0.0, 2.0 * np.pi), rng.uniform(*DISTANCE_M)
    centre = (distance * math.cos(angle), distance * math.sin(angle))
    main = GaussianComponent(MAIN_AMPLITUDE, centre, (MAIN_SIGMA_M, MAIN_SIGMA_M))
    if kind == "one_source":
        return FieldConfig((main,))
    if kind == "spatial_noise":
        low = (min(0.0, centre[0]) - 20.0, min(0.0, centre[1]) - 20.0)
        high = (max(0.0, centre[0]) + 20.0, max(0.0, centre[1]) + 20.0)
        noise_seed = int(rng.integers(0, 2**31))
        return FieldConfig((main,), spatial_noise=SpatialNoise(NOISE_STD, NOISE_LENGTH_M, (low, high), noise_seed))
    if kind == "multi_source":
        decoys = []
        for _ in range(DECOYS):
            a, d = rng.uniform(0.0, 2.0 * np.pi), rng.uniform(*DECOY_DISTANCE_M)
            sigma = rng.uniform(*DECOY_SIGMA_M)
            decoys.append(GaussianComponent(rng.uniform(*DECOY_AMPLITUDE), (d * math.cos(a), d * math.sin(a)), (sigma, sigma)))
        return FieldConfig((main, *decoys))
    # plume: released at the centre, blowing towards the start (give or take the jitter), so the swarm starts in it
    heading = angle + np.pi + np.deg2rad(rng.uniform(-WIND_JITTER_DEG, WIND_JITTER_DEG))
    wind = (WIND_SPEED * math.cos(heading), WIND_SPEED * math.sin(heading))
    return FieldConfig((), plume=Plume(centre, wind, DIFFUSIVITY, PUFF_WIDTH_M, PLUME_LENGTH_M, MAIN_AMPLITUDE))


def method_scenario(base: Scenario, method: str, field: FieldConfig, duration_s: float) -> tuple[Scenario, str]:
    """The scenario and the gradient source (field_server.batch.GRADIENT_SOURCES) of one method."""
    adaptive = dataclasses.replace(base.mission.formation_scale, enabled=True)
    sc = base.replaced(field=field, duration_s=duration_s, formation_scale=FormationScaleConfig())
    if method == "adaptive":
        return sc.replaced(formation_scale=adaptive), "distributed"
    if method == "wide":
        offsets = tuple(tuple(adaptive.max_scale * v for v in o) for o in base.mission.offsets)
        return sc.replaced(offsets=offsets), "distributed"
    if method == "free":
        points, edges = np.array(base.mission.offsets), np.array(base.mission.edges) - 1
        spacing = float(np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=-1).mean())
        return sc.replaced(free_spacing=spacing), "distributed"
    return sc, {"fixed": "distributed", "true_gradient": "true", "centralised": "centralised"}[method]


def run_one(job: tuple[str, int, str, int, float, str]) -> dict:
    """One run: class, field number, method; returns its row of runs.csv."""
    kind, index, method, seed, duration_s, base_path = job
    base = load_scenario(base_path)
    field = draw_field(kind, seed, index)
    sc, source = method_scenario(base, method, field, duration_s)
    r = run_batch(sc, gradient_source=source, record_every=RECORD_EVERY)
    top = ScalarField(field).source_position()
    centroid = r.positions[:, :, :2].mean(axis=1)
    distance = np.linalg.norm(centroid - top, axis=-1)
    within = np.flatnonzero(distance < SUCCESS_RADIUS_M)
    return {
        "class": kind,
        "field": index,
        "method": method,
        "success": bool(distance[-1] < SUCCESS_RADIUS_M),
        "time_to_success_s": float(r.time[within[0]]) if len(within) and distance[-1] < SUCCESS_RADIUS_M else None,
        "distance_travelled_m": float(np.linalg.norm(np.diff(centroid, axis=0), axis=-1).sum()),
        "final_distance_m": float(distance[-1]),
        "start_distance_m": float(distance[0]),
        "largest_scale": float(r.formation_scales.max()),
    }


def median(values: list[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return float(np.median(present)) if present else None


def summarise(rows: list[dict]) -> dict:
    """Per class and method: success rate, its 95 % Wilson interval, the medians."""
    out: dict[str, dict] = {}
    for kind in CLASSES:
        for method in METHODS:
            mine = [r for r in rows if r["class"] == kind and r["method"] == method]
            if not mine:
                continue
            wins = sum(r["success"] for r in mine)
            ci = binomtest(wins, len(mine)).proportion_ci(confidence_level=0.95, method="wilson")
            out.setdefault(kind, {})[method] = {
                "success_rate": wins / len(mine),
                "interval": [float(ci.low), float(ci.high)],
                "successes": wins,
                "count": len(mine),
                "median_time_to_success_s": median([r["time_to_success_s"] for r in mine]),
                "median_distance_travelled_m": median([r["distance_travelled_m"] for r in mine]),
                "median_final_distance_m": median([r["final_distance_m"] for r in mine]),
            }
    return out


def markdown_table(classes: dict) -> list[str]:
    lines = [
        "| class | method | success rate | 95 % interval | median time to success [s] | median distance travelled [m] |",
        "|---|---|---|---|---|---|",
    ]
    for kind, methods in classes.items():
        for method, m in methods.items():
            t = f"{m['median_time_to_success_s']:.0f}" if m["median_time_to_success_s"] is not None else "-"
            lo, hi = m["interval"]
            lines.append(
                f"| {kind} | {method} | {m['successes']}/{m['count']} = {m['success_rate']:.2f} | {lo:.2f}-{hi:.2f} | {t} | "
                f"{m['median_distance_travelled_m']:.0f} |"
            )
    return lines


def example_runs(base: Scenario, kind: str, seed: int, duration_s: float) -> dict[str, np.ndarray]:
    """The centroid paths of every method on the class's first field (for the figure)."""
    field = draw_field(kind, seed, 0)
    out = {}
    for method in METHODS:
        sc, source = method_scenario(base, method, field, duration_s)
        out[method] = run_batch(sc, gradient_source=source, record_every=RECORD_EVERY).positions[:, :, :2].mean(axis=1)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="seek_benchmark.sh", description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=50, help="random fields per class (default 50)")
    parser.add_argument("--out", type=Path, default=Path("runs/seek_benchmark"), help="output directory")
    parser.add_argument("--seed", type=int, default=1, help="seed of the fields (default 1)")
    parser.add_argument("--duration", type=float, default=150.0, help="simulated seconds per run (default 150)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: one per core)")
    parser.add_argument("--base", default=BASE, help=f"the scenario whose mission flies every run (default {BASE})")
    opts = parser.parse_args(argv)
    if opts.count < 1 or opts.jobs < 1 or not 0 < opts.duration <= 3600 or opts.seed < 0:
        print("error: --count and --jobs must be at least 1, --duration within (0, 3600] s, --seed not negative", file=sys.stderr)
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
    jobs = [(k, i, m, opts.seed, opts.duration, str(opts.base)) for k in CLASSES for i in range(opts.count) for m in METHODS]
    started = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(max_workers=opts.jobs) as pool:
        for n, row in enumerate(pool.map(run_one, jobs, chunksize=4), start=1):
            rows.append(row)
            if n % 20 == 0 or n == len(jobs):
                print(f"{n}/{len(jobs)} runs, {time.perf_counter() - started:.0f} s", flush=True)
    with open(opts.out / "runs.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    classes = summarise(rows)
    config = {"count": opts.count, "seed": opts.seed, "duration_s": opts.duration, "base": str(opts.base)}
    report = {"config": config, "success_radius_m": SUCCESS_RADIUS_M, "classes": classes}
    (opts.out / "beyond.json").write_text(json.dumps(report, indent=2) + "\n")
    table = markdown_table(classes)
    (opts.out / "table.md").write_text("\n".join(table) + "\n")
    for kind in CLASSES:
        field = draw_field(kind, opts.seed, 0)
        plot_benchmark_class(
            kind,
            ScalarField(field),
            example_runs(base, kind, opts.seed, opts.duration),
            classes[kind],
            opts.out / f"beyond_{kind}.png",
        )
    print("\n".join(table))
    print(f"wrote {opts.out}/beyond.json, runs.csv, table.md and beyond_<class>.png in {time.perf_counter() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
