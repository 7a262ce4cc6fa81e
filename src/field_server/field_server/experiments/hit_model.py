"""How well infotaxis' hit model fits the benchmark's filament plumes: ``scripts/calibrate_hit_model.sh [--out DIR]``
(docs/beyond.md, section 11). Takes about a minute per class.

Infotaxis (core.infotaxis) assumes that a searcher at r sees a hit in a decision period with probability
1 - exp(-mu dt), mu = R exp(u . (r - r0) / 2D) K0(|r - r0| / lambda) (Vergassola et al. 2007). Here the hits are
measured from the filament model itself: per plume class, a plume of that class from a source at the origin,
its mean wind along +x, on seeds the benchmark does not use (SEEDS), read by a grid of fixed MOX sensors (the
benchmark's, plume_classes.MOX) along and across the wind. A period of ``decision_s`` is a hit when the sensor
detects at any step of it, as infotaxis counts them. Against the measured rates: the model with the
benchmark's parameters (plume_searchers.INFOTAXIS and INFOTAXIS_SWARM) and with parameters fitted to the
class (maximum binomial likelihood over D, tau and R). DIR gets hit_model.json (per class the fitted
parameters, every sensor's measured and predicted rate, and the log-likelihoods) and hit_model.png.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from field_server.experiments import plume_classes
from field_server.experiments.plume_searchers import INFOTAXIS, INFOTAXIS_SWARM
from field_server.filament_plume import FilamentPlume
from field_server.gas_sensors import MoxResponse
from field_server.plotting import plt
from swarm_agent.core.infotaxis import hit_rates
from swarm_agent.core.scenario.gas_schema import InfotaxisConfig

SEEDS = (3001, 3002, 3003)  # the benchmark flies seed 1 and tunes on 1001
ALONG_M = (-4.0, -2.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0)  # downwind of the source (negative: upwind)
ACROSS_M = tuple(float(y) for y in range(-12, 13, 2))
PERIOD_S = 0.05  # the benchmark's control period
DURATION_S = 300.0
MEAN_WIND = np.array([1.0, 0.0])  # plume_classes.WIND_SPEED along +x
CLASSES = ("filament_laminar", "filament_meandering", "filament_intermittent")  # two_sources: meandering's, twice


def sensor_grid() -> np.ndarray:
    """The fixed sensors (S, 2): every (along, across) pair."""
    xs, ys = np.meshgrid(ALONG_M, ACROSS_M, indexing="ij")
    return np.stack([xs.ravel(), ys.ravel()], axis=1)


def measured_hits(
    kind: str, seed: int, decision_s: float, duration_s: float = DURATION_S, sensors: np.ndarray | None = None
) -> tuple[np.ndarray, int]:
    """Per sensor (default: sensor_grid()) the number of periods with a detection, and the number of periods,
    in one plume."""
    plume = FilamentPlume(plume_classes.plume(kind, ((0.0, 0.0),), 0.0, seed), PERIOD_S)
    sensors = sensor_grid() if sensors is None else sensors
    mox = MoxResponse(plume_classes.MOX, len(sensors), PERIOD_S)
    per_period = round(decision_s / PERIOD_S)
    periods = round(duration_s / decision_s)
    hits = np.zeros(len(sensors), int)
    for _ in range(periods):
        hit = np.zeros(len(sensors), bool)
        for _ in range(per_period):
            mox.respond(plume.value(sensors))
            hit |= mox.detected()
            plume.advance(PERIOD_S)
        hits += hit
    return hits, periods


def predicted(config: InfotaxisConfig, sensors: np.ndarray) -> np.ndarray:
    """The model's hit probability per period at each sensor for the source at the origin, the mean wind."""
    mu = hit_rates(config, sensors, np.repeat(MEAN_WIND[None, :], len(sensors), axis=0), np.zeros((1, 2)))[:, 0]
    return -np.expm1(-mu)


def log_likelihood(p: np.ndarray, hits: np.ndarray, periods: int) -> float:
    p = np.clip(p, 1e-9, 1.0 - 1e-9)
    return float(np.sum(hits * np.log(p) + (periods - hits) * np.log1p(-p)))


def fit(base: InfotaxisConfig, sensors: np.ndarray, hits: np.ndarray, periods: int) -> InfotaxisConfig:
    """D, tau and R of the most likely model (Nelder-Mead on their logs, from ``base``'s)."""

    def config_of(x: np.ndarray) -> InfotaxisConfig:
        d, tau, r = np.exp(np.clip(x, -8.0, 8.0))
        return replace(base, diffusivity=float(d), lifetime_s=float(tau), hit_rate=float(r))

    start = np.log([base.diffusivity, base.lifetime_s, base.hit_rate])
    best = minimize(lambda x: -log_likelihood(predicted(config_of(x), sensors), hits, periods), start, method="Nelder-Mead")
    return config_of(best.x)


def calibrate(kind: str) -> dict:
    """One class: the measured rates and the benchmark's and the fitted model's."""
    sensors = sensor_grid()
    runs = [measured_hits(kind, seed, INFOTAXIS.decision_s) for seed in SEEDS]
    hits = np.sum([h for h, _ in runs], axis=0)
    periods = sum(n for _, n in runs)
    fitted = fit(INFOTAXIS, sensors, hits, periods)
    models = {"benchmark_infotaxis": INFOTAXIS, "benchmark_infotaxis_swarm": INFOTAXIS_SWARM, "fitted": fitted}
    rates = {name: predicted(config, sensors) for name, config in models.items()}
    return {
        "sensors": sensors.tolist(),
        "periods": periods,
        "measured": (hits / periods).tolist(),
        "predicted": {name: p.tolist() for name, p in rates.items()},
        "log_likelihood": {name: log_likelihood(p, hits, periods) for name, p in rates.items()},
        "parameters": {
            name: {"diffusivity": c.diffusivity, "lifetime_s": c.lifetime_s, "hit_rate": c.hit_rate} for name, c in models.items()
        },
    }


def plot_hit_model(report: dict, path: Path) -> None:
    """Per class: the measured hit rate per period (dots) and each model's (lines), along the wind's axis
    through the source and across it 10 m downwind."""
    fig, axes = plt.subplots(2, len(report), figsize=(4.2 * len(report), 7), squeeze=False)
    for column, (kind, r) in enumerate(report.items()):
        sensors = np.array(r["sensors"])
        for row, (axis, fixed, at) in enumerate(((0, 1, 0.0), (1, 0, 10.0))):
            on = np.isclose(sensors[:, fixed], at)
            ax = axes[row, column]
            order = np.argsort(sensors[on, axis])
            ax.plot(sensors[on, axis][order], np.array(r["measured"])[on][order], "ko", ms=4, label="measured")
            for name, p in r["predicted"].items():
                ax.plot(sensors[on, axis][order], np.array(p)[on][order], label=name.replace("_", " "))
            where = "y = 0 (along the wind)" if row == 0 else "x = 10 m (across)"
            ax.set(xlabel="x [m]" if row == 0 else "y [m]", ylabel="P(hit) per period", ylim=(0, 1.02), title=f"{kind}\n{where}")
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def class_options(prog: str, doc: str, out: Path, argv: list[str] | None) -> tuple[Path, list[str]] | None:
    """The command line of the scripts that measure the plume classes: --out and --classes; None (the error
    printed) for a class that is not one."""
    parser = argparse.ArgumentParser(prog=prog, description=doc.splitlines()[0])
    parser.add_argument("--out", type=Path, default=out)
    parser.add_argument(
        "--classes", default=",".join(CLASSES), help=f"comma-separated plume classes (default {','.join(CLASSES)})"
    )
    args = parser.parse_args(argv)
    kinds = [k for k in args.classes.split(",") if k]
    unknown = [k for k in kinds if k not in plume_classes.CLASSES]
    if unknown or not kinds:
        print(f"error: --classes among {', '.join(plume_classes.CLASSES)} ({', '.join(unknown)}?)", file=sys.stderr)
        return None
    return args.out, kinds


def main(argv: list[str] | None = None) -> int:
    options = class_options("calibrate_hit_model.sh", __doc__ or "", Path("runs/hit_model"), argv)
    if options is None:
        return 2
    out, kinds = options
    report = {kind: calibrate(kind) for kind in kinds}
    out.mkdir(parents=True, exist_ok=True)
    (out / "hit_model.json").write_text(json.dumps({"seeds": SEEDS, "classes": report}, indent=1) + "\n")
    plot_hit_model(report, out / "hit_model.png")
    print("| class | model | D [m^2/s] | tau [s] | R [1/s] | log-likelihood |")
    print("|---|---|---|---|---|---|")
    for kind, r in report.items():
        for name, p in r["parameters"].items():
            ll = r["log_likelihood"][name]
            print(f"| {kind} | {name} | {p['diffusivity']:.3g} | {p['lifetime_s']:.3g} | {p['hit_rate']:.3g} | {ll:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
